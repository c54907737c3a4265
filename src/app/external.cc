#include "rovbench/app/external.h"

#include <fmt/format.h>
#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>

#include "rovbench/bridge/exec_controller.h"
#include "rovbench/bridge/plugin.h"
#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

// Single quotes for /bin/sh: everything literal, a quote itself closed, escaped and reopened.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs a command, returning its exit status and what it printed (stdout and stderr together).
int Capture(const std::string& command, std::string* output) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) output->append(buf, n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::string RovbenchPythonPath() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* p = std::getenv("ROVBENCH_PYTHONPATH"); p != nullptr && *p != '\0') return p;
  // An installed rovbench first (bin/../LIBDIR/pythonX.Y/site-packages), then the build tree's.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path lib = exe.parent_path().parent_path() / ROVBENCH_INSTALL_LIBDIR;
    for (const fs::directory_entry& e : fs::directory_iterator(lib, ec)) {
      const fs::path site = e.path() / "site-packages";
      if (e.path().filename().string().rfind("python3", 0) == 0 &&
          fs::exists(site / "rovbench" / "exec_shim.py", ec))
        return site.string();
    }
  }
  if (fs::exists(fs::path(ROVBENCH_PYTHON_BUILD_DIR) / "rovbench" / "exec_shim.py", ec))
    return ROVBENCH_PYTHON_BUILD_DIR;
  return "";
}

std::optional<ControllerSpec> BuildExternalController(const ExternalControllerRequest& r) {
  // A plugin's types stay registered for the process; a second --plugin of the same file (or the
  // same request built twice) must not fail as a duplicate.
  static std::mutex mutex;
  static std::set<std::string> loaded;
  for (const std::string& lib : r.plugins) {
    const std::string key = std::filesystem::weakly_canonical(lib).string();
    std::lock_guard lock(mutex);
    if (loaded.count(key) != 0) continue;
    try {
      LoadControllerPlugin(lib);
    } catch (const InputError& e) {
      throw InputError(fmt::format("--plugin: {}", e.what()));
    }
    loaded.insert(key);
  }
  if (!r.exec.empty() && !r.python.empty()) throw InputError("--exec and --python: give one of them");
  if (r.exec.empty() && r.python.empty()) return std::nullopt;
  ExecOptions o;
  o.step_timeout_s = r.step_timeout_s;
  o.start_timeout_s = r.start_timeout_s;
  ControllerSpec spec;
  std::string origin;
  if (!r.exec.empty()) {
    o.command = r.exec;
    o.label = "exec";
    try {
      CheckExecCommand(o);
    } catch (const InputError& e) {
      throw InputError(fmt::format("--exec: {}", e.what()));
    }
    spec.type = "exec";
    origin = "exec: " + r.exec;
  } else {
    const std::size_t colon = r.python.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == r.python.size())
      throw InputError(fmt::format("--python: '{}': expected FILE:CLASS", r.python));
    const std::string file = r.python.substr(0, colon), cls = r.python.substr(colon + 1);
    if (!std::filesystem::is_regular_file(file))
      throw InputError(fmt::format("--python: {}: no such file", file));
    const std::string path = RovbenchPythonPath();
    if (path.empty()) {
      throw InputError(
          "--python: the rovbench Python package was not found (set ROVBENCH_PYTHONPATH to the directory "
          "holding "
          "rovbench/, or build with ROVBENCH_BUILD_PYTHON)");
    }
    const std::string python = "env PYTHONPATH=" + ShellQuote(path) + "${PYTHONPATH:+:$PYTHONPATH} " +
                               ShellQuote(ROVBENCH_PYTHON_EXECUTABLE) + " -m rovbench.exec_shim";
    std::string message;
    const int status = Capture(python + " --check " + ShellQuote(file) + " " + ShellQuote(cls), &message);
    if (status != 0) {
      throw InputError(fmt::format(
          "--python: {}", Trim(message).empty() ? fmt::format("{}: the check failed", file) : Trim(message)));
    }
    o.command = python + " " + ShellQuote(file) + " " + ShellQuote(cls);
    o.label = "python:" + cls;
    spec.type = "python";
    origin = "python: " + r.python;
  }
  if (!r.label.empty()) o.label = r.label;
  ControllerType t = ExecControllerType(o);
  t.name = spec.type;
  t.origin = origin;
  spec.label = o.label;
  spec.custom = std::make_shared<const ControllerType>(std::move(t));
  return spec;
}

ControllerIdentity IdentifyController(const ControllerSpec& spec) {
  ControllerIdentity id;
  id.label = ControllerLabel(spec);
  id.type = spec.type;
  id.gains = spec.gains;
  if (spec.custom) {
    const std::string& o = spec.custom->origin;
    // "python: FILE:CLASS" (--python), "exec: COMMAND" (--exec), "Python module.Class" (an object
    // given to the Python module).
    if (o.rfind("python: ", 0) == 0 || o.rfind("exec: ", 0) == 0) {
      id.kind = o[0] == 'p' ? "python" : "exec";
      id.origin = o.substr(o.find(": ") + 2);
    } else if (o.rfind("Python ", 0) == 0) {
      id.kind = "python";
      id.origin = o.substr(7);
    } else {
      id.kind = "custom";
      id.origin = o;
    }
    return id;
  }
  const std::vector<std::string> presets = ControllerPresets(spec.type);
  id.preset = spec.preset.empty() || spec.preset == "default" ? presets.front() : spec.preset;
  const std::string origin = ControllerTypeOrigin(spec.type);
  id.kind = origin.empty() ? "built-in" : "plugin";
  id.origin = origin.rfind("plugin ", 0) == 0 ? origin.substr(7) : origin;
  return id;
}

}  // namespace rovbench
