// Helpers shared by the PLplot figures (plot.cc, analysis_plots.cc). Private to src/io.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

namespace rovbench::plotutil {

// PLplot cannot scale an empty range, and a span tiny against the values gives unreadable tick
// labels (100.00000000000001), so such ranges are widened around their middle; others get
// `pad_fraction` of their span on each side.
inline void AxisRange(double lo, double hi, double pad_fraction, double* out_lo, double* out_hi) {
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  const double span = hi - lo;
  if (span <= 1e-9 * magnitude || span < 1e-100) {
    const double mid = 0.5 * (lo + hi);
    const double pad = mid != 0.0 ? 0.1 * std::abs(mid) : 1.0;
    *out_lo = mid - pad;
    *out_hi = mid + pad;
    return;
  }
  *out_lo = lo - pad_fraction * span;
  *out_hi = hi + pad_fraction * span;
}

// '#' starts a PLplot escape sequence; "##" is a literal one.
inline std::string Escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '#') out += '#';
    out += c;
  }
  return out;
}

}  // namespace rovbench::plotutil
