#include "rovbench/report/suite_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string_view>
#include <utility>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/scorecard.h"

namespace rovbench {

namespace {

// The plots are hand-written inline SVG rather than PLplot figures: PLplot writes PNG files next to
// the page, and a page that must stay one file would have to embed them as base64 images (a third
// larger, blurry when zoomed, with no text to search or test). Polylines of screen coordinates are
// all these line plots need, and the browser draws them without any script.

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Text for HTML element content and attribute values (always double-quoted here).
std::string Escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A figure for the tables. NaN (a failed run, a family of which no sample succeeded) is an em
// dash; an infinity, which only a settling time should be (MetricText), is a plain infinity sign.
std::string Number(double v, const char* spec = "{:.4g}") {
  if (std::isnan(v)) return "\u2014";
  if (std::isinf(v)) return v > 0 ? "\u221e" : "\u2212\u221e";
  return fmt::format(fmt::runtime(spec), v);
}

bool IsSettling(int metric) {
  return metric == static_cast<int>(SuiteMetric::PositionSettling) ||
         metric == static_cast<int>(SuiteMetric::HeadingSettling);
}

// A metric's value: +inf settling is "never" (the error never stayed within its band).
std::string MetricText(int metric, double v) {
  if (IsSettling(metric) && std::isinf(v) && v > 0) return "never";
  return Number(v);
}

// A header for the scorecard's narrow columns: "position_iae [m s]" may break after the underscore.
std::string BreakableHeader(const std::string& text) {
  std::string out;
  for (const char c : Escape(text)) {
    out += c;
    if (c == '_') out += "<wbr>";
  }
  return out;
}

std::string MetricHeader(int metric) {
  const SuiteMetricInfo& info = SuiteMetrics()[static_cast<std::size_t>(metric)];
  return fmt::format("{} [{}]", info.name, info.unit);
}

bool IsFamily(const ScenarioScore& s) { return s.samples > 1; }

// The scorecard's metric columns.
constexpr SuiteMetric kKeyMetrics[] = {
    SuiteMetric::PositionIae,   SuiteMetric::PositionRms, SuiteMetric::PositionMax,
    SuiteMetric::PositionFinal, SuiteMetric::HeadingRms,  SuiteMetric::Effort,
    SuiteMetric::TimeSaturated, SuiteMetric::MaxRoll,     SuiteMetric::MaxPitch,
};

// ---------------------------------------------------------------------------------------------
// Plots

// One line of a plot, in data units. `curve`: not a function of time (the horizontal track), so
// downsampling keeps the extremes of both coordinates.
struct Line {
  std::string series;  // data-series attribute: "run", "reference", "baseline", "T1", ...
  std::string label;   // legend text
  std::string color;
  std::string dash;  // stroke-dasharray, "" for solid
  std::vector<double> x;
  std::vector<double> y;
  bool curve = false;
};

struct HorizontalRule {  // a dashed level across the plot, e.g. a command limit
  double y;
  std::string label;
};

struct Plot {
  std::string kind;  // data-plot attribute
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Line> lines;
  std::vector<HorizontalRule> rules;
  std::vector<std::pair<double, double>> targets;  // (x, y) markers: the reference's end point
  bool equal_scales = false;                       // the track: a metre is as long across as up
  bool y_down = false;                             // depth: larger values lower on the page
  bool x_tight = false;  // time axes end at the first and last sample, without padding
  int width = 600;
  int height = 300;
};

Plot NewPlot(std::string kind, std::string title, std::string x_label, std::string y_label) {
  Plot p;
  p.kind = std::move(kind);
  p.title = std::move(title);
  p.x_label = std::move(x_label);
  p.y_label = std::move(y_label);
  return p;
}

// The samples of [begin, end) to draw. All of them when they fit in max_points; else the first and
// the last and, in each of equal buckets between, the samples holding the minimum and maximum of y
// (and of x for a curve), in order. A spike of one sample therefore still shows, which striding
// would miss, and the polyline has at most max_points points (max_points >= 6).
std::vector<std::size_t> PickSamples(const std::vector<double>& x, const std::vector<double>& y,
                                     std::size_t begin, std::size_t end, bool curve, std::size_t max_points) {
  std::vector<std::size_t> out;
  const std::size_t n = end - begin;
  if (n <= max_points) {
    for (std::size_t i = begin; i < end; ++i) out.push_back(i);
    return out;
  }
  const std::size_t per_bucket = curve ? 4 : 2;
  const std::size_t buckets = (max_points - 2) / per_bucket;
  const std::size_t inner = n - 2;  // the samples between the first and the last
  out.reserve(2 + buckets * per_bucket);
  out.push_back(begin);
  std::vector<std::size_t> picks;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = begin + 1 + inner * b / buckets;
    const std::size_t hi = begin + 1 + inner * (b + 1) / buckets;
    if (lo == hi) continue;
    picks.clear();
    auto extremes = [&](const std::vector<double>& v) {
      const auto first = v.begin() + static_cast<std::ptrdiff_t>(lo);
      const auto last = v.begin() + static_cast<std::ptrdiff_t>(hi);
      const auto [mn, mx] = std::minmax_element(first, last);
      picks.push_back(static_cast<std::size_t>(mn - v.begin()));
      picks.push_back(static_cast<std::size_t>(mx - v.begin()));
    };
    extremes(y);
    if (curve) extremes(x);
    std::sort(picks.begin(), picks.end());
    picks.erase(std::unique(picks.begin(), picks.end()), picks.end());
    out.insert(out.end(), picks.begin(), picks.end());
  }
  out.push_back(end - 1);
  return out;
}

// Maps a data interval onto a pixel interval (p0 at lo, p1 at hi; p1 < p0 for upward axes).
struct Scale {
  double lo = 0.0;
  double hi = 1.0;
  double p0 = 0.0;
  double p1 = 1.0;
  double operator()(double v) const { return p0 + (v - lo) / (hi - lo) * (p1 - p0); }
};

// The smallest and largest finite values of the lines' chosen coordinate (and the extra values).
void FiniteRange(const Plot& plot, bool x_axis, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity();
  *hi = -std::numeric_limits<double>::infinity();
  auto take = [&](double v) {
    if (!std::isfinite(v)) return;
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  };
  for (const Line& l : plot.lines) {
    for (const double v : x_axis ? l.x : l.y) take(v);
  }
  for (const auto& [tx, ty] : plot.targets) take(x_axis ? tx : ty);
  if (*lo > *hi) {  // nothing finite: an arbitrary unit range keeps the frame drawable
    *lo = 0.0;
    *hi = 1.0;
  }
}

// A padded axis range. An empty or tiny span (a constant depth, a zero error) is widened around its
// middle, as the PLplot figures do, so the line sits mid-plot with readable ticks.
void PadRange(double lo, double hi, double pad_fraction, double* out_lo, double* out_hi) {
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  const double span = hi - lo;
  if (span <= 1e-9 * magnitude || span < 1e-12) {
    const double mid = 0.5 * (lo + hi);
    const double pad = std::abs(mid) > 1e-9 ? 0.1 * std::abs(mid) : 1.0;
    *out_lo = mid - pad;
    *out_hi = mid + pad;
    return;
  }
  *out_lo = lo - pad_fraction * span;
  *out_hi = hi + pad_fraction * span;
}

// Tick positions at a 1-2-5 step giving about `target` ticks, and the decimals their labels need.
std::vector<double> Ticks(double lo, double hi, int target, int* decimals) {
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / magnitude;
  const double step = (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * magnitude;
  *decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return ticks;
}

// Screen coordinates are written to 0.1 px, finer than any screen shows at the page's scale.
double Pixel(double v) { return std::round(10.0 * v) / 10.0; }
std::string Coord(double v) { return fmt::format("{:.1f}", v); }

bool InBetween(double a, double b, double c) { return std::min(a, c) <= b && b <= std::max(a, c); }

// The points without those inside a horizontal or vertical stretch (a held set-point, an error that
// has settled to the same pixel row): dropping them changes no pixel drawn, and a constant
// reference shrinks from the whole budget to its two ends.
std::vector<std::pair<double, double>> WithoutStraightRuns(const std::vector<std::pair<double, double>>& p) {
  std::vector<std::pair<double, double>> kept;
  kept.reserve(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!kept.empty() && k + 1 < p.size()) {
      const auto& [ax, ay] = kept.back();
      const auto& [bx, by] = p[k];
      const auto& [cx, cy] = p[k + 1];
      const bool flat = ay == by && by == cy && InBetween(ax, bx, cx);
      const bool upright = ax == bx && bx == cx && InBetween(ay, by, cy);
      if (flat || upright) continue;
    }
    kept.push_back(p[k]);
  }
  return kept;
}

// A rough width of `text` at the legend's 11 px sans-serif, for laying the legend out without a
// browser: 6.2 px per character (UTF-8 continuation bytes do not count).
double TextWidth(const std::string& text) {
  double n = 0;
  for (const char c : text) {
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) n += 1.0;
  }
  return 6.2 * n;
}

