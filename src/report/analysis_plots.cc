#include "rovbench/report/analysis_plots.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <plplot/plstream.h>

#include "plot_util.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"

namespace rovbench {

namespace {

constexpr int kMaxArray = 6;  // a 6x6 array of panels is as dense as stays readable on one page

// Colour map 0 indices; 0 is the background.
constexpr PLINT kInk = 1;
constexpr PLINT kGrid = 2;
constexpr PLINT kCurve = 3;
constexpr PLINT kDisc = 4;
constexpr PLINT kAxis = 5;
constexpr PLINT kFirstSeries = 6;
constexpr int kSeriesColours = 6;
constexpr int kSeriesRgb[kSeriesColours][3] = {{0, 90, 200},  {215, 80, 0},  {0, 150, 70},
                                               {170, 0, 150}, {120, 120, 0}, {0, 160, 190}};

// PLplot symbol codes (Hershey font indices via plpoin).
constexpr PLINT kSymbolPlus = 2;
constexpr PLINT kSymbolCircle = 4;

struct Viewport {
  double x0, x1, y0, y1;
};

using plotutil::AxisRange;
using plotutil::Escaped;

// A 1-2-5 tick interval giving at most about `count` intervals over `span`: PLplot's own choice
// crowds the labels of small panels.
double NiceStep(double span, int count) {
  const double raw = span / count;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double f : {1.0, 2.0, 5.0}) {
    if (f * decade >= raw) return f * decade;
  }
  return 10.0 * decade;
}

void Begin(plstream& pls, const std::string& file, int width_px, int height_px) {
  pls.sdev("pngcairo");
  pls.sfnam(file.c_str());
  pls.spage(0.0, 0.0, width_px, height_px, 0, 0);
  pls.scolbg(255, 255, 255);
  pls.scol0(kInk, 0, 0, 0);
  pls.scol0(kGrid, 215, 215, 215);
  pls.scol0(kCurve, 0, 90, 200);
  pls.scol0(kDisc, 245, 165, 90);
  pls.scol0(kAxis, 140, 140, 140);
  for (int i = 0; i < kSeriesColours; ++i) {
    pls.scol0(kFirstSeries + i, kSeriesRgb[i][0], kSeriesRgb[i][1], kSeriesRgb[i][2]);
  }
  pls.init();
  pls.adv(0);
}

void PageTitle(plstream& pls, const std::string& title, const std::string& subtitle, double y) {
  pls.vpor(0.0, 1.0, 0.0, 1.0);
  pls.wind(0.0, 1.0, 0.0, 1.0);
  pls.col0(kInk);
  pls.schr(0.0, 0.9);
  pls.ptex(0.5, y, 1.0, 0.0, 0.5, Escaped(title).c_str());
  if (!subtitle.empty()) {
    pls.schr(0.0, 0.6);
    pls.ptex(0.5, y - 0.025, 1.0, 0.0, 0.5, subtitle.c_str());
  }
}

// ---- Nyquist array ------------------------------------------------------------------------------

void CheckNyquistData(const std::vector<MatXc>& G, const VecX& w, const GershgorinBands& bands,
                      const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                      const std::string& path) {
  if (G.empty()) throw RunError(fmt::format("{}: nothing to plot: no frequencies", path));
  const Eigen::Index n = G.front().rows(), N = static_cast<Eigen::Index>(G.size());
  if (n == 0 || G.front().cols() != n) {
    throw RunError(
        fmt::format("{}: the Nyquist array needs a square G, got {}x{}", path, n, G.front().cols()));
  }
  if (w.size() != N)
    throw RunError(fmt::format("{}: {} response matrices for {} frequencies", path, N, w.size()));
  if (bands.centre.rows() != n || bands.centre.cols() != N || bands.row_radius.rows() != n ||
      bands.row_radius.cols() != N) {
    throw RunError(fmt::format("{}: Gershgorin bands are {}x{} (radii {}x{}) for a {}x{} G at {} frequencies",
                               path, bands.centre.rows(), bands.centre.cols(), bands.row_radius.rows(),
                               bands.row_radius.cols(), n, n, N));
  }
  if ((!outputs.empty() && static_cast<Eigen::Index>(outputs.size()) != n) ||
      (!inputs.empty() && static_cast<Eigen::Index>(inputs.size()) != n)) {
    throw InputError(fmt::format("{}: {} output and {} input names for a {}x{} G", path, outputs.size(),
                                 inputs.size(), n, n));
  }
  for (Eigen::Index k = 0; k < N; ++k) {
    if (!std::isfinite(w(k))) throw RunError(fmt::format("{}: frequency {} is not finite", path, k + 1));
    const MatXc& g = G[static_cast<size_t>(k)];
    if (g.rows() != n || g.cols() != n) {
      throw RunError(fmt::format("{}: G is {}x{} at frequency {}, {}x{} at the first", path, g.rows(),
                                 g.cols(), k + 1, n, n));
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        if (!std::isfinite(g(i, j).real()) || !std::isfinite(g(i, j).imag())) {
          throw RunError(fmt::format("{}: G({},{}) is not finite at w = {} rad/s", path, i + 1, j + 1, w(k)));
        }
      }
      const std::complex<double> c = bands.centre(i, k);
      const double r = bands.row_radius(i, k);
      if (!std::isfinite(c.real()) || !std::isfinite(c.imag()) || !std::isfinite(r) || r < 0.0) {
        throw RunError(
            fmt::format("{}: Gershgorin disc {} is not finite at w = {} rad/s", path, i + 1, w(k)));
      }
    }
  }
}

