// Linear models of the ROV about an operating point.
//
// Two kinds, deliberately kept apart (docs/model.md, erratum 5):
// - The book's frozen-coefficient models (Sects. 1.7, 4.1: Eqs. 1.96-1.103, 4.1-4.2). The
//   Coriolis matrix is frozen at nu_o, quadratic damping and the dC/dnu nu_o term are dropped,
//   and J is evaluated at phi = theta = 0, psi = psi_o with J* = 0. They reproduce Eq. 4.2.
// - The exact linearisation A = df/dx, B = df/du of the nonlinear model (full or reduced) by
//   automatic differentiation (Eigen's AutoDiffScalar through the templated dynamics): quadratic
//   damping, Coriolis derivatives, restoring terms and kinematics all included. Saturation is
//   ignored (the linear model is valid inside the command limits).
#pragma once

#include "rovbench/analysis/state_space.h"
#include "rovbench/model/reduced_models.h"

namespace rovbench {

/// The plane whose frozen Coriolis matrix the book's model uses: vertical (Eq. 1.98, built from
/// u_o and w_o, Sect. 4.1's choice) or horizontal (Eq. 1.103, from u_o, v_o and r_o).
enum class BookPlane { Vertical, Horizontal };

/// Operating point of the frozen models [m/s, rad/s, rad].
struct BookOperatingPoint {
  double u_o = 0.0, v_o = 0.0, w_o = 0.0, r_o = 0.0, psi_o = 0.0;
};

/// C(nu_o) of the book's frozen model: Fossen's Thm. 3.2 formula with M = M_RB + M_A at
/// nu_o = (u_o, 0, w_o, 0, 0, 0) (vertical) or (u_o, v_o, 0, 0, 0, r_o) (horizontal); for the
/// benchmark vehicle these are Eqs. 1.98 and 1.103 entry by entry. 6x6, skew-symmetric.
Mat6 BookFrozenCoriolis(const Model& model, BookPlane plane, const BookOperatingPoint& op);

/// The 6-state velocity model of Eqs. 4.1-4.2: A = -M^-1 (C + D_L), B = M^-1 T F_T, C = I, D = 0.
/// States u v w p q r; inputs the n thruster commands [V]; outputs the states.
StateSpace BookVelocityModel(const Model& model, BookPlane plane, const BookOperatingPoint& op);

/// The 12-state model of Eqs. 1.101-1.102, x = [nu; eta] (velocities first, as the book orders
/// them): A = [[-M^-1 (C + D_L), -M^-1 G], [J(psi_o), 0]], B = [M^-1 T F_T; 0], C = I, D = 0, with
/// G = dg/deta at phi = theta = 0 (Eq. 1.99: -z_B B on the roll and pitch diagonal for the benchmark).
StateSpace BookPlaneModel(const Model& model, BookPlane plane, const BookOperatingPoint& op);

/// Exact linearisation of the full model about (x0 = [eta; nu] (12), u0 commands [V] (n)) in
/// still water or a current [m/s, NED]: states x y z phi theta psi u v w p q r, inputs u1..un,
/// outputs the states (C = I, D = 0). InputError if x0 is at the Euler singularity or sizes differ.
StateSpace LinearizeFull(const Model& model, const Vec12& x0, const VecX& u0,
                         const Vec3& current_ned = Vec3::Zero());

/// Exact linearisation of a reduced model (its own 2k states, the n thruster commands as inputs).
StateSpace LinearizeReduced(const ReducedModel& rm, const VecX& x0, const VecX& u0);

}  // namespace rovbench
