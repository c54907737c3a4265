// Hand-written on POSIX calls rather than Boost.Process: Debian 12's Boost 1.74 Boost.Process needs
// the compiled Boost.Filesystem library (not in libboost-dev), and without Asio it has no read with
// a timeout, which every step of an exec controller needs. What it would add (spawn, pipes, wait)
// is a few calls here; what we need beyond it (a process group to kill `sh -c` and its children,
// close-on-exec everywhere, no SIGPIPE in the host, stderr read alongside stdout) it lacks anyway.
#include "process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

extern char** environ;

namespace rovbench::bridge {
namespace {

[[noreturn]] void ThrowErrno(const char* what) {
  throw std::system_error(errno, std::generic_category(), what);
}

void CloseFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// A descriptor of ours numbered 0-2 (a host started with one of its standard streams closed) would
// be overwritten by another dup2 in the child before its own: move it above.
int AboveStandard(int fd) {
  if (fd > 2) return fd;
  const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 3);
  if (moved < 0) ThrowErrno("fcntl(F_DUPFD_CLOEXEC)");
  ::close(fd);
  return moved;
}

void SetNonBlocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) ThrowErrno("fcntl(O_NONBLOCK)");
}

std::string DescribeExit(const siginfo_t& si) {
  if (si.si_code == CLD_EXITED) return "exited with status " + std::to_string(si.si_status);
  // sigdescr_np, unlike strsignal, is thread-safe (a constant string).
  const char* d = ::sigdescr_np(si.si_status);
  return "was killed by signal " + std::to_string(si.si_status) +
         (d != nullptr ? std::string(" (") + d + ")" : "");
}

}  // namespace

ChildProcess::ChildProcess(const std::string& command) {
  // Close-on-exec from creation: a child spawned by another thread between here and our spawn
  // must not inherit our ends (it would hold the pipes open and hide our child's exit).
  int in[2] = {-1, -1}, out[2] = {-1, -1}, err[2] = {-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  bool have_actions = false, have_attr = false;
  auto cleanup = [&] {
    for (int* fd : {&in[0], &in[1], &out[0], &out[1], &err[0], &err[1]}) CloseFd(*fd);
    if (have_actions) posix_spawn_file_actions_destroy(&actions);
    if (have_attr) posix_spawnattr_destroy(&attr);
  };
  try {
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in) < 0) ThrowErrno("socketpair");
    if (::pipe2(out, O_CLOEXEC) < 0) ThrowErrno("pipe2");
    if (::pipe2(err, O_CLOEXEC) < 0) ThrowErrno("pipe2");
    in[1] = AboveStandard(in[1]);
    out[1] = AboveStandard(out[1]);
    err[1] = AboveStandard(err[1]);
    // dup2 onto 0-2 clears close-on-exec on the copies only; the originals close at exec.
    int rc = posix_spawn_file_actions_init(&actions);
    if (rc != 0) throw std::system_error(rc, std::generic_category(), "posix_spawn_file_actions_init");
    have_actions = true;
    if ((rc = posix_spawn_file_actions_adddup2(&actions, in[1], 0)) != 0 ||
        (rc = posix_spawn_file_actions_adddup2(&actions, out[1], 1)) != 0 ||
        (rc = posix_spawn_file_actions_adddup2(&actions, err[1], 2)) != 0) {
      throw std::system_error(rc, std::generic_category(), "posix_spawn_file_actions_adddup2");
    }
    rc = posix_spawnattr_init(&attr);
    if (rc != 0) throw std::system_error(rc, std::generic_category(), "posix_spawnattr_init");
    have_attr = true;
    // A group of its own (pgid = its pid) so that Terminate kills the shell's children too; an
    // empty signal mask and default dispositions, because ignored signals survive exec and a host
    // such as Python ignores SIGPIPE, which would leave the controller deaf to a closed pipe.
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    sigdelset(&all, SIGKILL);
    sigdelset(&all, SIGSTOP);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &all);
    char sh[] = "sh", dash_c[] = "-c";
    std::string cmd = command;
    char* argv[] = {sh, dash_c, cmd.data(), nullptr};
    rc = posix_spawn(&pid_, "/bin/sh", &actions, &attr, argv, environ);
    if (rc != 0) throw std::system_error(rc, std::generic_category(), "posix_spawn /bin/sh");
  } catch (...) {
    cleanup();
    throw;
  }
  in_ = in[0];
  out_ = out[0];
  err_ = err[0];
  in[0] = out[0] = err[0] = -1;
  cleanup();  // the child's ends: it has its copies
  try {
    SetNonBlocking(in_);
    SetNonBlocking(out_);
    SetNonBlocking(err_);
  } catch (...) {
    Terminate(std::chrono::seconds(0));
    throw;
  }
}

ChildProcess::~ChildProcess() { Terminate(std::chrono::seconds(0)); }

namespace {

// Reads what a non-blocking pipe has, appending to *buf, at most 64 reads and only while `more()`
// holds (bounded, so that a child flooding a pipe cannot keep the caller past a deadline). Sets
// *eof at the end of the stream or when the pipe is unusable; EAGAIN just ends this call.
template <class More>
void ReadAvailable(int fd, char* chunk, std::size_t chunk_size, std::string* buf, bool* eof, More more) {
  for (int i = 0; i < 64 && !*eof && more(); ++i) {
    const ssize_t k = ::read(fd, chunk, chunk_size);
    if (k > 0) {
      buf->append(chunk, static_cast<std::size_t>(k));
    } else if (k == 0) {
      *eof = true;
    } else if (errno == EINTR) {
      continue;
    } else {
      if (errno != EAGAIN && errno != EWOULDBLOCK) *eof = true;
      break;
    }
  }
}

}  // namespace

