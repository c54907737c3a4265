// The flags `rovbench control` and `rovbench compare` share, and the closed-loop set-up they build
// from them and an optional scenario file: flags given on the command line override the file.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "rovbench/io/scenario_yaml.h"
#include "rovbench/model/dynamics.h"

namespace rovbench::cli {

struct ClosedLoopFlags {
  std::string vehicle, scenario, target, initial, current, allocation;
  double duration = 300.0, period = 0.01;
  bool decoupled = false;
  // Set by AddClosedLoopFlags, to tell a flag given from its default.
  CLI::Option *target_opt = nullptr, *initial_opt = nullptr, *current_opt = nullptr,
              *allocation_opt = nullptr, *duration_opt = nullptr, *period_opt = nullptr;
};

void AddClosedLoopFlags(CLI::App* cmd, ClosedLoopFlags* f);

/// Everything a run needs. Held by pointer: the allocator and controllers keep pointers to `model`.
struct ClosedLoopSetup {
  std::string vehicle_source;  ///< the file, or "built-in vehicle"
  Model model;
  ControlScenario file;        ///< the scenario with the flags applied
  std::string task;            ///< a one-line description of the reference, for titles
};

/// InputError naming the flag or the file's line for bad input.
std::unique_ptr<ClosedLoopSetup> BuildClosedLoopSetup(const ClosedLoopFlags& f);

/// The spec for a name on the command line: a label from the scenario's `controllers:` list if it
/// has one of that name, else a controller type with `preset` (may be "").
ControllerSpec ResolveController(const ControlScenario& file, const std::string& name, const std::string& preset);

/// "FILE" must end in `ext` (e.g. ".csv"); InputError naming the flag otherwise.
void RequireExtension(const std::string& file, const std::string& ext, const std::string& flag);

}  // namespace rovbench::cli
