// The book's frozen-coefficient linear velocity model (Sects. 1.7 and 4.1, Eqs. 1.96-1.98 and
// 4.1-4.2; docs/model.md, erratum 5): A = -M^-1 (C_L + D_L), B = M^-1 T F_T, C = I, D = 0.
// It drops quadratic damping and the dC/dnu nu_o term, and leaves restoring forces out, exactly
// as Eq. 4.2 does; it is not the Jacobian of the nonlinear model.
#pragma once

#include <string>
#include <vector>

#include "rovbench/analysis/state_space.h"
#include "rovbench/model/dynamics.h"

namespace rovbench {

/// C_L of Eq. 1.98 at the operating point (u_o [m/s], w_o [m/s]), 6x6, skew-symmetric, built
/// from the diagonal of M ((m - X_udot), (m - Z_wdot)).
Mat6 BookCoriolisLinear(const Model& model, double u_o, double w_o);

/// The 6-state velocity model of Eq. 4.2 (states u v w p q r [m/s, rad/s], inputs the n thruster
/// commands [V], outputs the states).
StateSpace BookVelocityModel(const Model& model, double u_o, double w_o);

}  // namespace rovbench