void ChildProcess::ReadStderr() {
  char chunk[4096];
  // Only the tail is kept: trimmed whenever it passes twice what is reported, between reads too.
  auto trim = [&] {
    if (err_buf_.size() > 4 * kStderrTail) {
      err_buf_.erase(0, err_buf_.size() - 2 * kStderrTail);
      err_cut_ = true;
    }
  };
  ReadAvailable(err_, chunk, sizeof chunk, &err_buf_, &err_eof_, [&] {
    trim();
    return true;
  });
  trim();
}

void ChildProcess::Drain() {
  char chunk[65536];
  // Stop reading stdout once a line is overlong: ReadLine then reports it.
  ReadAvailable(out_, chunk, sizeof chunk, &out_buf_, &out_eof_, [&] { return out_buf_.size() <= kMaxLine; });
  ReadStderr();
}

bool ChildProcess::Wait(int fd, short events, Clock::time_point deadline) {
  pollfd fds[3];
  nfds_t n = 0;
  if (fd >= 0) fds[n++] = {fd, events, 0};
  const bool watch_out = !out_eof_ && out_buf_.size() <= kMaxLine;
  if (watch_out) fds[n++] = {out_, POLLIN, 0};
  if (!err_eof_) fds[n++] = {err_, POLLIN, 0};
  const auto left = std::max(Clock::duration::zero(), deadline - Clock::now());
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
  const timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  const int r = ::ppoll(fds, n, &ts, nullptr);
  if (r < 0) {
    if (errno == EINTR) return true;
    ThrowErrno("ppoll");
  }
  if (r == 0) return Clock::now() < deadline;
  Drain();
  return true;
}

ChildProcess::Io ChildProcess::WriteLine(const std::string& line, Clock::time_point deadline) {
  if (in_ < 0) return Io::Closed;
  std::string data = line;
  data += '\n';
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t k = ::send(in_, data.data() + off, data.size() - off, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k >= 0) {
      off += static_cast<std::size_t>(k);
    } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
      if (!Wait(in_, POLLOUT, deadline)) return Io::Timeout;
    } else if (errno == EPIPE || errno == ECONNRESET) {
      return Io::Closed;
    } else if (errno != EINTR) {
      ThrowErrno("send");
    }
  }
  return Io::Ok;
}

ChildProcess::Io ChildProcess::ReadLine(std::string* line, Clock::time_point deadline) {
  for (;;) {
    const std::size_t nl = out_buf_.find('\n', out_scan_);
    if (nl != std::string::npos) {
      std::size_t end = nl;
      if (end > 0 && out_buf_[end - 1] == '\r') --end;  // a controller on Windows-style line ends
      line->assign(out_buf_, 0, end);
      out_buf_.erase(0, nl + 1);
      out_scan_ = 0;
      return Io::Ok;
    }
    out_scan_ = out_buf_.size();
    if (out_buf_.size() > kMaxLine) return Io::TooLong;
    if (out_eof_) return Io::Closed;
    if (!Wait(-1, 0, deadline)) return Io::Timeout;
  }
}

std::optional<std::string> ChildProcess::WaitExit(Clock::time_point deadline) {
  if (exited_ || reaped_) return exit_text_;
  for (;;) {
    siginfo_t si{};
    // WNOWAIT: look, do not reap (the zombie keeps the group id ours until Terminate).
    const int r = ::waitid(P_PID, static_cast<id_t>(pid_), &si, WEXITED | WNOHANG | WNOWAIT);
    if (r == 0 && si.si_pid == pid_) {
      exited_ = true;
      exit_text_ = DescribeExit(si);
      return exit_text_;
    }
    if (r < 0 && errno != EINTR) {
      // ECHILD: someone reaped it for us (a host with SIGCHLD ignored); its status is lost.
      exited_ = true;
      exit_text_ = "exited";
      return exit_text_;
    }
    const auto now = Clock::now();
    if (now >= deadline) return std::nullopt;
    // Keep reading its output while waiting: a child blocked on a full pipe would never exit.
    Wait(-1, 0, std::min(deadline, now + std::chrono::milliseconds(1)));
  }
}

std::string ChildProcess::StderrTail() {
  if (!err_eof_ && err_ >= 0) ReadStderr();
  std::string tail = err_buf_;
  bool cut = err_cut_;
  if (tail.size() > kStderrTail) {
    tail.erase(0, tail.size() - kStderrTail);
    cut = true;
  }
  // Whole lines only: drop the partial first one.
  if (cut) {
    const std::size_t nl = tail.find('\n');
    if (nl != std::string::npos && nl + 1 < tail.size()) tail.erase(0, nl + 1);
  }
  while (!tail.empty() && (tail.back() == '\n' || tail.back() == '\r')) tail.pop_back();
  return tail;
}

void ChildProcess::Terminate(std::chrono::duration<double> grace) noexcept {
  if (pid_ < 0 || reaped_) return;
  CloseFd(in_);  // end of file on its stdin: a well-behaved controller exits now
  try {
    if (grace.count() > 0.0) {
      WaitExit(Clock::now() + std::chrono::duration_cast<Clock::duration>(grace));
    }
  } catch (...) {
    // ppoll failing leaves only the kill below, which is what follows anyway.
  }
  // The whole group: `sh -c` may have children that outlive it. While the shell is unreaped its
  // pid cannot be reused, so -pid_ is still our group.
  ::kill(-pid_, SIGKILL);
  ::kill(pid_, SIGKILL);
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  reaped_ = true;
  CloseFd(out_);
  CloseFd(err_);
}

}  // namespace rovbench::bridge
