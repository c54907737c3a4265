// Readers of one YAML node, for formats that embed another (a suite's scenarios are closed-loop
// scenarios, its families uncertainty descriptions), so that messages keep the file's lines.
// Private to src/io.
#pragma once

#include "rovbench/sim/control_scenario.h"
#include "rovbench/study/uncertainty.h"
#include "yaml_util.h"

namespace rovbench::yamlio {

/// A closed-loop scenario's keys (docs/file-formats.md) at `root`, validated.
ControlScenario ControlScenarioFromCtx(const Ctx& root, int thruster_count);
/// An uncertainty description's keys (docs/montecarlo.md) at `root`.
UncertaintySpec UncertaintyFromCtx(const Ctx& root);

}  // namespace rovbench::yamlio
