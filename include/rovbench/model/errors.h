// Error types. InputError: the user's input (a file, a key, a flag) is wrong; the CLI maps it to
// exit status 2. RunError: a run failed (a non-finite state, a kinematic singularity); exit 1.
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

}  // namespace rovbench