struct NyquistPanel {
  std::vector<PLFLT> re, im;
  // Discs, diagonal panels only.
  std::vector<PLFLT> disc_re, disc_im, disc_r;
  std::string label;
};

void DrawNyquistPanel(plstream& pls, const NyquistPanel& p, const Viewport& v) {
  // The origin is always in range: whether curves and discs enclose it is what the array is for.
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
  for (size_t k = 0; k < p.re.size(); ++k) {
    x_lo = std::min(x_lo, p.re[k]);
    x_hi = std::max(x_hi, p.re[k]);
    y_lo = std::min(y_lo, p.im[k]);
    y_hi = std::max(y_hi, p.im[k]);
  }
  for (size_t k = 0; k < p.disc_r.size(); ++k) {
    x_lo = std::min(x_lo, p.disc_re[k] - p.disc_r[k]);
    x_hi = std::max(x_hi, p.disc_re[k] + p.disc_r[k]);
    y_lo = std::min(y_lo, p.disc_im[k] - p.disc_r[k]);
    y_hi = std::max(y_hi, p.disc_im[k] + p.disc_r[k]);
  }
  AxisRange(x_lo, x_hi, 0.05, &x_lo, &x_hi);
  AxisRange(y_lo, y_hi, 0.05, &y_lo, &y_hi);

  pls.vpor(v.x0, v.x1, v.y0, v.y1);
  pls.wind(x_lo, x_hi, y_lo, y_hi);
  pls.schr(0.0, 0.42);
  const double x_tick = NiceStep(x_hi - x_lo, 4), y_tick = NiceStep(y_hi - y_lo, 4);
  pls.col0(kGrid);
  pls.width(1.0);
  pls.box("g", x_tick, 0, "g", y_tick, 0);
  pls.col0(kAxis);
  pls.box("a", 0.0, 0, "a", 0.0, 0);  // the real and imaginary axes through the origin

  // Polygons, not plarc: the cairo driver draws an arc through a scaled transform, and a radius
  // that is zero or tiny in device units puts the cairo context into its (sticky) error state,
  // silently blanking the rest of the page.
  if (!p.disc_r.empty()) {
    pls.col0(kDisc);
    pls.width(1.0);
    constexpr int kSides = 96;
    std::vector<PLFLT> cos_t(kSides + 1), sin_t(kSides + 1), cx(kSides + 1), cy(kSides + 1);
    for (size_t t = 0; t <= kSides; ++t) {
      cos_t[t] = std::cos(2.0 * std::numbers::pi * static_cast<double>(t) / kSides);
      sin_t[t] = std::sin(2.0 * std::numbers::pi * static_cast<double>(t) / kSides);
    }
    for (size_t k = 0; k < p.disc_r.size(); ++k) {
      if (!(p.disc_r[k] > 0.0)) continue;
      for (size_t t = 0; t <= kSides; ++t) {
        cx[t] = p.disc_re[k] + p.disc_r[k] * cos_t[t];
        cy[t] = p.disc_im[k] + p.disc_r[k] * sin_t[t];
      }
      pls.line(kSides + 1, cx.data(), cy.data());
    }
  }

  pls.col0(kCurve);
  pls.width(2.0);
  pls.line(static_cast<PLINT>(p.re.size()), p.re.data(), p.im.data());
  pls.width(1.0);
  pls.ssym(0.0, 0.5);
  pls.poin(1, p.re.data(), p.im.data(), kSymbolCircle);  // the low-frequency end
  pls.col0(kInk);
  const PLFLT zero = 0.0;
  pls.poin(1, &zero, &zero, kSymbolPlus);

  pls.col0(kInk);
  pls.box("bcnst", x_tick, 0, "bcnst", y_tick, 0);
  pls.schr(0.0, 0.55);
  pls.mtex("t", 0.6, 0.5, 0.5, Escaped(p.label).c_str());
}

