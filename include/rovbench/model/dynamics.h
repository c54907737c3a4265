// The 6-DOF nonlinear ROV model of the book's Eqs. 1.43-1.45 (Fossen 2011 Eqs. 7.1, 10.1):
//
//   M_RB nu_dot + M_A nu_r_dot + C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau
//   eta_dot = J(eta) nu
//
// with nu_r = nu - nu_c the velocity relative to an irrotational current v_c (NED): nu_c =
// [R(eta)^T v_c; 0] and nu_c_dot = [-S(omega) R^T v_c + R^T v_c_dot; 0], where v_c_dot is the
// current's rate of change as the vehicle sees it (zero for a current constant in the earth frame;
// sim/current.h for time- and depth-varying currents).
//
// Functions are templated on the scalar so that the same code gives exact Jacobians through
// Eigen's AutoDiffScalar; they are instantiated in dynamics.cc for double and for
// Eigen::AutoDiffScalar<Eigen::VectorXd>.
#pragma once

#include "rovbench/model/types.h"
#include "rovbench/model/vehicle.h"

namespace rovbench {

/// How close theta may come to +-90 deg before Euler kinematics stop [rad]: closer than 0.01 rad,
/// 1/cos(theta) in J2 (Eq. 1.25) amplifies rounding by more than 100x.
inline constexpr double kEulerMarginRad = 0.01;

/// Immutable data derived once from a Vehicle (no allocation in the right-hand side).
struct Model {
  Vehicle vehicle;
  Mat6 M_rb;                      ///< rigid-body inertia (Eq. 1.3)
  Mat6 M_a;                       ///< added mass (symmetrised copy of vehicle.added_mass)
  Mat6 M;                         ///< M = M_RB + M_A (Eq. 1.29)
  Mat6 M_inv;                     ///< M^-1, precomputed: the hot path multiplies, never solves
  Mat6X thrust_map;               ///< T F_T (6 x n): body wrench per command volt [N/V, N m/V]
  double euler_margin_cos = 0.0;  ///< sin(kEulerMarginRad): |cos(theta)| below this stops Euler kinematics
  bool diagonal_damping = false;  ///< D_L and D_Q diagonal (the book's case): 6 products, not 72
  Vec6 linear_damping_diag;       ///< diag(D_L) when diagonal_damping
  Vec6 quadratic_damping_diag;    ///< diag(D_Q) when diagonal_damping
  /// Every thruster ideal (vehicle.thruster_models empty or all ThrusterModel::IsIdeal): thrust is
  /// thrust_map u_bar, the book's case and the plant's fast path.
  bool ideal_thrusters = true;
};

/// Validates the vehicle (throws InputError naming `source`) and precomputes the model.
Model MakeModel(const Vehicle& v, const std::string& source = "vehicle");

/// Skew-symmetric cross-product matrix S(a) with S(a) b = a x b (Fossen 2011 Eq. 2.10).
template <typename S>
Mat3T<S> Skew(const Vec3T<S>& a);

/// Coriolis-centripetal matrix of any symmetric 6x6 inertia matrix Mp (Fossen 2011 Thm. 3.2):
/// C(nu) = [[0, -S(M11 nu1 + M12 nu2)], [-S(M11 nu1 + M12 nu2), -S(M21 nu1 + M22 nu2)]].
/// Used for C_RB (Eq. 1.9) and C_A (Eq. 1.31, book's Eq. 3.13 with signs corrected, erratum 1).
template <typename S>
Mat6T<S> CoriolisMatrix(const Mat6& Mp, const Vec6T<S>& nu);

/// C(nu) nu of CoriolisMatrix without forming the matrix:
/// [nu2 x a; nu1 x a + nu2 x b], a = M11 nu1 + M12 nu2, b = M21 nu1 + M22 nu2.
template <typename S>
Vec6T<S> CoriolisForce(const Mat6& Mp, const Vec6T<S>& nu);

/// Damping matrix D(nu) = D_L + D_Q diag(|nu|) (Eqs. 1.31-1.32), 6x6.
template <typename S>
Mat6T<S> DampingMatrix(const Vehicle& v, const Vec6T<S>& nu);

/// D(nu) nu without forming the matrix [N, N m].
template <typename S>
Vec6T<S> DampingForce(const Vehicle& v, const Vec6T<S>& nu);

/// Restoring forces and moments g(eta) of Eq. 1.33 (Fossen 2011 Eq. 4.6) [N, N m]; eta is 6x1,
/// only phi and theta enter.
template <typename S>
Vec6T<S> Restoring(const Vehicle& v, const Vec6T<S>& eta);

/// Rotation body -> NED, J1(eta2) = R_zyx(phi, theta, psi) of Eq. 1.25 (entry (2,3) corrected,
/// erratum 2). Also instantiated for AutoDiffScalar<Matrix<double, 1, 1>> (time derivatives).
template <typename S>
Mat3T<S> RotationBodyToNed(const Vec3T<S>& euler);

/// Euler-angle rate transform J2(eta2) = T_theta of Eq. 1.25; singular at theta = +-90 deg.
template <typename S>
Mat3T<S> EulerRateTransform(const Vec3T<S>& euler);

/// J(eta) = diag(J1, J2), 6x6 (Eq. 1.25).
template <typename S>
Mat6T<S> KinematicsMatrix(const Vec6T<S>& eta);

/// Right-hand side of the full model, x_dot = f(x, tau) (Eq. 1.45 extended with a current):
///   x = [eta; nu] (12), tau = body-frame wrench from thrusters and disturbances [N, N m] (6),
///   current_ned = current velocity in the earth frame at the vehicle [m/s] (3),
///   current_rate_ned = its total time derivative along the vehicle's path [m/s^2] (3; zero for a
///   current constant in NED).
/// No singularity check: callers that integrate check cos(theta) against the model's margin.
template <typename S>
Vec12T<S> StateDerivative(const Model& model, const Vec12T<S>& x, const Vec6T<S>& tau,
                          const Vec3& current_ned, const Vec3& current_rate_ned = Vec3::Zero());

/// The generalised forces f of M nu_dot = f [N, N m]: tau - C nu - D nu - g(eta) with the current
/// terms of StateDerivative. The reduced models take their in-plane rows.
template <typename S>
Vec6T<S> GeneralizedForces(const Model& model, const Vec12T<S>& x, const Vec6T<S>& tau,
                           const Vec3& current_ned, const Vec3& current_rate_ned = Vec3::Zero());

/// Body-frame wrench of the thrusters for commands u_bar [V]: T F_T sat(u_bar) (Sect. 3.7).
/// Returns the saturated commands through `saturated` (n).
Vec6 ThrusterWrench(const Model& model, const VecX& command_V, VecX* saturated);

/// Kinetic energy 0.5 nu' M nu [J] (with nu relative to still water).
double KineticEnergy(const Model& model, const Vec6& nu);

/// Potential energy of gravity and buoyancy [J], z down:
///   U(eta) = (B - W) z + B (R r_B)_z - W (R r_G)_z,
/// so that dU/dt = nu' g(eta) along eta_dot = J(eta) nu (the restoring power balance).
double RestoringPotential(const Vehicle& v, const Vec6& eta);

}  // namespace rovbench
