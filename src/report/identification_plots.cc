#include "rovbench/report/identification_plots.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <plplot/plstream.h>

#include "plot_util.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"

namespace rovbench {

namespace {

using plotutil::AxisRange;
using plotutil::Escaped;

// Colour map 0 indices; 0 is the background.
constexpr PLINT kInk = 1;
constexpr PLINT kGrid = 2;
constexpr PLINT kMeasured = 3;
constexpr PLINT kModel = 4;
constexpr PLINT kSymbolCircle = 4;  // Hershey symbol of plpoin

void CheckFinite(const VecX& v, const char* what, const std::string& path) {
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v(k)))
      throw RunError(fmt::format("{}: {} {} is not finite ({})", path, what, k + 1, v(k)));
  }
}

void CheckFitPlot(const FitPlot& p, const std::string& path) {
  const Eigen::Index n = p.x.size();
  if (n == 0) throw RunError(fmt::format("{}: nothing to plot: no data", path));
  if (p.measured.size() != n || p.predicted.size() != n) {
    throw RunError(fmt::format("{}: {} x values, {} measured and {} predicted", path, n, p.measured.size(),
                               p.predicted.size()));
  }
  if (p.curve_x.size() != p.curve_y.size()) {
    throw RunError(fmt::format("{}: the model curve has {} x and {} y values", path, p.curve_x.size(),
                               p.curve_y.size()));
  }
  CheckFinite(p.x, "x value", path);
  CheckFinite(p.measured, "measured value", path);
  CheckFinite(p.predicted, "predicted value", path);
  CheckFinite(p.curve_x, "model curve x", path);
  CheckFinite(p.curve_y, "model curve y", path);
}

std::vector<PLFLT> ToVector(const VecX& v) { return std::vector<PLFLT>(v.data(), v.data() + v.size()); }

void Axes(plstream& pls, double x_lo, double x_hi, double y_lo, double y_hi, double y0, double y1,
          const std::string& x_label, const std::string& y_label) {
  pls.vpor(0.1, 0.97, y0, y1);
  pls.wind(x_lo, x_hi, y_lo, y_hi);
  pls.schr(0.0, 0.7);
  pls.col0(kGrid);
  pls.width(1.0);
  pls.box("g", 0.0, 0, "g", 0.0, 0);
  pls.col0(kInk);
  pls.box("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  pls.mtex("b", 3.2, 0.5, 0.5, x_label.c_str());
  pls.mtex("l", 6.0, 0.5, 0.5, y_label.c_str());
}

void Draw(plstream& pls, const std::vector<PLFLT>& x, const std::vector<PLFLT>& y, bool points) {
  if (points || x.size() == 1) {
    pls.ssym(0.0, 0.9);
    pls.poin(static_cast<PLINT>(x.size()), x.data(), y.data(), kSymbolCircle);
  } else {
    pls.line(static_cast<PLINT>(x.size()), x.data(), y.data());
  }
}

void Render(const FitPlot& p, const std::string& file) {
  plstream pls;
  pls.sdev("pngcairo");
  pls.sfnam(file.c_str());
  pls.spage(0.0, 0.0, 1400, 1000, 0, 0);
  pls.scolbg(255, 255, 255);
  pls.scol0(kInk, 0, 0, 0);
  pls.scol0(kGrid, 215, 215, 215);
  pls.scol0(kMeasured, 0, 90, 200);
  pls.scol0(kModel, 220, 60, 30);
  pls.init();
  pls.adv(0);

  const std::vector<PLFLT> x = ToVector(p.x), measured = ToVector(p.measured);
  const bool has_curve = p.curve_x.size() > 0;
  const std::vector<PLFLT> mx = has_curve ? ToVector(p.curve_x) : x;
  const std::vector<PLFLT> my = has_curve ? ToVector(p.curve_y) : ToVector(p.predicted);
  std::vector<PLFLT> residual(x.size());
  for (size_t k = 0; k < x.size(); ++k)
    residual[k] = p.measured(static_cast<Eigen::Index>(k)) - p.predicted(static_cast<Eigen::Index>(k));

  double x_lo = std::min(*std::min_element(x.begin(), x.end()), *std::min_element(mx.begin(), mx.end()));
  double x_hi = std::max(*std::max_element(x.begin(), x.end()), *std::max_element(mx.begin(), mx.end()));
  // A time axis starts and ends with the record; table points get a margin.
  AxisRange(x_lo, x_hi, p.points ? 0.05 : 0.0, &x_lo, &x_hi);
  double y_lo =
      std::min(*std::min_element(measured.begin(), measured.end()), *std::min_element(my.begin(), my.end()));
  double y_hi =
      std::max(*std::max_element(measured.begin(), measured.end()), *std::max_element(my.begin(), my.end()));
  AxisRange(y_lo, y_hi, 0.05, &y_lo, &y_hi);

  Axes(pls, x_lo, x_hi, y_lo, y_hi, 0.42, 0.86, p.x_label, p.y_label);
  pls.width(2.0);
  pls.col0(kMeasured);
  Draw(pls, x, measured, p.points);
  pls.col0(kModel);
  pls.lsty(2);  // dashed, so that an exact fit still shows both
  Draw(pls, mx, my, false);
  pls.lsty(1);
  pls.width(1.0);

  // Residuals: a symmetric range about zero, so that a bias shows as an offset.
  const double r_max = std::max(std::abs(*std::min_element(residual.begin(), residual.end())),
                                std::abs(*std::max_element(residual.begin(), residual.end())));
  double r_lo = 0.0, r_hi = 0.0;
  AxisRange(-r_max, r_max, 0.05, &r_lo, &r_hi);
  Axes(pls, x_lo, x_hi, r_lo, r_hi, 0.08, 0.32, p.x_label, "measured - model");
  pls.col0(kMeasured);
  Draw(pls, x, residual, p.points);

  pls.vpor(0.0, 1.0, 0.0, 1.0);
  pls.wind(0.0, 1.0, 0.0, 1.0);
  pls.col0(kInk);
  pls.schr(0.0, 0.9);
  pls.ptex(0.5, 0.965, 1.0, 0.0, 0.5, Escaped(p.title).c_str());
  pls.schr(0.0, 0.65);
  if (!p.subtitle.empty()) pls.ptex(0.5, 0.93, 1.0, 0.0, 0.5, Escaped(p.subtitle).c_str());
  pls.col0(kMeasured);
  pls.ptex(0.3, 0.885, 1.0, 0.0, 0.5,
           fmt::format("{}: {}", p.points ? "circles" : "solid", Escaped(p.measured_label)).c_str());
  pls.col0(kModel);
  pls.ptex(0.7, 0.885, 1.0, 0.0, 0.5, fmt::format("dashed: {}", Escaped(p.predicted_label)).c_str());
  // The plstream destructor (plend1) finishes the page and closes the file.
}

}  // namespace

void PlotIdentificationFit(const FitPlot& plot, const std::string& png_path) {
  CheckFitPlot(plot, png_path);
  // Render returns only after its plstream is destroyed, i.e. the PNG is complete and closed.
  WriteFileAtomically(png_path, [&](const std::string& tmp) { Render(plot, tmp); });
}

}  // namespace rovbench
