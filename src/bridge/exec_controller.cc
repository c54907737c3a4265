#include "rovbench/bridge/exec_controller.h"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string_view>
#include <system_error>

#include "exec_protocol.h"
#include "process.h"
#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

using json = nlohmann::json;
using bridge::ChildProcess;
using bridge::Clock;

// Stop's wait for a controller to exit by itself before the group is killed.
constexpr std::chrono::milliseconds kStopGrace{500};
// After a reply fails because stdout ended, how long to wait for the exit status to report it.
constexpr std::chrono::milliseconds kExitWait{500};

Clock::time_point After(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

template <typename Derived>
json Rows(const Eigen::MatrixBase<Derived>& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

template <typename Derived>
json Vector(const Eigen::MatrixBase<Derived>& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

// Characters after which the first word of a command cannot be found without a shell.
constexpr std::string_view kShellSyntax = "\"'`$\\|&;<>(){}*?[]~#!\n";

bool IsShellBuiltin(const std::string& w) {
  static constexpr std::array<std::string_view, 31> kBuiltins = {
      ".",     ":",    "alias", "cd",     "echo",   "eval",  "exit",     "export", "false", "getopts", "hash",
      "jobs",  "kill", "local", "printf", "pwd",    "read",  "readonly", "return", "set",   "shift",   "test",
      "times", "trap", "true",  "type",   "ulimit", "umask", "unset",    "wait",   "exec"};
  return std::find(kBuiltins.begin(), kBuiltins.end(), w) != kBuiltins.end();
}

bool IsExecutableFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

void CheckExecCommand(const ExecOptions& o) {
  const auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("exec command '{}': {}", o.command, why));
  };
  if (o.command.find_first_not_of(" \t\n") == std::string::npos) throw InputError("exec command: is empty");
  const auto positive = [&](double v, const char* key) {
    if (!std::isfinite(v) || v <= 0.0)
      fail(fmt::format("{} must be a positive finite number of seconds, got {}", key, v));
  };
  positive(o.step_timeout_s, "step_timeout_s");
  positive(o.start_timeout_s, "start_timeout_s");
  // With shell syntax only the shell knows what runs; it then fails at Start with its own message.
  if (o.command.find_first_of(kShellSyntax) != std::string::npos) return;
  std::vector<std::string> words;
  for (std::size_t i = 0; i < o.command.size();) {
    const std::size_t b = o.command.find_first_not_of(" \t", i);
    if (b == std::string::npos) break;
    const std::size_t e = std::min(o.command.find_first_of(" \t", b), o.command.size());
    words.push_back(o.command.substr(b, e - b));
    i = e;
  }
  std::size_t w = 0;
  while (w < words.size() && words[w].find('=') != std::string::npos) ++w;  // VAR=value prefixes
  if (w < words.size() && (words[w] == "exec" || words[w] == "command")) ++w;
  if (w >= words.size() || IsShellBuiltin(words[w])) return;
  const std::string& program = words[w];
  if (program.find('/') != std::string::npos) {
    struct stat st {};
    if (::stat(program.c_str(), &st) != 0) fail(fmt::format("'{}' does not exist", program));
    if (!S_ISREG(st.st_mode)) fail(fmt::format("'{}' is not a file", program));
    if (::access(program.c_str(), X_OK) != 0) {
      fail(fmt::format("'{}' is not executable (chmod +x it, or name its interpreter: python3 {})", program,
                       program));
    }
    return;
  }
  const char* env = std::getenv("PATH");
  const std::string path = env != nullptr ? env : "/usr/bin:/bin";
  for (std::size_t b = 0; b <= path.size();) {
    const std::size_t e = std::min(path.find(':', b), path.size());
    const std::string dir = e == b ? "." : path.substr(b, e - b);  // an empty entry is the cwd
    if (IsExecutableFile(dir + "/" + program)) return;
    b = e + 1;
  }
  fail(fmt::format("'{}' is not an executable found on PATH", program));
}

ControllerType ExecControllerType(const ExecOptions& options) {
  ControllerType t;
  t.name = "exec";
  t.presets = {"default"};
  t.origin = "exec: " + options.command;
  t.make = [options](const ControllerSpec& spec, const Model& model) -> std::unique_ptr<Controller> {
    CheckExecCommand(options);
    ExecOptions o = options;
    if (!spec.label.empty()) o.label = spec.label;
    return std::make_unique<ExecController>(model, std::move(o));
  };
  return t;
}

ExecController::ExecController(const Model& model, ExecOptions options)
    : model_(model), options_(std::move(options)) {
  const Vehicle& v = model_.vehicle;
  const json vehicle = {
      {"name", v.name},
      {"mass_kg", v.mass_kg},
      {"gravity_m_s2", v.gravity_m_s2},
      {"weight_N", v.weight_N},
      {"buoyancy_N", v.buoyancy_N},
      {"r_g_m", Vector(v.r_g_m)},
      {"r_b_m", Vector(v.r_b_m)},
      {"inertia_kg_m2", Rows(v.inertia_kg_m2)},
      {"mass_matrix", Rows(model_.M)},
      {"rigid_body_mass", Rows(model_.M_rb)},
      {"added_mass", Rows(model_.M_a)},
      {"linear_damping", Rows(v.linear_damping)},
      {"quadratic_damping", Rows(v.quadratic_damping)},
      {"thruster_matrix", Rows(v.thruster_matrix)},
      {"thruster_gain", v.thruster_gain},
      {"thrust_map", Rows(model_.thrust_map)},
      {"command_min_V", Vector(v.command_min_V)},
      {"command_max_V", Vector(v.command_max_V)},
  };
  vehicle_json_ = vehicle.dump();
  thrusters_ = v.thruster_count();
}

ExecController::~ExecController() { Stop(); }

void ExecController::Reset() { reply_us_.clear(); }

void ExecController::Fail(double t, const std::string& reason, bool wait_exit) {
  std::string exit, err;
  if (process_) {
    if (const auto e = process_->WaitExit(wait_exit ? Clock::now() + kExitWait : Clock::now())) {
      exit = "; the process " + *e;
    }
    err = process_->StderrTail();
    process_->Terminate(std::chrono::seconds(0));
    process_.reset();
  }
  throw RunError(
      fmt::format("exec controller '{}' at t = {:.6g} s: {}{}{}", options_.label, t, reason, exit,
                  err.empty() ? "; it wrote nothing to stderr" : "; the last lines of its stderr:\n" + err));
}

void ExecController::Start(const ControllerRunInfo& info) {
  try {
    Handshake(info);
  } catch (const std::system_error& e) {
    // The system refused a poll or a write: as much a failure of the run as a silent controller.
    Fail(0.0, fmt::format("start: {}", e.what()), false);
  }
}

void ExecController::Handshake(const ControllerRunInfo& info) {
  if (process_) {
    process_->Terminate(std::chrono::seconds(0));
    process_.reset();
  }
  output_ = ControllerOutput::Wrench;
  thrusters_ = info.thrusters > 0 ? info.thrusters : model_.vehicle.thruster_count();
  try {
    process_ = std::make_unique<ChildProcess>(options_.command);
  } catch (const std::system_error& e) {
    throw RunError(fmt::format("exec controller '{}' at t = 0 s: cannot start '{}': {}", options_.label,
                               options_.command, e.what()));
  }
  last_pid_ = process_->pid();
  const auto deadline = After(options_.start_timeout_s);
  const json head = {{"type", "start"},
                     {"protocol", kExecProtocolVersion},
                     {"scenario", info.scenario},
                     {"control_period_s", info.control_period_s},
                     {"thrusters", thrusters_}};
  std::string start = head.dump();
  // The vehicle was serialised once in the constructor; splice it in rather than re-encode it.
  start.pop_back();
  start += ",\"vehicle\":" + vehicle_json_ + "}";
  if (process_->WriteLine(start, deadline) != ChildProcess::Io::Ok)
    Fail(0.0, "start: it did not read the start message");
  std::string line;
  switch (process_->ReadLine(&line, deadline)) {
    case ChildProcess::Io::Ok:
      break;
    case ChildProcess::Io::Closed:
      Fail(0.0, "start: it closed its stdout without replying {\"type\":\"ready\"}");
    case ChildProcess::Io::Timeout:
      Fail(0.0,
           fmt::format(
               "start: no {{\"type\":\"ready\"}} within start_timeout_s = {:g} s (is its stdout flushed "
               "after each line?)",
               options_.start_timeout_s),
           false);
    case ChildProcess::Io::TooLong:
      Fail(0.0, fmt::format("start: its reply is a line longer than {} bytes", ChildProcess::kMaxLine),
           false);
  }
  try {
    output_ = bridge::ParseReady(line, kExecProtocolVersion);
  } catch (const bridge::ProtocolFault& e) {
    Fail(0.0, e.what(), e.reported());
  }
}

void ExecController::Stop() noexcept {
  if (!process_) return;
  try {
    // A controller that stopped reading gets no stop message; the kill below ends it anyway.
    process_->WriteLine(R"({"type":"stop"})", Clock::now() + std::chrono::milliseconds(100));
  } catch (...) {
  }
  process_->Terminate(kStopGrace);
  process_.reset();
}

VecX ExecController::Step(double t, double dt, const Vec12& x, const Reference& ref, const char* key,
                          int size) {
  try {
    return Exchange(t, dt, x, ref, key, size);
  } catch (const std::system_error& e) {
    Fail(t, e.what(), false);
  }
}

VecX ExecController::Exchange(double t, double dt, const Vec12& x, const Reference& ref, const char* key,
                              int size) {
  if (!process_) {
    throw RunError(
        fmt::format("exec controller '{}' at t = {:.6g} s: no process (Start was not called, or "
                    "the controller failed earlier)",
                    options_.label, t));
  }
  const auto t0 = Clock::now();
  const auto deadline = After(options_.step_timeout_s);
  const json step = {
      {"type", "step"},
      {"t", t},
      {"dt", dt},
      {"state", Vector(x)},
      {"reference",
       {{"eta", Vector(ref.eta)}, {"eta_dot", Vector(ref.eta_dot)}, {"eta_ddot", Vector(ref.eta_ddot)}}}};
  if (process_->WriteLine(step.dump(), deadline) != ChildProcess::Io::Ok) {
    Fail(t, "it no longer reads its stdin (the step message could not be sent)");
  }
  std::string line;
  for (;;) {
    switch (process_->ReadLine(&line, deadline)) {
      case ChildProcess::Io::Ok:
        break;
      case ChildProcess::Io::Closed:
        Fail(t, "no reply: it closed its stdout");
      case ChildProcess::Io::Timeout:
        Fail(t, fmt::format("no reply within step_timeout_s = {:g} s", options_.step_timeout_s), false);
      case ChildProcess::Io::TooLong:
        Fail(t, fmt::format("its reply is a line longer than {} bytes", ChildProcess::kMaxLine), false);
    }
    // Blank lines carry nothing (a stray print()); the protocol lets them pass.
    if (line.find_first_not_of(" \t") != std::string::npos) break;
  }
  reply_us_.push_back(std::chrono::duration<float, std::micro>(Clock::now() - t0).count());
  try {
    return bridge::ParseStepReply(line, key, size);
  } catch (const bridge::ProtocolFault& e) {
    Fail(t, e.what(), e.reported());
  }
}

Vec6 ExecController::Update(double t, double dt, const Vec12& x, const Reference& ref) {
  if (output_ != ControllerOutput::Wrench) {
    throw std::logic_error("ExecController::Update called on a controller whose output is thruster commands");
  }
  return Step(t, dt, x, ref, "wrench", 6);
}

VecX ExecController::UpdateCommands(double t, double dt, const Vec12& x, const Reference& ref) {
  if (output_ != ControllerOutput::Commands) return Controller::UpdateCommands(t, dt, x, ref);
  return Step(t, dt, x, ref, "commands", thrusters_);
}

std::string ExecController::Diagnostics() const {
  if (reply_us_.empty()) return {};
  std::vector<float> us = reply_us_;
  const auto mid = us.begin() + static_cast<std::ptrdiff_t>(us.size() / 2);
  std::nth_element(us.begin(), mid, us.end());
  return fmt::format("exec: {} steps, median reply {:.0f} us", us.size(), *mid);
}

}  // namespace rovbench
