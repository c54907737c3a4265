// The reason a batched lane stopped (private to src/sim): one wording for BatchPlant::failure and the
// batched closed loop, without the lane's index (a result must not depend on where it ran).
#pragma once

#include <string>

namespace rovbench::sim_detail {

/// kind: 1 a non-finite state, 2 the Euler singularity (batch_kernel.h's fail_kind); t [s].
std::string LaneFailureText(unsigned char kind, double t);

}  // namespace rovbench::sim_detail
