// PNG plots of a run with PLplot (cairo driver).
#pragma once

#include <string>

#include <vector>

#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/simulator.h"

namespace rovbench {

/// The book's open-loop figures in one PNG: a 2x3 panel of positions and angles
/// (x, y, z [m]; phi, theta, psi [rad], Fig. 2.25) above a 2x3 panel of body velocities
/// (u, v, w [m/s]; p, q, r [rad/s], Fig. 2.24), time [s] on every x axis.
/// Written atomically; throws InputError if the file cannot be written.
void PlotOpenLoop(const SimulationResult& r, const std::string& png_path, const std::string& title);

/// The same panels with a linear model's prediction drawn dashed over the nonlinear run (the
/// book's Fig. 4.2). `linear` is 12 x N on the run's sample times, in the full state order; rows
/// of NaN mark states the linear model does not have.
void PlotLinearVsNonlinear(const SimulationResult& nonlinear, const MatX& linear, const std::string& png_path,
                           const std::string& title);

/// The same panels with another 12 x N signal (NaN rows absent) drawn dashed, labelled in the legend
/// as `solid_label` and `dashed_label` (e.g. "closed loop" and "reference").
void PlotWithOverlay(const SimulationResult& run, const MatX& overlay, const std::string& solid_label,
                     const std::string& dashed_label, const std::string& png_path, const std::string& title);

/// One closed-loop run in a comparison plot.
struct LabelledRun {
  std::string label;
  const ClosedLoopResult* run;
};

/// Several closed-loop runs of the same task overlaid, one colour per run (`rovbench compare`):
/// x, y, z, phi, theta, psi with the reference dashed in black (from the first run), the body
/// velocities u, v, w, r, and the command effort sum_j |u_j| [V] and the largest |u_j| [V].
/// The runs may differ in length (a failed run is cut short). Written atomically.
void PlotComparison(const std::vector<LabelledRun>& runs, const std::string& png_path,
                    const std::string& title);

}  // namespace rovbench
