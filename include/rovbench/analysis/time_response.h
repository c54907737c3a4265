// Exact time response of a linear model to a constant input (for comparing it with the
// nonlinear model, the book's Fig. 4.2).
#pragma once

#include "rovbench/analysis/state_space.h"

namespace rovbench {

/// States of x_dot = A x + B u + c from x(0) = x0 with u and c constant, at the times t (increasing,
/// t(0) >= 0), computed with the matrix exponential of [[A, B u + c], [0, 0]] over each interval
/// (exact for piecewise-constant inputs; no integration error). Returns n x N.
MatX LinearStateResponse(const StateSpace& ss, const VecX& x0, const VecX& u, const VecX& c, const VecX& t);

}  // namespace rovbench
