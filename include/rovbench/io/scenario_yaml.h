// Scenario files (YAML): inputs over time, initial state, current, disturbance, duration,
// solver. Format: docs/file-formats.md; examples in examples/scenarios/.
#pragma once

#include <string>

#include "rovbench/sim/scenario.h"

namespace rovbench {

/// Parses a scenario for a vehicle with `thruster_count` thrusters and validates it.
/// `inputs` may be absent (then the caller supplies them, e.g. from --voltages; until then the
/// schedule is empty). Errors are InputError "source:line: key: message".
Scenario ScenarioFromYaml(const std::string& text, int thruster_count,
                          const std::string& source = "<string>");
Scenario LoadScenario(const std::string& path, int thruster_count);

}  // namespace rovbench