void RenderNyquistArray(const std::vector<MatXc>& G, const VecX& w, const GershgorinBands& bands,
                        const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                        const std::string& file, const std::string& title) {
  const int n_full = static_cast<int>(G.front().rows());
  const int n = std::min(n_full, kMaxArray);
  const int N = static_cast<int>(G.size());
  const int page_px = 340 * std::max(n, 3) + 120;
  plstream pls;
  Begin(pls, file, page_px, page_px);

  const std::string shown =
      n < n_full ? fmt::format(" (top-left {}x{} of {}x{})", n, n, n_full, n_full) : std::string();
  PageTitle(pls, title,
            fmt::format("Re/Im of G#dij#u(j#gw), {} frequencies from {:.3g} to {:.3g} rad/s{}; orange: row "
                        "Gershgorin discs; o: lowest frequency; +: origin",
                        N, w(0), w(N - 1), shown),
            0.975);

  // Gaps leave room for PLplot's "(x10^k)" axis multipliers, which sit outside the panel corners.
  constexpr double kLeft = 0.045, kRight = 0.965, kBottom = 0.035, kTop = 0.91;
  const double gap_x = 0.04, gap_y = 0.04;
  const double pw = (kRight - kLeft - (n - 1) * gap_x) / n;
  const double ph = (kTop - kBottom - (n - 1) * gap_y) / n;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      NyquistPanel p;
      p.re.resize(static_cast<size_t>(N));
      p.im.resize(static_cast<size_t>(N));
      for (int k = 0; k < N; ++k) {
        p.re[static_cast<size_t>(k)] = G[static_cast<size_t>(k)](i, j).real();
        p.im[static_cast<size_t>(k)] = G[static_cast<size_t>(k)](i, j).imag();
      }
      if (i == j) {
        for (int k = 0; k < N; ++k) {
          p.disc_re.push_back(bands.centre(i, k).real());
          p.disc_im.push_back(bands.centre(i, k).imag());
          p.disc_r.push_back(bands.row_radius(i, k));
        }
      }
      const std::string out = outputs.empty() ? fmt::format("y{}", i + 1) : outputs[static_cast<size_t>(i)];
      const std::string in = inputs.empty() ? fmt::format("u{}", j + 1) : inputs[static_cast<size_t>(j)];
      p.label = out + " / " + in;
      const double x0 = kLeft + j * (pw + gap_x);
      const double y1 = kTop - i * (ph + gap_y);
      DrawNyquistPanel(pls, p, {x0, x0 + pw, y1 - ph, y1});
    }
  }
  // The plstream destructor (plend1) finishes the page and closes the file.
}

// ---- Singular values ----------------------------------------------------------------------------

void CheckSigmaData(const SigmaResult& s, const std::string& path) {
  const Eigen::Index N = s.w_rad_s.size();
  if (N == 0 || s.singular_values.rows() == 0) {
    throw RunError(fmt::format("{}: nothing to plot: no frequencies or no singular values", path));
  }
  if (s.singular_values.cols() != N || s.condition_number.size() != N) {
    throw RunError(fmt::format("{}: {} frequencies but {}x{} singular values and {} condition numbers", path,
                               N, s.singular_values.rows(), s.singular_values.cols(),
                               s.condition_number.size()));
  }
  for (Eigen::Index k = 0; k < N; ++k) {
    const double w = s.w_rad_s(k);
    if (!std::isfinite(w) || !(w > 0.0)) {
      throw RunError(fmt::format("{}: frequency {} is {} rad/s; a log axis needs finite positive values",
                                 path, k + 1, w));
    }
    for (Eigen::Index i = 0; i < s.singular_values.rows(); ++i) {
      const double v = s.singular_values(i, k);
      if (!std::isfinite(v) || !(v > 0.0)) {
        throw RunError(
            fmt::format("{}: singular value {} is {} at w = {} rad/s; a log axis needs finite "
                        "positive values",
                        path, i + 1, v, w));
      }
    }
    if (!std::isfinite(s.condition_number(k))) {
      throw RunError(
          fmt::format("{}: the condition number is {} at w = {} rad/s", path, s.condition_number(k), w));
    }
  }
}

void FrequencyAxes(plstream& pls, const Viewport& v, double lw_lo, double lw_hi, double y_lo, double y_hi,
                   bool log_y, const char* ylabel, const char* heading) {
  pls.vpor(v.x0, v.x1, v.y0, v.y1);
  pls.wind(lw_lo, lw_hi, y_lo, y_hi);
  pls.schr(0.0, 0.6);
  pls.col0(kGrid);
  pls.width(1.0);
  pls.box(log_y ? "ghl" : "gl", 0.0, 0, log_y ? "ghl" : "g", 0.0, 0);
  pls.col0(kInk);
  pls.box("bcnstl", 0.0, 0, log_y ? "bcnstvl" : "bcnstv", 0.0, 0);
  pls.mtex("b", 3.0, 0.5, 0.5, "frequency #gw [rad/s]");
  pls.mtex("l", 5.0, 0.5, 0.5, ylabel);
  pls.schr(0.0, 0.75);
  pls.mtex("t", 1.0, 0.5, 0.5, heading);
}

