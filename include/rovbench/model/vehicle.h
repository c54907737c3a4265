// The vehicle description: every physical parameter of a 6-DOF ROV, in SI units.
//
// The benchmark vehicle is Chin & Lau (2020) Table 3.11 with the thruster matrix of Eq. 3.8
// (exact lever arms); see docs/model.md (the benchmark vehicle) and vehicles/chin2020_benchmark.yaml.
#pragma once

#include <string>
#include <vector>

#include "rovbench/model/thruster.h"
#include "rovbench/model/types.h"

namespace rovbench {

/// Geometry of the generic four-thruster vehicle of the book's Chapter 1 (Eqs. 1.35-1.36).
/// T1, T2 push along x with lever arm gamma (yaw) and epsilon (pitch); T3, T4 are tilted by beta
/// in the y-z plane with lever arms delta (roll) and alpha (pitch/yaw).
struct FourThrusterGeometry {
  double alpha_m = 0.0;    ///< lever arm of T3/T4 for pitch and yaw [m]
  double beta_rad = 0.0;   ///< tilt of T3/T4 from the z axis [rad]
  double gamma_m = 0.0;    ///< lever arm of T1/T2 for yaw [m]
  double delta_m = 0.0;    ///< lever arm of T3/T4 for roll [m]
  double epsilon_m = 0.0;  ///< lever arm of T1/T2 for pitch [m]
};

/// Builds T (6 x 4) of Eq. 1.36 from the four-thruster geometry.
Mat6X FourThrusterConfiguration(const FourThrusterGeometry& g);

/// Builds T (6 x 6) of Eq. 3.8 for the benchmark ROV: alpha = beta = 45 deg and the exact lever
/// arms 0.155, 0.275, 0.3945, 0.0355, 0.4305, 0.6605 m (Table 3.11 prints this matrix rounded).
Mat6X BenchmarkThrusterConfiguration();

/// A complete vehicle. Matrices are 6x6 in the order [u v w p q r] unless stated otherwise.
struct Vehicle {
  std::string name = "vehicle";
  double mass_kg = 0.0;                   ///< m: rigid-body mass [kg]
  double gravity_m_s2 = 9.81;             ///< g [m/s^2]; the dynamics use weight_N, not m g
  double weight_N = 0.0;                  ///< W [N], nominally m g (VehicleWarnings says when not)
  double buoyancy_N = 0.0;                ///< B = rho g V [N]
  Mat3 inertia_kg_m2 = Mat3::Zero();      ///< I_O: inertia tensor about the body origin [kg m^2], as it
                                          ///< stands in M_RB (Eq. 1.3): [[Ix, -Ixy, -Ixz], ...]
  Vec3 r_g_m = Vec3::Zero();              ///< r_G: centre of gravity in body axes [m]
  Vec3 r_b_m = Vec3::Zero();              ///< r_B: centre of buoyancy in body axes [m]
  Mat6 added_mass = Mat6::Zero();         ///< M_A = -[X_udot ...] (SI: kg, kg m, kg m^2)
  Mat6 linear_damping = Mat6::Zero();     ///< D_L = -diag(X_u, ...) (SI: N s/m, N m s/rad)
  Mat6 quadratic_damping = Mat6::Zero();  ///< D_Q, D(nu) = D_L + D_Q diag(|nu|) (SI)
  Mat6X thruster_matrix;                  ///< T (6 x n): tau = T u [N, N m per N]
  double thruster_gain = 1.0;             ///< f_T: thrust per command volt [N/V] (Sect. 1.3)
  VecX command_min_V;                     ///< lower limit of each thruster command [V] (n)
  VecX command_max_V;                     ///< upper limit of each thruster command [V] (n)
  /// Each thruster's steady map and dynamics (model/thruster.h): n entries, or empty for the
  /// book's ideal thrusters (thrust f_T u_bar, instantly).
  std::vector<ThrusterModel> thruster_models;

  int thruster_count() const { return static_cast<int>(thruster_matrix.cols()); }
};

/// The built-in benchmark ROV, exactly as docs/model.md gives it (Table 3.11, Eq. 3.8).
Vehicle BenchmarkVehicle();

/// The rigid-body inertia matrix M_RB of Eq. 1.3 (Fossen 2011 Eq. 3.44), 6x6.
Mat6 RigidBodyMass(const Vehicle& v);

/// Throws InputError naming `source` and the offending field if the vehicle is physically
/// inconsistent (non-positive mass, M = M_RB + M_A not symmetric positive definite, limits,
/// non-finite numbers, damping not positive semi-definite, thruster sizes).
void ValidateVehicle(const Vehicle& v, const std::string& source);

/// What is legal but probably a mistake, one sentence each naming `source` and the fields: today,
/// a weight W that differs from m g by more than 0.1 % (the restoring forces of Eq. 1.33 use W as
/// given, so a vehicle weighed in water, or with a different g, may mean it). Empty when none.
std::vector<std::string> VehicleWarnings(const Vehicle& v, const std::string& source);

}  // namespace rovbench
