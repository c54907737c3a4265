// The three kinds of failure a user can meet, each with its exit status in the command line:
// - InputError: the user's input (a file, a line, a key, a flag) is wrong; exit status 2.
// - RunError: a run failed (a non-finite state, a kinematic singularity, a solver that gave up); 1.
// - IoError: the system refused a read or write of a file that was given correctly (a full disk, a
//   missing permission); 1, with the path and the system's reason.
// A broken internal invariant is a bug: it asserts or throws std::logic_error, never one of these.
#pragma once

#include <stdexcept>
#include <string>

namespace rovbench {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// IoError "PATH: `what`: REASON" with the system's reason for errno `err` (strerror).
[[noreturn]] void ThrowIoError(const std::string& what, const std::string& path, int err);

}  // namespace rovbench
