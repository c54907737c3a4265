// A closed-loop task as a user states it (`rovbench control --scenario`, `rovbench compare`, the
// Python module): the loop's scenario, the thrust allocation and the controllers to run.
// File format: docs/file-formats.md (read by io/scenario_yaml.h).
#pragma once

#include <vector>

#include "rovbench/control/allocation.h"
#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"

namespace rovbench {

struct ControlScenario {
  ClosedLoopScenario scenario;
  AllocationMethod allocation = AllocationMethod::PseudoInverse;
  VecX allocation_weights;                  ///< for the weighted inverse (n); empty means ones
  std::vector<ControllerSpec> controllers;  ///< empty when the file names none
};

/// The book's set-point of Chapter 4: x_d = y_d = 2 m, the rest of the pose zero [m, rad] (6).
Vec6 BookTaskSetpoint();
/// The book's task of Chapter 4: from rest at the origin to BookTaskSetpoint(), 300 s, the
/// controllers at 100 Hz, the plant by RK4 at 0.01 s, no current, no noise.
ClosedLoopScenario BookTaskScenario();

}  // namespace rovbench
