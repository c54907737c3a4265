// --plugin, --exec, --python and --step-timeout, shared by control, compare, montecarlo and suite run.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rovbench/app/external.h"

namespace rovbench::cli {

struct ExternalFlags {
  ExternalControllerRequest request;
};

void AddExternalFlags(CLI::App* cmd, ExternalFlags* f);

/// Loads the plugins and returns the --exec/--python controller (nullopt when neither was given).
std::optional<ControllerSpec> LoadExternal(const ExternalFlags& f);

}  // namespace rovbench::cli