void RenderSingularValues(const SigmaResult& s, const std::string& file, const std::string& title) {
  const Eigen::Index N = s.w_rad_s.size(), m = s.singular_values.rows();
  plstream pls;
  Begin(pls, file, 1500, 1250);
  PageTitle(pls, title, "", 0.97);

  std::vector<PLFLT> lw(static_cast<size_t>(N)), y(static_cast<size_t>(N));
  for (Eigen::Index k = 0; k < N; ++k) lw[static_cast<size_t>(k)] = std::log10(s.w_rad_s(k));
  double lw_lo = lw.front(), lw_hi = lw.back();
  if (N == 1 || !(lw_hi > lw_lo))
    AxisRange(*std::min_element(lw.begin(), lw.end()), *std::max_element(lw.begin(), lw.end()), 0.0, &lw_lo,
              &lw_hi);

  // Log-log panel: PLplot's log axes take log10 data.
  double sv_lo = 0.0, sv_hi = 0.0;
  AxisRange(std::log10(s.singular_values.minCoeff()), std::log10(s.singular_values.maxCoeff()), 0.04, &sv_lo,
            &sv_hi);
  const Viewport top{0.09, 0.86, 0.56, 0.92};
  FrequencyAxes(pls, top, lw_lo, lw_hi, sv_lo, sv_hi, true, "#gs#di#u(G(j#gw))", "Singular values");
  pls.width(2.0);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index k = 0; k < N; ++k) y[static_cast<size_t>(k)] = std::log10(s.singular_values(i, k));
    pls.col0(kFirstSeries + static_cast<PLINT>(i % kSeriesColours));
    if (N == 1) {
      pls.poin(1, lw.data(), y.data(), 17);
    } else {
      pls.line(static_cast<PLINT>(N), lw.data(), y.data());
    }
  }
  pls.width(1.0);
  // Legend to the right of the panel, outside the data.
  pls.vpor(top.x1 + 0.015, 0.99, top.y0, top.y1);
  pls.wind(0.0, 1.0, 0.0, 1.0);
  pls.schr(0.0, 0.65);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double yy = 0.95 - 0.07 * static_cast<double>(i);
    if (yy < 0.0) break;
    pls.col0(kFirstSeries + static_cast<PLINT>(i % kSeriesColours));
    pls.width(2.0);
    pls.join(0.02, yy, 0.3, yy);
    pls.width(1.0);
    pls.col0(kInk);
    pls.ptex(0.38, yy, 1.0, 0.0, 0.0, fmt::format("#gs#d{}#u", i + 1).c_str());
  }

  // The condition number can span decades (an integrator, a nearly singular B); a linear axis then
  // shows only the peak, so it turns logarithmic beyond two decades.
  const double c_min = s.condition_number.minCoeff(), c_max = s.condition_number.maxCoeff();
  const bool log_c = c_min > 0.0 && c_max / c_min > 100.0;
  for (Eigen::Index k = 0; k < N; ++k) {
    y[static_cast<size_t>(k)] = log_c ? std::log10(s.condition_number(k)) : s.condition_number(k);
  }
  double c_lo = 0.0, c_hi = 0.0;
  const auto [y_min, y_max] = std::minmax_element(y.begin(), y.end());
  AxisRange(*y_min, *y_max, 0.04, &c_lo, &c_hi);
  const Viewport bottom{0.09, 0.86, 0.08, 0.44};
  FrequencyAxes(pls, bottom, lw_lo, lw_hi, c_lo, c_hi, log_c, "#gs#dmax#u / #gs#dmin#u",
                "Condition number #gg(G(j#gw))");
  pls.col0(kCurve);
  pls.width(2.0);
  if (N == 1) {
    pls.poin(1, lw.data(), y.data(), 17);
  } else {
    pls.line(static_cast<PLINT>(N), lw.data(), y.data());
  }
  pls.width(1.0);
}

}  // namespace

void PlotNyquistArray(const std::vector<MatXc>& G, const VecX& w, const GershgorinBands& bands,
                      const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                      const std::string& png_path, const std::string& title) {
  CheckNyquistData(G, w, bands, outputs, inputs, png_path);
  // Render returns only after its plstream is destroyed, i.e. the PNG is complete and closed.
  WriteFileAtomically(png_path, [&](const std::string& tmp) {
    RenderNyquistArray(G, w, bands, outputs, inputs, tmp, title);
  });
}

void PlotSingularValues(const SigmaResult& s, const std::string& png_path, const std::string& title) {
  CheckSigmaData(s, png_path);
  WriteFileAtomically(png_path, [&](const std::string& tmp) { RenderSingularValues(s, tmp, title); });
}

}  // namespace rovbench