// A legend label of at most kLegendChars characters, cut with an ellipsis, so that one long
// controller label cannot run out of the plot (the header gives it whole).
constexpr std::size_t kLegendChars = 48;
std::string Shortened(const std::string& text) {
  std::vector<std::size_t> starts;  // the byte where each UTF-8 character starts
  for (std::size_t i = 0; i < text.size(); ++i) {
    if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) starts.push_back(i);
  }
  if (starts.size() <= kLegendChars) return text;
  return text.substr(0, starts[kLegendChars - 1]) + "\u2026";
}

std::string RenderPlot(const Plot& plot) {
  constexpr double kRight = 16, kBottom = 42, kTitle = 22;
  const double w = plot.width, h = plot.height;

  // The ranges are the data's: a rule (the command limits, far from commands that never come near
  // them) is drawn only where it falls inside, so that it cannot squash the lines.
  double xlo, xhi, ylo, yhi;
  FiniteRange(plot, true, &xlo, &xhi);
  FiniteRange(plot, false, &ylo, &yhi);
  if (!(plot.x_tight && xhi > xlo)) PadRange(xlo, xhi, 0.04, &xlo, &xhi);
  PadRange(ylo, yhi, 0.06, &ylo, &yhi);
  std::vector<HorizontalRule> rules;
  for (const HorizontalRule& r : plot.rules) {
    if (r.y >= ylo && r.y <= yhi) rules.push_back(r);
  }
  // The left margin fits the widest y tick label (a depth held at 1 m within micrometres needs
  // "1.00001"), at 7 px a digit, one more for the ticks of the widened track, and the rotated axis
  // label: on the provisional ticks of the plot height without a legend, close enough.
  double widest = 0.0;
  {
    int decimals = 0;
    const int target = std::max(3, static_cast<int>((h - kBottom - kTitle - 24) / 45));
    for (const double v : Ticks(ylo, yhi, target, &decimals)) {
      widest = std::max(widest, 7.0 * static_cast<double>(fmt::format("{:.{}f}", v, decimals).size()));
    }
  }
  const double kLeft = std::max(62.0, widest + 7.0 + 32.0);

  // The legend flows in rows above the plot area.
  struct Entry {
    std::string label, color, dash;
    bool marker;
  };
  std::vector<Entry> entries;
  for (const Line& l : plot.lines) entries.push_back({Shortened(l.label), l.color, l.dash, false});
  if (!rules.empty()) entries.push_back({rules.front().label, "#888888", "2 3", false});
  if (!plot.targets.empty()) entries.push_back({"target", "#333333", "", true});
  std::vector<std::pair<double, int>> entry_pos;  // x and row
  {
    double ex = kLeft;
    int row = 0;
    for (const Entry& e : entries) {
      const double ew = 26 + TextWidth(e.label) + 14;
      if (ex + ew > w - kRight && ex > kLeft) {
        ++row;
        ex = kLeft;
      }
      entry_pos.emplace_back(ex, row);
      ex += ew;
    }
  }
  const int legend_rows = entries.empty() ? 0 : entry_pos.back().second + 1;
  const double top = kTitle + 16.0 * legend_rows + 8;
  const double plot_l = kLeft, plot_r = w - kRight, plot_t = top, plot_b = h - kBottom;

  if (plot.equal_scales) {  // widen the shorter extent so that both axes have the same m/px
    const double per_px = std::max((xhi - xlo) / (plot_r - plot_l), (yhi - ylo) / (plot_b - plot_t));
    const double xmid = 0.5 * (xlo + xhi), ymid = 0.5 * (ylo + yhi);
    xlo = xmid - 0.5 * per_px * (plot_r - plot_l);
    xhi = xmid + 0.5 * per_px * (plot_r - plot_l);
    ylo = ymid - 0.5 * per_px * (plot_b - plot_t);
    yhi = ymid + 0.5 * per_px * (plot_b - plot_t);
  }
  const Scale sx{xlo, xhi, plot_l, plot_r};
  const Scale sy = plot.y_down ? Scale{ylo, yhi, plot_t, plot_b} : Scale{ylo, yhi, plot_b, plot_t};

  std::string s = fmt::format(
      "<svg class=\"plot\" data-plot=\"{}\" viewBox=\"0 0 {} {}\" width=\"{}\" height=\"{}\" role=\"img\">\n"
      "<title>{}</title>\n",
      plot.kind, plot.width, plot.height, plot.width, plot.height, Escape(plot.title));
  s += fmt::format("<text class=\"plot-title\" x=\"{}\" y=\"15\">{}</text>\n", Coord(plot_l),
                   Escape(plot.title));
  s += fmt::format("<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n", Coord(plot_l),
                   Coord(plot_t), Coord(plot_r - plot_l), Coord(plot_b - plot_t));

  // Grid and tick labels.
  int xdec = 0, ydec = 0;
  const int x_target = std::max(3, static_cast<int>((plot_r - plot_l) / 90));
  const int y_target = std::max(3, static_cast<int>((plot_b - plot_t) / 45));
  s += "<g class=\"ticks\">\n";
  for (const double v : Ticks(xlo, xhi, x_target, &xdec)) {
    const double px = sx(v);
    s += fmt::format(
        "<line class=\"grid\" x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>"
        "<text x=\"{0}\" y=\"{3}\" text-anchor=\"middle\">{4:.{5}f}</text>\n",
        Coord(px), Coord(plot_t), Coord(plot_b), Coord(plot_b + 14), v, xdec);
  }
  for (const double v : Ticks(ylo, yhi, y_target, &ydec)) {
    const double py = sy(v);
    s += fmt::format(
        "<line class=\"grid\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>"
        "<text x=\"{3}\" y=\"{4}\" text-anchor=\"end\">{5:.{6}f}</text>\n",
        Coord(plot_l), Coord(py), Coord(plot_r), Coord(plot_l - 5), Coord(py + 4), v, ydec);
  }
  s += "</g>\n";
  s += fmt::format("<text class=\"axis-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                   Coord(0.5 * (plot_l + plot_r)), Coord(h - 8), Escape(plot.x_label));
  s += fmt::format(
      "<text class=\"axis-label\" transform=\"translate(14 {}) rotate(-90)\" "
      "text-anchor=\"middle\">{}</text>\n",
      Coord(0.5 * (plot_t + plot_b)), Escape(plot.y_label));

  for (const HorizontalRule& r : rules) {
    s += fmt::format("<line class=\"rule\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n", Coord(plot_l),
                     Coord(sy(r.y)), Coord(plot_r));
  }

  // The lines, split where a sample is not finite (a run that blew up), each piece reduced to at
  // most kSuiteReportMaxPolylinePoints points by PickSamples, its share of the budget by length.
  for (const Line& l : plot.lines) {
    const std::size_t n = std::min(l.x.size(), l.y.size());
    std::vector<std::pair<std::size_t, std::size_t>> pieces;
    std::size_t finite = 0;
    for (std::size_t i = 0; i < n;) {
      if (!std::isfinite(l.x[i]) || !std::isfinite(l.y[i])) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < n && std::isfinite(l.x[j]) && std::isfinite(l.y[j])) ++j;
      pieces.emplace_back(i, j);
      finite += j - i;
      i = j;
    }
    for (const auto& [b, e] : pieces) {
      const std::size_t budget = std::max<std::size_t>(
          6, kSuiteReportMaxPolylinePoints * (e - b) / std::max<std::size_t>(finite, 1));
      std::vector<std::size_t> idx = PickSamples(l.x, l.y, b, e, l.curve, budget);
      if (idx.size() == 1) idx.push_back(idx.front());  // a lone sample: a dot by the round caps
      std::vector<std::pair<double, double>> pixels;
      pixels.reserve(idx.size());
      for (const std::size_t i : idx) pixels.emplace_back(Pixel(sx(l.x[i])), Pixel(sy(l.y[i])));
      std::string points;
      points.reserve(idx.size() * 12);
      for (const auto& [px, py] : WithoutStraightRuns(pixels)) {
        if (!points.empty()) points += ' ';
        points += Coord(px);
        points += ',';
        points += Coord(py);
      }
      s +=
          fmt::format("<polyline data-series=\"{}\" stroke=\"{}\"{} points=\"{}\"/>\n", Escape(l.series),
                      l.color, l.dash.empty() ? "" : fmt::format(" stroke-dasharray=\"{}\"", l.dash), points);
    }
  }
  for (const auto& [tx, ty] : plot.targets) {
    if (!std::isfinite(tx) || !std::isfinite(ty)) continue;
    s +=
        fmt::format("<circle class=\"target\" cx=\"{}\" cy=\"{}\" r=\"4\"/>\n", Coord(sx(tx)), Coord(sy(ty)));
  }

  // The legend.
  s += "<g class=\"legend\">\n";
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Entry& e = entries[k];
    const double ex = entry_pos[k].first;
    const double ey = kTitle + 16.0 * entry_pos[k].second + 8;
    if (e.marker) {
      s += fmt::format("<circle class=\"target\" cx=\"{}\" cy=\"{}\" r=\"4\"/>", Coord(ex + 11), Coord(ey));
    } else {
      s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\"{4}/>", Coord(ex),
                       Coord(ey), Coord(ex + 22), e.color,
                       e.dash.empty() ? "" : fmt::format(" stroke-dasharray=\"{}\"", e.dash));
    }
    s += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>\n", Coord(ex + 26), Coord(ey + 4), Escape(e.label));
  }
  s += "</g>\n</svg>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// The plots of one scenario

