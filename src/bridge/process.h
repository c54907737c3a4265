// A child process that speaks lines over its stdin and stdout, with its stderr kept for messages
// (private to the bridge layer: exec_controller.cc).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>

namespace rovbench::bridge {

using Clock = std::chrono::steady_clock;

/// `/bin/sh -c COMMAND` in a process group of its own, with stdin a socket (written with
/// MSG_NOSIGNAL, so a child that went away gives an error, never SIGPIPE in the host), stdout and
/// stderr pipes, and every descriptor of the host closed in it (all are opened close-on-exec).
/// Not thread-safe; one object per run, different objects in different threads are independent.
class ChildProcess {
 public:
  /// Spawns the command. Throws std::system_error when the system refuses (no descriptors, no
  /// processes left); a command that does not exist starts (the shell) and then exits 127.
  explicit ChildProcess(const std::string& command);
  /// Terminate(0): kills the group and reaps the child.
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }  ///< the shell's pid, which is also the group's id

  enum class Io { Ok, Closed, Timeout, TooLong };

  /// Writes `line` and a newline to the child's stdin by `deadline`, reading its stdout and stderr
  /// meanwhile so that a child blocked on a full output pipe cannot stall us. Closed: the child
  /// no longer reads (it exited or closed stdin).
  Io WriteLine(const std::string& line, Clock::time_point deadline);
  /// The next line of the child's stdout (without the newline) into `*line`. Closed: stdout ended
  /// (a partial last line is discarded); TooLong: a line over kMaxLine bytes.
  Io ReadLine(std::string* line, Clock::time_point deadline);

  /// "exited with status 3", "was killed by signal 9 (Killed)", or nullopt while it runs; waits
  /// until `deadline` for it to end. Leaves the child unreaped (a zombie still owns the group's id,
  /// so the group cannot be recycled before Terminate kills it).
  std::optional<std::string> WaitExit(Clock::time_point deadline);
  /// The last lines of its stderr, at most about kStderrTail bytes, after reading what is there.
  std::string StderrTail();

  /// Closes stdin (the child sees end of file), waits up to `grace` for the child to exit, then
  /// SIGKILLs its whole group (the shell's children too) and reaps it. Idempotent; never throws.
  void Terminate(std::chrono::duration<double> grace) noexcept;

  static constexpr std::size_t kMaxLine = 16u << 20;  // a reply is a few hundred bytes
  static constexpr std::size_t kStderrTail = 2048;

 private:
  // Reads what is available on stdout and stderr (non-blocking); false once stdout is at its end.
  void Drain();
  // Waits for `events` on `fd` (or the output pipes being readable) until `deadline`; false on
  // timeout.
  bool Wait(int fd, short events, Clock::time_point deadline);
  void ReadStderr();

  pid_t pid_ = -1;
  bool reaped_ = false;
  bool exited_ = false;  // seen by WaitExit (unreaped)
  std::string exit_text_;
  int in_ = -1;   // our end of the child's stdin (socket)
  int out_ = -1;  // read end of its stdout
  int err_ = -1;  // read end of its stderr
  bool out_eof_ = false;
  bool err_eof_ = false;
  std::string out_buf_;
  std::size_t out_scan_ = 0;  // out_buf_[0, out_scan_) holds no newline
  std::string err_buf_;
  bool err_cut_ = false;  // err_buf_ lost its beginning
};

}  // namespace rovbench::bridge
