// A linear time-invariant model x_dot = A x + B u, y = C x + D u (or x[k+1] = A x[k] + B u[k]
// when sample_time_s > 0) with named states, inputs and outputs.
#pragma once

#include <string>
#include <vector>

#include "rovbench/model/types.h"

namespace rovbench {

struct StateSpace {
  MatX A;                                            ///< n x n
  MatX B;                                            ///< n x m
  MatX C;                                            ///< p x n
  MatX D;                                            ///< p x m
  std::vector<std::string> states, inputs, outputs;  ///< n, m and p names
  double sample_time_s = 0.0;  ///< 0: continuous time; > 0: discrete time with this period [s]

  int state_count() const { return static_cast<int>(A.rows()); }
  int input_count() const { return static_cast<int>(B.cols()); }
  int output_count() const { return static_cast<int>(C.rows()); }
};

/// Throws InputError naming `source` if the matrix sizes or name counts disagree or an entry
/// is not finite.
void ValidateStateSpace(const StateSpace& ss, const std::string& source);

}  // namespace rovbench
