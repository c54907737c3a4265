#include "external_flags.h"

#include <cmath>

#include "rovbench/common/errors.h"

namespace rovbench::cli {

void AddExternalFlags(CLI::App* cmd, ExternalFlags* f) {
  cmd->add_option(
      "--plugin", f->request.plugins,
      "A C++ plugin (shared library) whose controller types --controller(s) may then name; repeatable "
      "(docs/plugins.md)");
  cmd->add_option(
      "--exec", f->request.exec,
      "A controller in any language: COMMAND is started once per run and speaks JSON lines on its "
      "stdin/stdout (docs/exec-protocol.md)");
  cmd->add_option("--python", f->request.python,
                  "FILE:CLASS, a rovbench.Controller subclass, run in a Python worker process per run");
  cmd->add_option("--label", f->request.label,
                  "The --exec or --python controller's name in tables and scorecards (exec, python:CLASS)");
  cmd->add_option("--step-timeout", f->request.step_timeout_s,
                  "Seconds an --exec or --python controller may take to answer one step (1)");
}

std::optional<ControllerSpec> LoadExternal(const ExternalFlags& f) {
  if (!std::isfinite(f.request.step_timeout_s) || f.request.step_timeout_s <= 0.0)
    throw InputError("--step-timeout: must be a positive number of seconds");
  return BuildExternalController(f.request);
}

}  // namespace rovbench::cli
