// The flags `rovbench control`, `compare` and `live` share, turned into the app layer's
// ClosedLoopRequest (rovbench/app/requests.h): flags given on the command line override the file.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "rovbench/app/requests.h"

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

/// How the command line names a request's fields in messages.
const ArgNames& CliNames();

/// InputError naming the flag or the file's line for bad input.
std::unique_ptr<ClosedLoopSetup> BuildClosedLoopSetup(const ClosedLoopFlags& f);

/// rovbench::ResolveController with the flags' names.
ControllerSpec ResolveController(const ControlScenario& file, const std::string& name,
                                 const std::string& preset);

/// "FILE" must end in `ext` (e.g. ".csv"); InputError naming the flag otherwise.
void RequireExtension(const std::string& file, const std::string& ext, const std::string& flag);

}  // namespace rovbench::cli
