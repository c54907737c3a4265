// PNG figures of identification fits with PLplot (cairo driver): what was measured against what
// the identified model predicts (the book's Figs. 3.9, 3.21, 3.23), with the residual below.
#pragma once

#include <string>

#include "rovbench/model/types.h"

namespace rovbench {

/// One fit: the data (x, measured), the model at the same x (predicted), and optionally a smooth
/// model curve for the upper panel (a drag law between table points). The title, subtitle and legend
/// labels are printed as given; the axis labels are PLplot text (#g<letter> is a Greek letter).
struct FitPlot {
  std::string title;                        ///< page title
  std::string subtitle;                     ///< a line under it (the estimates), may be empty
  std::string x_label, y_label;             ///< axis labels with units
  VecX x, measured, predicted;              ///< N each; the lower panel shows measured - predicted
  VecX curve_x, curve_y;                    ///< the model drawn in the upper panel; empty: predicted
  bool points = false;                      ///< measured as symbols (a table), else a line
  std::string measured_label = "measured";  ///< legend entries
  std::string predicted_label = "identified model";
};

/// Two panels: measured (solid blue line or circles) and the model (dashed red) over x, and the
/// residual measured - predicted. Written atomically. Throws InputError if the file cannot be written,
/// RunError for empty, mismatched or non-finite data.
void PlotIdentificationFit(const FitPlot& plot, const std::string& png_path);

}  // namespace rovbench
