// A controller in another process, in any language: the harness runs a command once per run and
// speaks the exec protocol with it, one JSON object per line over its stdin and stdout
// (docs/exec-protocol.md, version kExecProtocolVersion). The command's stderr is kept and shown
// when it fails.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "rovbench/control/factory.h"

namespace rovbench {

namespace bridge {
class ChildProcess;
}

/// The protocol version the harness speaks (the "protocol" key of the start message).
inline constexpr int kExecProtocolVersion = 1;

struct ExecOptions {
  std::string command;            ///< run with /bin/sh -c COMMAND, once per run (Controller::Start)
  double step_timeout_s = 1.0;    ///< the longest wait for one step's reply [s], > 0
  double start_timeout_s = 10.0;  ///< the longest wait for "ready" [s], > 0: interpreters take time to start
  std::string label = "exec";     ///< the controller's name() in tables and messages
};

/// InputError naming the command when it cannot start: it is empty, a timeout is not a positive
/// finite number, or its first word is neither found on PATH nor an executable file (checked only
/// when the command has no shell syntax: quotes, $, redirections, ...; a shell builtin passes).
void CheckExecCommand(const ExecOptions& options);

/// A controller type named "exec" with the preset "default", no gains and origin "exec: COMMAND",
/// whose builder checks the command (CheckExecCommand) and makes an ExecController.
ControllerType ExecControllerType(const ExecOptions& options);

/// The exec protocol's controller. Start spawns the command (a fresh process per run, in a process
/// group of its own), sends "start" and waits for "ready", which also says whether it returns
/// wrenches or thruster commands (output()); each update sends "step" and waits for the reply;
/// Stop sends "stop", waits up to 0.5 s for the exit and kills the group. Any failure (it cannot
/// start, exits, is silent past its timeout, writes a malformed or wrong-sized reply, reports an
/// error) throws RunError naming the label, the time and the reason, with the last lines of its
/// stderr, after killing it. One object is one run at a time; different objects are independent
/// and may run in different threads.
class ExecController : public Controller {
 public:
  /// `model` (which must outlive the controller) is what the start message describes.
  ExecController(const Model& model, ExecOptions options);
  ExecController(Model&&, ExecOptions) = delete;  // would dangle
  ~ExecController() override;

  std::string name() const override { return options_.label; }
  /// Clears the reply statistics; the process itself is per run (Start).
  void Reset() override;
  void Start(const ControllerRunInfo& info) override;
  void Stop() noexcept override;
  ControllerOutput output() const override { return output_; }
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;
  VecX UpdateCommands(double t, double dt, const Vec12& x, const Reference& ref) override;
  /// "exec: 30001 steps, median reply 35 us" (empty before the first step).
  std::string Diagnostics() const override;

  /// The pid of the last process started (also its process group's id), -1 before the first
  /// Start; it stays after the process ended, for tests that check nothing is left behind.
  pid_t last_pid() const { return last_pid_; }

 private:
  // Spawns the process, sends start and reads ready (Start adds the handling of system errors).
  void Handshake(const ControllerRunInfo& info);
  // Sends a step, reads the reply's array under `key` of `size` entries (Exchange), a system error
  // becoming a RunError (Step).
  VecX Step(double t, double dt, const Vec12& x, const Reference& ref, const char* key, int size);
  VecX Exchange(double t, double dt, const Vec12& x, const Reference& ref, const char* key, int size);
  // Kills the process and throws RunError "exec controller 'LABEL' at t = T s: REASON" with the
  // process's exit and the tail of its stderr.
  [[noreturn]] void Fail(double t, const std::string& reason, bool wait_exit = true);

  const Model& model_;
  ExecOptions options_;
  std::string vehicle_json_;  // the start message's "vehicle", built once
  int thrusters_ = 0;
  ControllerOutput output_ = ControllerOutput::Wrench;
  std::unique_ptr<bridge::ChildProcess> process_;
  pid_t last_pid_ = -1;
  std::vector<float> reply_us_;  // per step since Reset, for Diagnostics
};

}  // namespace rovbench