constexpr const char* kRunColor = "#1f6fb4";
constexpr const char* kBaselineColor = "#e8741c";
constexpr const char* kReferenceColor = "#333333";
constexpr const char* kReferenceDash = "6 4";
// One colour per thruster (Tableau 10, without the run's and baseline's blue and orange first).
constexpr const char* kThrusterColors[] = {"#2ca02c", "#d62728", "#9467bd", "#8c564b",
                                           "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::vector<double> Row(const MatX& m, int row) {
  std::vector<double> v(static_cast<std::size_t>(m.cols()));
  for (Eigen::Index k = 0; k < m.cols(); ++k) v[static_cast<std::size_t>(k)] = m(row, k);
  return v;
}

std::vector<double> Times(const ClosedLoopResult& r) {
  return std::vector<double>(r.t.data(), r.t.data() + r.t.size());
}

// Degrees: psi in radians would give tick labels like 0.5236.
std::vector<double> Degrees(std::vector<double> v) {
  for (double& a : v) a *= 180.0 / std::numbers::pi;
  return v;
}

// |eta_d,xyz - eta_xyz| [m] per sample; NaN where the log has no reference.
std::vector<double> PositionError(const ClosedLoopResult& r) {
  std::vector<double> e(static_cast<std::size_t>(r.samples()), kNaN);
  if (r.reference.rows() < 3 || r.reference.cols() != r.samples() || r.states.rows() < 3) return e;
  for (int k = 0; k < r.samples(); ++k) {
    e[static_cast<std::size_t>(k)] = (r.reference.block(0, k, 3, 1) - r.states.block(0, k, 3, 1)).norm();
  }
  return e;
}

