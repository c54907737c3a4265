// Controllers from outside the library, as the front ends name them: `--plugin LIB` (C++ plugins,
// bridge/plugin.h), `--exec "COMMAND"` (any language, bridge/exec_controller.h) and
// `--python FILE:CLASS` (a rovbench.Controller subclass run by the Python shim in a worker process,
// one per run, over the exec protocol). docs/suite.md and docs/exec-protocol.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rovbench/control/factory.h"
#include "rovbench/suite/suite.h"

namespace rovbench {

struct ExternalControllerRequest {
  std::vector<std::string> plugins;  ///< shared libraries to load; their types join the registry
  std::string exec;                  ///< a command speaking the exec protocol; "" = none
  std::string python;                ///< FILE:CLASS; "" = none
  double step_timeout_s = 1.0;       ///< per step, for exec and python
  double start_timeout_s = 10.0;     ///< for the "ready" reply
  std::string label;                 ///< the controller's name in results; "" = "exec" or "python:CLASS"
};

/// Loads the plugins (each once per process: loading one twice is a no-op), then returns the spec
/// that `exec` or `python` name, or nullopt when neither is given. InputError naming the flag for
/// both given, a plugin that fails to load or registers a taken name, an exec command that cannot
/// start, a Python FILE that does not exist or whose CLASS is missing or lacks update, or a build
/// without the Python package.
std::optional<ControllerSpec> BuildExternalController(const ExternalControllerRequest& request);

/// What a scorecard records of a spec: built-in, plugin (with its file), python or exec.
ControllerIdentity IdentifyController(const ControllerSpec& spec);

/// The directory holding the Python package `rovbench` (ROVBENCH_PYTHONPATH, else the build tree's,
/// else the installed one beside the executable); "" when none is found.
std::string RovbenchPythonPath();

}  // namespace rovbench
