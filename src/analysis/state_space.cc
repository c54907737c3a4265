#include "rovbench/analysis/state_space.h"

#include <fmt/format.h>

#include "rovbench/common/errors.h"

namespace rovbench {

void ValidateStateSpace(const StateSpace& ss, const std::string& source) {
  const auto n = ss.A.rows(), m = ss.B.cols(), p = ss.C.rows();
  auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("{}: state-space model: {}", source, why));
  };
  if (ss.A.cols() != n) fail(fmt::format("A is {}x{}, not square", n, ss.A.cols()));
  if (ss.B.rows() != n) fail(fmt::format("B has {} rows, A has {}", ss.B.rows(), n));
  if (ss.C.cols() != n) fail(fmt::format("C has {} columns, A has {} rows", ss.C.cols(), n));
  if (ss.D.rows() != p || ss.D.cols() != m)
    fail(fmt::format("D is {}x{}, expected {}x{}", ss.D.rows(), ss.D.cols(), p, m));
  if (!ss.A.allFinite() || !ss.B.allFinite() || !ss.C.allFinite() || !ss.D.allFinite()) {
    fail("contains a non-finite entry");
  }
  if (ss.states.size() != static_cast<std::size_t>(n))
    fail(fmt::format("{} state names for {} states", ss.states.size(), n));
  if (ss.inputs.size() != static_cast<std::size_t>(m))
    fail(fmt::format("{} input names for {} inputs", ss.inputs.size(), m));
  if (ss.outputs.size() != static_cast<std::size_t>(p)) {
    fail(fmt::format("{} output names for {} outputs", ss.outputs.size(), p));
  }
  if (!(ss.sample_time_s >= 0.0)) fail(fmt::format("sample time {} is negative", ss.sample_time_s));
}

}  // namespace rovbench