bool HasReference(const ClosedLoopResult& r) {
  return r.reference.rows() == 6 && r.reference.cols() == r.samples();
}

// The three kinds of line of a state plot: the run, its reference and the baseline.
void AddStateLines(Plot* plot, const ClosedLoopResult& run, const ClosedLoopResult* baseline,
                   const std::string& run_label, int x_row, int y_row, bool degrees) {
  auto data = [&](const ClosedLoopResult& r, const MatX& m, int row) {
    if (row < 0) return Times(r);
    std::vector<double> v = Row(m, row);
    return degrees ? Degrees(std::move(v)) : v;
  };
  if (HasReference(run)) {
    plot->lines.push_back({"reference", "reference", kReferenceColor, kReferenceDash,
                           data(run, run.reference, x_row), data(run, run.reference, y_row), x_row >= 0});
  }
  if (baseline != nullptr) {
    plot->lines.push_back({"baseline", "PID-P baseline", kBaselineColor, "",
                           data(*baseline, baseline->states, x_row), data(*baseline, baseline->states, y_row),
                           x_row >= 0});
  }
  plot->lines.push_back({"run", run_label, kRunColor, "", data(run, run.states, x_row),
                         data(run, run.states, y_row), x_row >= 0});
}

std::string ScenarioPlots(const SuiteRunLog& log, const std::string& run_label, const Vehicle& vehicle) {
  const ClosedLoopResult& run = log.run;
  const ClosedLoopResult* baseline =
      log.baseline && log.baseline->samples() > 0 && log.baseline->states.rows() == 12 ? &*log.baseline
                                                                                       : nullptr;
  std::string s = "<div class=\"plots\">\n";

  {  // The track: x (north) up, y (east) to the right, as on a chart.
    Plot p = NewPlot("trajectory", "Horizontal track (north up)", "y (east) [m]", "x (north) [m]");
    p.equal_scales = true;
    p.width = 600;
    p.height = 460;
    AddStateLines(&p, run, baseline, run_label, 1, 0, false);
    if (HasReference(run)) {
      p.targets.emplace_back(run.reference(1, run.samples() - 1), run.reference(0, run.samples() - 1));
    }
    s += RenderPlot(p);
  }
  {
    Plot p = NewPlot("depth", "Depth", "t [s]", "z (down) [m]");
    p.y_down = true;
    p.x_tight = true;
    AddStateLines(&p, run, baseline, run_label, -1, 2, false);
    s += RenderPlot(p);
  }
  {
    Plot p = NewPlot("error", "Position error |\u03b7d,xyz \u2212 \u03b7xyz|", "t [s]", "error [m]");
    p.x_tight = true;
    if (baseline != nullptr) {
      p.lines.push_back({"baseline", "PID-P baseline", kBaselineColor, "", Times(*baseline),
                         PositionError(*baseline), false});
    }
    p.lines.push_back({"run", run_label, kRunColor, "", Times(run), PositionError(run), false});
    s += RenderPlot(p);
  }
  {
    Plot p = NewPlot("heading", "Heading", "t [s]", "\u03c8 [deg]");
    p.x_tight = true;
    AddStateLines(&p, run, baseline, run_label, -1, 5, true);
    s += RenderPlot(p);
  }
  {
    Plot p = NewPlot("commands", fmt::format("Thruster commands ({})", run_label), "t [s]", "u [V]");
    p.x_tight = true;
    const int n = static_cast<int>(run.commands.rows());
    if (run.commands.cols() == run.samples()) {
      for (int j = 0; j < n; ++j) {
        const std::string name = fmt::format("T{}", j + 1);
        p.lines.push_back({name, name, kThrusterColors[j % 8], j >= 8 ? "4 2" : "", Times(run),
                           Row(run.commands, j), false});
      }
    }
    // The limits, when every thruster shares them and the commands come near: the saturation the
    // scorecard counts is visible.
    if (vehicle.command_min_V.size() == n && vehicle.command_max_V.size() == n && n > 0 &&
        vehicle.command_min_V.minCoeff() == vehicle.command_min_V.maxCoeff() &&
        vehicle.command_max_V.minCoeff() == vehicle.command_max_V.maxCoeff()) {
      p.rules.push_back({vehicle.command_min_V(0), "limits"});
      p.rules.push_back({vehicle.command_max_V(0), "limits"});
    }
    s += RenderPlot(p);
  }
  s += "</div>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// The page

const SuiteScenario* FindScenario(const Suite& suite, const std::string& name) {
  for (const SuiteScenario& s : suite.scenarios) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

const SuiteRunLog* FindLog(const SuiteResult& result, const std::string& name) {
  for (const SuiteRunLog& l : result.logs) {
    if (l.scenario == name) return &l;
  }
  return nullptr;
}

std::string SuccessMark(bool ok) {
  return ok ? "<span class=\"ok\" title=\"success\">\u2713</span>"
            : "<span class=\"fail\" title=\"failed\">\u2717</span>";
}

std::string RunsText(const ScenarioScore& s) {
  if (!IsFamily(s)) return "1 run";
  return fmt::format("{} samples, {} succeeded ({:.1f} %); medians", s.samples, s.succeeded,
                     100.0 * s.success_rate);
}

std::string Gains(const ControllerIdentity& c) {
  std::vector<std::string> parts;
  for (const auto& [name, v] : c.gains) {
    std::vector<std::string> values;
    for (Eigen::Index i = 0; i < v.size(); ++i) values.push_back(fmt::format("{:g}", v(i)));
    parts.push_back(fmt::format("{} = [{}]", name, fmt::join(values, ", ")));
  }
  return fmt::format("{}", fmt::join(parts, "; "));
}

constexpr const char* kStyle = R"(
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; margin: 1.5em 2em;
       color: #222; background: #fff; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ccc; padding-bottom: 0.2em; }
dl.meta { display: grid; grid-template-columns: max-content auto; gap: 0.15em 1em; margin: 0.8em 0; }
dl.meta dt { color: #666; } dl.meta dd { margin: 0; }
code { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 0.92em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; vertical-align: top; }
th { background: #f2f2f2; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.reason, p.failure { color: #a01818; }
#scorecard td.description, #scorecard td.reason:not(:empty), #scorecard td.family { min-width: 10em; }
#scorecard td.single { white-space: nowrap; }
#scorecard { font-size: 0.85em; }
div.wide { overflow-x: auto; }
.ok { color: #16803c; font-weight: bold; } .fail { color: #c01818; font-weight: bold; }
.score { font-size: 1.3em; font-weight: bold; }
p.nodata { font-style: italic; color: #a01818; }
.plots { display: grid; grid-template-columns: repeat(auto-fill, minmax(520px, 1fr)); gap: 1em; }
svg.plot { width: 100%; height: auto; background: #fff; font-size: 11px; }
svg.plot .plot-title { font-size: 13px; font-weight: bold; }
svg.plot .frame { fill: none; stroke: #444; }
svg.plot .grid { stroke: #e4e4e4; }
svg.plot .ticks text { fill: #444; }
svg.plot .axis-label { font-size: 12px; }
svg.plot polyline { fill: none; stroke-width: 1.5; stroke-linejoin: round; stroke-linecap: round; }
svg.plot .rule { stroke: #888; stroke-dasharray: 2 3; }
svg.plot .target { fill: none; stroke: #333; stroke-width: 1.5; }
svg.plot .legend line { stroke-width: 2; }
)";

}  // namespace

std::string SuiteReportHtml(const Suite& suite, const SuiteResult& result) {
  const Scorecard& card = result.scorecard;
  const ControllerIdentity& ctl = card.controller;
  const std::string label = ctl.label.empty() ? std::string("controller") : ctl.label;
  std::string h;
  h.reserve(1 << 20);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  // Nothing may load: the page is one file by design, and the browser enforces it.
  h += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src "
       "'unsafe-inline'\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  h += fmt::format("<title>{} v{}: {} {:.1f}</title>\n", Escape(card.suite), card.suite_version,
                   Escape(label), card.score);
  h += fmt::format("<style>{}</style>\n</head>\n<body>\n", kStyle);

  h += fmt::format(
      "<h1>Suite {} v{}: {} <span class=\"score\" id=\"overall-score\">{:.1f}</span> / 100</h1>\n",
      Escape(card.suite), card.suite_version, Escape(label), card.score);
  if (!suite.description.empty()) {
    h += fmt::format("<p class=\"description\">{}</p>\n", Escape(suite.description));
  }
  h += "<dl class=\"meta\">\n";
  auto meta = [&](const char* key, const std::string& value, bool code = false) {
    if (value.empty()) return;
    h += fmt::format("<dt>{}</dt><dd>{}{}{}</dd>\n", key, code ? "<code>" : "", Escape(value),
                     code ? "</code>" : "");
  };
  meta("suite", fmt::format("{} version {}", card.suite, card.suite_version));
  meta("content hash", card.suite_hash, true);
  meta("suite file", suite.source);
  meta("vehicle", suite.vehicle_source);
  meta("controller", label);
  meta("kind", ctl.kind);
  meta("type", ctl.type);
  meta("preset", ctl.preset);
  meta("gains", Gains(ctl), true);
  meta("origin", ctl.origin, true);
  meta("rovbench", card.rovbench_version);
  if (result.timing.total_s > 0.0) {
    meta("wall time", fmt::format("{:.2f} s on {} thread{}", result.timing.total_s, result.timing.threads,
                                  result.timing.threads == 1 ? "" : "s"));
  }
  h += "</dl>\n";

  // The scorecard.
  h += "<h2>Scorecard</h2>\n<div class=\"wide\"><table "
       "id=\"scorecard\">\n<thead><tr><th>scenario</th><th>description</th>"
       "<th>weight</th><th>success</th><th>score</th><th>runs</th><th>failure</th>";
  for (const SuiteMetric m : kKeyMetrics) {
    h += fmt::format("<th>{}</th>", BreakableHeader(MetricHeader(static_cast<int>(m))));
  }
  h += "</tr></thead>\n<tbody>\n";
  for (const ScenarioScore& sc : card.scenarios) {
    const SuiteScenario* def = FindScenario(suite, sc.name);
    h += fmt::format(
        "<tr data-scenario=\"{0}\" data-success=\"{1}\"><td><a "
        "href=\"#scenario-{0}\">{0}</a></td><td class=\"description\">{2}</td>"
        "<td class=\"num\">{3}</td><td>{4}</td><td class=\"num\">{5}</td><td class=\"{8}\">{6}</td><td "
        "class=\"reason\">{7}</td>",
        Escape(sc.name), sc.success ? "true" : "false", def ? Escape(def->description) : "",
        Number(sc.weight, "{:g}"), SuccessMark(sc.success), Number(sc.score, "{:.1f}"), Escape(RunsText(sc)),
        Escape(sc.failure), IsFamily(sc) ? "family" : "single");
    for (const SuiteMetric m : kKeyMetrics) {
      const int i = static_cast<int>(m);
      h += fmt::format("<td class=\"num\">{}</td>",
                       Escape(MetricText(i, sc.metrics[static_cast<std::size_t>(i)])));
    }
    h += "</tr>\n";
  }
  h += fmt::format(
      "</tbody>\n<tfoot><tr><th colspan=\"4\">suite score (weighted mean)</th><td class=\"num\">{:.1f}</td>"
      "<td colspan=\"{}\"></td></tr></tfoot>\n</table></div>\n",
      card.score, 2 + static_cast<int>(std::size(kKeyMetrics)));

  // One section per scenario.
  for (const ScenarioScore& sc : card.scenarios) {
    const SuiteScenario* def = FindScenario(suite, sc.name);
    const SuiteRunLog* log = FindLog(result, sc.name);
    h += fmt::format(
        "<section class=\"scenario\" id=\"scenario-{0}\" data-success=\"{1}\">\n<h2>{0} {2} {3}</h2>\n",
        Escape(sc.name), sc.success ? "true" : "false", SuccessMark(sc.success), Number(sc.score, "{:.1f}"));
    if (def != nullptr && !def->description.empty()) {
      h += fmt::format("<p>{}</p>\n", Escape(def->description));
    }
    h += "<dl class=\"meta\">\n";
    if (log != nullptr) meta("task", log->task);
    meta("weight", Number(sc.weight, "{:g}"));
    meta("runs", RunsText(sc));
    if (def != nullptr && def->plant_vehicle) meta("plant vehicle", def->plant_vehicle_source);
    if (def != nullptr && def->family) {
      meta("family", fmt::format("seed {}, at least {:.0f} % must succeed", def->family->seed,
                                 100.0 * def->family->min_success_rate));
    }
    for (const auto& [name, seconds] : result.timing.scenarios) {
      if (name == sc.name) meta("wall time", fmt::format("{:.2f} s", seconds));
    }
    h += "</dl>\n";
    if (!sc.failure.empty()) h += fmt::format("<p class=\"failure\">failure: {}</p>\n", Escape(sc.failure));

    // Every metric, with the bounds and reference values the suite file sets.
    h += fmt::format(
        "<table class=\"metrics\"><thead><tr><th>metric</th><th>{}</th>{}<th>criterion</th>"
        "<th>reference r</th></tr></thead>\n<tbody>\n",
        IsFamily(sc) ? "median" : "value", IsFamily(sc) ? "<th>95th percentile</th>" : "");
    for (int i = 0; i < kSuiteMetricCount; ++i) {
      std::string criterion, reference;
      if (def != nullptr) {
        for (const auto& [m, bound] : def->criteria) {
          if (m == i) criterion = "\u2264 " + Number(bound);
        }
        for (const auto& [m, r] : def->reference) {
          if (m == i) reference = Number(r);
        }
      }
      h += fmt::format("<tr><td>{}</td><td class=\"num\">{}</td>", Escape(MetricHeader(i)),
                       Escape(MetricText(i, sc.metrics[static_cast<std::size_t>(i)])));
      if (IsFamily(sc)) {
        h += fmt::format("<td class=\"num\">{}</td>",
                         Escape(MetricText(i, sc.p95[static_cast<std::size_t>(i)])));
      }
      h += fmt::format("<td class=\"num\">{}</td><td class=\"num\">{}</td></tr>\n", criterion, reference);
    }
    h += "</tbody></table>\n";

    if (log == nullptr) {
      h += "<p class=\"nodata\">no data (no log was kept for this scenario)</p>\n";
    } else if (log->run.samples() == 0 || log->run.states.rows() != 12 ||
               log->run.states.cols() != log->run.samples()) {
      h += sc.failure.empty()
               ? std::string("<p class=\"nodata\">no data (the run logged no samples)</p>\n")
               : fmt::format("<p class=\"nodata\">no data (the run failed: {})</p>\n", Escape(sc.failure));
    } else {
      if (!log->run.events.empty()) {
        h += "<ul class=\"events\">\n";
        for (const std::string& e : log->run.events) h += fmt::format("<li>{}</li>\n", Escape(e));
        h += "</ul>\n";
      }
      if (IsFamily(sc)) h += "<p>The plots show the family's first sample.</p>\n";
      const Vehicle& vehicle = def != nullptr && def->plant_vehicle ? *def->plant_vehicle : suite.vehicle;
      h += ScenarioPlots(*log, label, vehicle);
    }
    h += "</section>\n";
  }
  h += "</body>\n</html>\n";
  return h;
}

void WriteSuiteDirectory(const std::string& dir, const Suite& suite, const SuiteResult& result) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the directory: {}", dir, ec.message()));
  WriteSuiteFiles(dir, result);
  WriteTextAtomically((std::filesystem::path(dir) / "report.html").string(), SuiteReportHtml(suite, result));
}

}  // namespace rovbench
