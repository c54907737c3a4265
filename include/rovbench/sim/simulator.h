// Open-loop simulation of the full nonlinear model (book Chapter 2, Sect. 3.7): the plant
// (sim/plant.h) driven by a schedule of thruster commands, integrated by sim/integrator.h.
#pragma once

#include <string>
#include <vector>

#include "rovbench/model/dynamics.h"
#include "rovbench/sim/plant.h"
#include "rovbench/sim/scenario.h"

namespace rovbench {

/// Results on the sample grid t_k = k Ts (k = 0, 1, ...), plus the final time if it is off-grid.
struct SimulationResult {
  VecX t;          ///< sample times [s] (N)
  MatX states;     ///< 12 x N: [eta; nu] at each sample
  MatX commands;   ///< n x N: saturated thruster commands [V] at each sample (right-continuous)
  MatX extension;  ///< the plant's extension states (thruster states) at each sample (e x N)
  std::vector<std::string> extension_names;  ///< their names (Plant::ExtensionStateNames), e
  long rhs_evaluations = 0;                  ///< calls of the right-hand side
  long steps = 0;                            ///< solver steps taken
  double wall_time_s = 0.0;                  ///< wall-clock time of the integration

  int samples() const { return static_cast<int>(t.size()); }
};

/// Integrates `scenario` on `model`. The integration restarts at every discontinuity of the
/// inputs (rows of a Previous schedule, rows of a disturbance table) so that the adaptive solver
/// never steps across a jump. Throws RunError, naming the time, when the state becomes
/// non-finite or theta comes within kEulerMarginRad of +-90 deg (Euler kinematics singular).
/// The scenario must have been validated (ValidateScenario).
SimulationResult Simulate(const Model& model, const Scenario& scenario);

/// The same into `result`, reusing its storage when the sizes match: for loops of many runs
/// (Monte Carlo), where allocating and first-touching ~300 kB per run costs as much as the
/// integration itself (BM_OpenLoop300s_Dopri5 vs BM_OpenLoop300s_Dopri5_FreshResult).
void Simulate(const Model& model, const Scenario& scenario, SimulationResult* result);

}  // namespace rovbench
