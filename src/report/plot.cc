#include "rovbench/report/plot.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <plplot/plstream.h>

#include "plot_util.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/model/types.h"

namespace rovbench {

namespace {

using plotutil::AxisRange;
using plotutil::Escaped;

constexpr int kPageWidthPx = 1500;
constexpr int kPageHeightPx = 1300;

// Colour map 0 indices. Index 0 is the background in PLplot, so the drawing colours start at 1.
constexpr PLINT kInk = 1;
constexpr PLINT kGrid = 2;
constexpr PLINT kData = 3;
constexpr PLINT kLinear = 4;

struct Panel {
  int state;          // row of SimulationResult::states
  const char* title;  // PLplot text: #g<letter> is a Greek letter
  const char* ylabel;
};

// Rows 1-2: book Fig. 2.25 (eta); rows 3-4: Fig. 2.24 (nu).
// clang-format off
constexpr Panel kPanels[12] = {
    {0, "North position x [m]", "x [m]"},
    {1, "East position y [m]", "y [m]"},
    {2, "Down position z [m]", "z [m]"},
    {3, "Roll angle #gf [rad]", "#gf [rad]"},
    {4, "Pitch angle #gh [rad]", "#gh [rad]"},
    {5, "Yaw angle #gq [rad]", "#gq [rad]"},
    {6, "Surge velocity u [m/s]", "u [m/s]"},
    {7, "Sway velocity v [m/s]", "v [m/s]"},
    {8, "Heave velocity w [m/s]", "w [m/s]"},
    {9, "Roll rate p [rad/s]", "p [rad/s]"},
    {10, "Pitch rate q [rad/s]", "q [rad/s]"},
    {11, "Yaw rate r [rad/s]", "r [rad/s]"},
};
// clang-format on

void CheckPlottable(const SimulationResult& r, const std::string& path) {
  const Eigen::Index n = r.t.size();
  if (n == 0) throw RunError(fmt::format("{}: nothing to plot: the result has no samples", path));
  if (r.states.rows() != 12 || r.states.cols() != n) {
    throw RunError(fmt::format("{}: inconsistent result: {} times, {}x{} states", path, n, r.states.rows(),
                               r.states.cols()));
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!std::isfinite(r.t(k))) throw RunError(fmt::format("{}: non-finite time at sample {}", path, k));
    for (int i = 0; i < 12; ++i) {
      if (!std::isfinite(r.states(i, k))) {
        throw RunError(fmt::format("{}: non-finite value {} of {} at t = {} s (sample {})", path,
                                   r.states(i, k), kStateNames[i], r.t(k), k));
      }
    }
  }
}

// A panel's frame: viewport, grey grid under the black box, time label, y label and title.
void DrawTimeAxes(plstream& pls, double vx0, double vx1, double vy0, double vy1, double t_lo, double t_hi,
                  double y_lo, double y_hi, const char* title, const char* ylabel) {
  pls.vpor(vx0, vx1, vy0, vy1);
  pls.wind(t_lo, t_hi, y_lo, y_hi);
  // Grid first and in grey so that data and axes are drawn over it.
  pls.col0(kGrid);
  pls.width(1.0);
  pls.box("g", 0.0, 0, "g", 0.0, 0);
  pls.col0(kInk);
  pls.box("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  // lab() puts the y label close enough to collide with five-character tick labels.
  pls.mtex("b", 3.2, 0.5, 0.5, "time [s]");
  pls.mtex("l", 5.5, 0.5, 0.5, ylabel);
  pls.mtex("t", 1.2, 0.5, 0.5, title);
}

// `overlay` (the linear model's prediction) is drawn dashed over the data when not empty.
void DrawPanel(plstream& pls, const Panel& panel, const std::vector<PLFLT>& t, const std::vector<PLFLT>& y,
               const std::vector<PLFLT>& overlay, double vx0, double vx1, double vy0, double vy1) {
  double t_lo = 0.0, t_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
  if (t.size() == 1) {
    AxisRange(t.front(), t.front(), 0.05, &t_lo, &t_hi);
  } else {
    t_lo = t.front();  // time axis starts and ends with the run
    t_hi = t.back();
    if (!(t_hi > t_lo)) AxisRange(t_lo, t_hi, 0.05, &t_lo, &t_hi);
  }
  auto [y_min, y_max] = std::minmax_element(y.begin(), y.end());
  double lo = *y_min, hi = *y_max;
  if (!overlay.empty()) {
    const auto [o_min, o_max] = std::minmax_element(overlay.begin(), overlay.end());
    lo = std::min(lo, *o_min);
    hi = std::max(hi, *o_max);
  }
  AxisRange(lo, hi, 0.05, &y_lo, &y_hi);

  DrawTimeAxes(pls, vx0, vx1, vy0, vy1, t_lo, t_hi, y_lo, y_hi, panel.title, panel.ylabel);

  pls.col0(kData);
  pls.width(2.0);
  const PLINT n = static_cast<PLINT>(t.size());
  if (n == 1) {
    pls.poin(1, t.data(), y.data(), 17);  // a single sample has no line to draw
  } else {
    pls.line(n, t.data(), y.data());
  }
  if (!overlay.empty() && n > 1) {
    pls.col0(kLinear);
    pls.lsty(2);  // dashed
    pls.line(n, t.data(), overlay.data());
    pls.lsty(1);
  }
  pls.width(1.0);
}

// `linear` (12 x N or empty): a second signal of each state drawn dashed (a linear model's
// prediction, a reference), NaN rows where it has no such state.
void Render(const SimulationResult& r, const MatX& linear, const std::string& file, const std::string& title,
            const std::string& solid_label = "", const std::string& dashed_label = "") {
  plstream pls;
  pls.sdev("pngcairo");
  pls.sfnam(file.c_str());
  pls.spage(0.0, 0.0, kPageWidthPx, kPageHeightPx, 0, 0);
  pls.scolbg(255, 255, 255);
  pls.scol0(kInk, 0, 0, 0);
  pls.scol0(kGrid, 210, 210, 210);
  pls.scol0(kData, 0, 90, 200);
  pls.scol0(kLinear, 220, 60, 30);
  pls.init();
  pls.adv(0);
  pls.schr(0.0, 0.5);

  const std::vector<PLFLT> t(r.t.data(), r.t.data() + r.t.size());
  std::vector<PLFLT> y(t.size()), overlay;

  // Normalised device coordinates: three columns, four rows, the top strip for the title and a
  // gap with a heading above each of the two figures.
  constexpr double kLeft = 0.075, kRight = 0.985, kColGap = 0.075;
  constexpr double kTopEta = 0.905, kTopNu = 0.43, kRowHeight = 0.15, kRowGap = 0.075;
  const double col_width = (kRight - kLeft - 2 * kColGap) / 3.0;
  for (int p = 0; p < 12; ++p) {
    const int row = p / 3, col = p % 3;
    const double top = (row < 2 ? kTopEta : kTopNu) - (row % 2) * (kRowHeight + kRowGap);
    const double x0 = kLeft + col * (col_width + kColGap);
    for (size_t k = 0; k < t.size(); ++k) y[k] = r.states(kPanels[p].state, static_cast<Eigen::Index>(k));
    overlay.clear();
    if (linear.size() > 0 && std::isfinite(linear(kPanels[p].state, 0))) {
      for (Eigen::Index k = 0; k < linear.cols(); ++k) overlay.push_back(linear(kPanels[p].state, k));
    }
    DrawPanel(pls, kPanels[p], t, y, overlay, x0, x0 + col_width, top - kRowHeight, top);
  }

  pls.vpor(0.0, 1.0, 0.0, 1.0);
  pls.wind(0.0, 1.0, 0.0, 1.0);
  pls.col0(kInk);
  pls.schr(0.0, 0.85);
  // '#' starts a PLplot escape sequence; "##" is a literal one.
  pls.ptex(0.5, 0.972, 1.0, 0.0, 0.5, Escaped(title).c_str());
  pls.schr(0.0, 0.65);
  pls.ptex(0.5, kTopEta + 0.03, 1.0, 0.0, 0.5, "Positions and Euler angles #gy = [x y z #gf #gh #gq]");
  pls.ptex(0.5, kTopNu + 0.042, 1.0, 0.0, 0.5, "Body-fixed velocities #gn = [u v w p q r]");
  if (linear.size() > 0) {
    pls.col0(kData);
    pls.ptex(0.14, kTopEta + 0.03, 1.0, 0.0, 0.5, solid_label.c_str());
    pls.col0(kLinear);
    pls.ptex(0.86, kTopEta + 0.03, 1.0, 0.0, 0.5, dashed_label.c_str());
  }
  // The plstream destructor (plend1) finishes the page and closes the file.
}

}  // namespace

void PlotOpenLoop(const SimulationResult& r, const std::string& png_path, const std::string& title) {
  CheckPlottable(r, png_path);
  // Render returns only after its plstream is destroyed, i.e. the PNG is complete and closed.
  WriteFileAtomically(png_path, [&](const std::string& tmp) { Render(r, MatX(), tmp, title); });
}

void PlotLinearVsNonlinear(const SimulationResult& nonlinear, const MatX& linear, const std::string& png_path,
                           const std::string& title) {
  PlotWithOverlay(nonlinear, linear, "solid: nonlinear model", "dashed: linear model", png_path, title);
}

void PlotWithOverlay(const SimulationResult& nonlinear, const MatX& linear, const std::string& solid_label,
                     const std::string& dashed_label, const std::string& png_path, const std::string& title) {
  CheckPlottable(nonlinear, png_path);
  if (linear.rows() != 12 || linear.cols() != nonlinear.t.size()) {
    throw RunError(fmt::format("{}: the overlay is {}x{}, expected 12x{}", png_path, linear.rows(),
                               linear.cols(), nonlinear.t.size()));
  }
  for (Eigen::Index i = 0; i < 12; ++i) {
    // A row is either absent (all NaN) or complete: a NaN inside a row is a broken prediction.
    if (std::isfinite(linear(i, 0)) && !linear.row(i).allFinite()) {
      throw RunError(fmt::format("{}: the overlay of {} is not finite", png_path, kStateNames[i]));
    }
  }
  WriteFileAtomically(png_path, [&](const std::string& tmp) {
    Render(nonlinear, linear, tmp, title, solid_label, dashed_label);
  });
}

namespace {

// Distinct on white, in the order runs are listed (colour map 0 indices 5..).
constexpr int kRunColours[][3] = {{0, 90, 200},  {220, 60, 30}, {0, 150, 70},  {150, 60, 180},
                                  {230, 150, 0}, {0, 170, 190}, {120, 80, 40}, {240, 90, 170}};
constexpr PLINT kFirstRunColour = 5;
constexpr int kRunColourCount = static_cast<int>(std::size(kRunColours));

struct CompareSignal {
  const char* title;
  const char* ylabel;
  int state;  // row of the states, or -1: sum |u_j|, -2: max |u_j|
};

// clang-format off
constexpr CompareSignal kCompareSignals[12] = {
    {"North position x [m]", "x [m]", 0},  {"East position y [m]", "y [m]", 1},
    {"Down position z [m]", "z [m]", 2},   {"Roll angle #gf [rad]", "#gf [rad]", 3},
    {"Pitch angle #gh [rad]", "#gh [rad]", 4}, {"Yaw angle #gq [rad]", "#gq [rad]", 5},
    {"Surge velocity u [m/s]", "u [m/s]", 6}, {"Sway velocity v [m/s]", "v [m/s]", 7},
    {"Heave velocity w [m/s]", "w [m/s]", 8}, {"Yaw rate r [rad/s]", "r [rad/s]", 11},
    {"Command effort #gS|u#dj#u| [V]", "[V]", -1}, {"Largest command max|u#dj#u| [V]", "[V]", -2},
};
// clang-format on

std::vector<PLFLT> Signal(const ClosedLoopResult& r, int which) {
  std::vector<PLFLT> y(static_cast<std::size_t>(r.samples()));
  for (int k = 0; k < r.samples(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (which >= 0) {
      y[uk] = r.states(which, k);
    } else if (which == -1) {
      y[uk] = r.commands.col(k).cwiseAbs().sum();
    } else {
      y[uk] = r.commands.col(k).cwiseAbs().maxCoeff();
    }
  }
  return y;
}

void RenderComparison(const std::vector<LabelledRun>& runs, const std::string& file,
                      const std::string& title) {
  plstream pls;
  pls.sdev("pngcairo");
  pls.sfnam(file.c_str());
  pls.spage(0.0, 0.0, kPageWidthPx, kPageHeightPx, 0, 0);
  pls.scolbg(255, 255, 255);
  pls.scol0(kInk, 0, 0, 0);
  pls.scol0(kGrid, 210, 210, 210);
  for (int i = 0; i < kRunColourCount; ++i) {
    pls.scol0(kFirstRunColour + i, kRunColours[i][0], kRunColours[i][1], kRunColours[i][2]);
  }
  pls.init();
  pls.adv(0);
  pls.schr(0.0, 0.5);

  double t_end = 0.0;
  for (const LabelledRun& lr : runs) {
    if (lr.run->samples() > 0) t_end = std::max(t_end, lr.run->t(lr.run->samples() - 1));
  }
  if (!(t_end > 0.0)) t_end = 1.0;
  const ClosedLoopResult& first = *runs.front().run;

  constexpr double kLeft = 0.075, kRight = 0.985, kColGap = 0.075;
  constexpr double kTop = 0.90, kRowHeight = 0.15, kRowGap = 0.075;
  const double col_width = (kRight - kLeft - 2 * kColGap) / 3.0;
  for (int p = 0; p < 12; ++p) {
    const CompareSignal& sig = kCompareSignals[p];
    const int row = p / 3, col = p % 3;
    const double top = kTop - row * (kRowHeight + kRowGap);
    const double x0 = kLeft + col * (col_width + kColGap);
    std::vector<std::vector<PLFLT>> ys;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const LabelledRun& lr : runs) {
      ys.push_back(Signal(*lr.run, sig.state));
      for (PLFLT v : ys.back()) {
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
    }
    std::vector<PLFLT> ref;
    if (sig.state >= 0 && sig.state < 6) {
      for (int k = 0; k < first.samples(); ++k) {
        ref.push_back(first.reference(sig.state, k));
        lo = std::min(lo, ref.back());
        hi = std::max(hi, ref.back());
      }
    }
    if (!std::isfinite(lo)) lo = hi = 0.0;
    double y_lo = 0.0, y_hi = 0.0;
    AxisRange(lo, hi, 0.05, &y_lo, &y_hi);
    DrawTimeAxes(pls, x0, x0 + col_width, top - kRowHeight, top, 0.0, t_end, y_lo, y_hi, sig.title,
                 sig.ylabel);
    pls.width(2.0);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const ClosedLoopResult& r = *runs[i].run;
      if (r.samples() < 2) continue;
      pls.col0(kFirstRunColour + static_cast<PLINT>(i % kRunColourCount));
      const std::vector<PLFLT> t(r.t.data(), r.t.data() + r.t.size());
      pls.line(static_cast<PLINT>(t.size()), t.data(), ys[i].data());
    }
    if (ref.size() > 1) {
      pls.col0(kInk);
      pls.width(1.5);
      pls.lsty(2);
      const std::vector<PLFLT> t(first.t.data(), first.t.data() + first.t.size());
      pls.line(static_cast<PLINT>(t.size()), t.data(), ref.data());
      pls.lsty(1);
    }
    pls.width(1.0);
  }

  pls.vpor(0.0, 1.0, 0.0, 1.0);
  pls.wind(0.0, 1.0, 0.0, 1.0);
  pls.col0(kInk);
  pls.schr(0.0, 0.85);
  pls.ptex(0.5, 0.972, 1.0, 0.0, 0.5, Escaped(title).c_str());
  pls.schr(0.0, 0.65);
  // The legend: one coloured label per run across the top, then the reference.
  const double step = 0.9 / static_cast<double>(runs.size() + 1);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    pls.col0(kFirstRunColour + static_cast<PLINT>(i % kRunColourCount));
    pls.ptex(0.05 + step * (static_cast<double>(i) + 0.5), 0.94, 1.0, 0.0, 0.5,
             Escaped(runs[i].label).c_str());
  }
  pls.col0(kInk);
  pls.ptex(0.05 + step * (static_cast<double>(runs.size()) + 0.5), 0.94, 1.0, 0.0, 0.5, "dashed: reference");
}

}  // namespace

void PlotComparison(const std::vector<LabelledRun>& runs, const std::string& png_path,
                    const std::string& title) {
  if (runs.empty()) throw RunError(fmt::format("{}: nothing to plot: no runs", png_path));
  for (const LabelledRun& lr : runs) {
    const ClosedLoopResult& r = *lr.run;
    if (r.states.rows() != 12 || r.states.cols() != r.t.size() || r.commands.cols() != r.t.size() ||
        r.reference.cols() != r.t.size()) {
      throw RunError(fmt::format("{}: inconsistent result for {}", png_path, lr.label));
    }
  }
  if (runs.front().run->samples() == 0) {
    throw RunError(fmt::format("{}: the first run ({}) has no samples", png_path, runs.front().label));
  }
  WriteFileAtomically(png_path, [&](const std::string& tmp) { RenderComparison(runs, tmp, title); });
}

}  // namespace rovbench
