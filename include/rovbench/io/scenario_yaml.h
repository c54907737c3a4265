// Scenario files (YAML): inputs over time, initial state, current, disturbance, duration,
// solver. Format: docs/file-formats.md; examples in examples/scenarios/.
#pragma once

#include <string>

#include "rovbench/sim/control_scenario.h"
#include "rovbench/sim/scenario.h"

namespace rovbench {

/// Parses a scenario for a vehicle with `thruster_count` thrusters and validates it.
/// `inputs` may be absent (then the caller supplies them, e.g. from --voltages; until then the
/// schedule is empty). Errors are InputError "source:line: key: message".
Scenario ScenarioFromYaml(const std::string& text, int thruster_count,
                          const std::string& source = "<string>");
Scenario LoadScenario(const std::string& path, int thruster_count);

/// Parses and validates a closed-loop scenario (without a `reference`, the book's x_d = y_d = 2 m) for a
/// vehicle with `thruster_count` thrusters. Every controller's type, preset and gains are checked here, so
/// that a bad one is reported with its line. Errors are InputError "source:line: key: message".
ControlScenario ControlScenarioFromYaml(const std::string& text, int thruster_count,
                                        const std::string& source = "<string>");
ControlScenario LoadControlScenario(const std::string& path, int thruster_count);

}  // namespace rovbench
