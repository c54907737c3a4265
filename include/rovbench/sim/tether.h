// A lumped-mass model of the umbilical (tether) between a fixed or steadily moving anchor (a clump
// weight, a tether management system, a support vessel) and the vehicle: N point masses joined by
// N + 1 straight elastic segments that carry tension only, with Morison drag and normal added mass
// in the water. It follows the lumped-mass ROV tether model of Driscoll, Lueck and Nahon (2000,
// "Development and validation of a lumped-mass dynamics model of a deep-sea ROV system", Applied
// Ocean Research 22); Buckham, Driscoll and Nahon (2004, "Development of a finite element cable
// model for use in low-tension dynamics simulation", J. Applied Mechanics 71) treat the slack
// regime it also meets. docs/tether.md gives the equations, the sources of the default numbers, the
// stable step and the tests' tolerances.
//
// Frames and units: NED earth frame (x north, y east, z down; gravity along +z), SI units [m, s, kg,
// N]. Nodes and segments are numbered from the anchor: segment 0 joins the anchor to node 0, segment
// j joins node j - 1 to node j, segment N joins node N - 1 to the vehicle's attachment point.
#pragma once

#include <limits>
#include <optional>
#include <string>

#include "rovbench/model/types.h"

namespace rovbench {

/// The scenario file's `tether:` block, key for key (docs/tether.md lists the defaults' sources).
/// Required keys default to NaN so that a forgotten one fails validation with its name.
struct TetherParameters {
  static constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();

  double length_m = kNotGiven;    ///< unstretched length L [m]
  double diameter_m = kNotGiven;  ///< hydrodynamic diameter d [m]: drag, added mass, buoyancy
  /// Exactly one of the two: the mass per metre in air mu [kg/m], or the weight in water per metre
  /// w [N/m] (positive sinks, negative floats), from which mu = w / g + rho pi d^2 / 4.
  std::optional<double> linear_density_kg_m;
  std::optional<double> wet_weight_N_m;
  double axial_stiffness_N = kNotGiven;  ///< EA [N]
  /// Axial internal damping c [N s]: a taut segment's tension is EA strain + c strain_rate.
  double damping_N_s = 0.0;
  double normal_drag_coefficient = 1.2;        ///< Cn, on the projected area d l (Morison)
  double tangential_drag_coefficient = 0.01;   ///< Ct, on the wetted area pi d l (skin friction)
  double normal_added_mass_coefficient = 1.0;  ///< Ca, on the displaced volume pi d^2 / 4 l
  int nodes = 20;                              ///< N free nodes, N >= 2
  double water_density_kg_m3 = 1025.0;         ///< rho [kg/m^3] (sea water)
  double gravity_m_s2 = 9.81;                  ///< g [m/s^2]
  Vec3 anchor_ned_m = Vec3::Zero();            ///< anchor position at t = 0 [m, NED]
  /// Anchor velocity [m/s, NED]: zero for a fixed anchor, else a support vessel moving steadily,
  /// anchor(t) = anchor_ned_m + anchor_velocity_ned_m_s t.
  Vec3 anchor_velocity_ned_m_s = Vec3::Zero();
  /// The attachment point on the vehicle [m, body axes about the body origin]; the plant turns it
  /// into NED and applies the tether force there. Stored and validated here only.
  Vec3 attachment_body_m = Vec3::Zero();
};

/// InputError "source: tether.<key>: must be ..., got <value> [unit]" (no "source: " when `source`
/// is empty) for the first bad parameter: a non-finite number, a length, diameter, stiffness,
/// density or gravity that is not positive, a negative damping or coefficient, nodes < 2 (or above
/// 10000), both or neither of linear_density_kg_m and wet_weight_N_m, or a wet weight so negative
/// that the mass per metre would not be positive.
void ValidateTetherParameters(const TetherParameters& p, const std::string& source);

class Tether {
 public:
  /// Validates (ValidateTetherParameters) and precomputes the per-node constants.
  explicit Tether(const TetherParameters& p, const std::string& source);

  const TetherParameters& parameters() const { return p_; }
  int nodes() const { return n_; }
  /// 6 N doubles: [p_0 (3), v_0 (3), ..., p_{N-1}, v_{N-1}], node positions [m] and velocities
  /// [m/s] in NED.
  int state_size() const { return 6 * n_; }

  double SegmentRestLength() const { return l0_; }  ///< l0 = L / (N + 1) [m]
  double MassPerMetre() const { return mu_; }       ///< mu, in air [kg/m]
  double WetWeightPerMetre() const { return w_; }   ///< w = (mu - rho pi d^2 / 4) g [N/m]
  double NodeMass() const { return m_; }            ///< mu l0 [kg]
  double NodeAddedMass() const { return ma_; }      ///< rho Ca pi d^2 / 4 l0 [kg], normal only
  /// The wet weight of the half segment at the vehicle end, w l0 / 2 [N] (+z in NED), which
  /// Derivative's vehicle force leaves out (docs/tether.md, "the two ends"); a plant may add it.
  double VehicleEndHalfWeight() const { return 0.5 * w_ * l0_; }

  Vec3 AnchorPosition(double t) const { return p_.anchor_ned_m + p_.anchor_velocity_ned_m_s * t; }
  Vec3 AnchorVelocity() const { return p_.anchor_velocity_ned_m_s; }

  /// A start at rest (velocities 0) with the vehicle's attachment point at `attachment_ned` [m,
  /// NED], into x (state_size() doubles). Anchor and attachment at least L apart: the nodes evenly on
  /// the straight line (uniform strain). Closer: the inextensible catenary of length L hanging in
  /// the vertical plane through both ends (Irvine 1981, Ch. 1), nodes at arc lengths (i + 1) l0,
  /// so no segment starts strained; a chord within 1e-6 L of vertical hangs as a vertical fold.
  void InitialState(double t, const Vec3& attachment_ned, double* x) const;

  /// Position of node i (0 <= i < N) in state x [m, NED].
  Vec3 NodePosition(const double* x, int i) const;
  Vec3 NodeVelocity(const double* x, int i) const;

  /// dx/dt (state_size() doubles) at time t. attachment_ned [m] and attachment_velocity_ned [m/s]:
  /// the vehicle end of segment N. current_ned: nodes() water velocities [m/s, NED], one per node,
  /// or nullptr for still water; its time derivative is neglected (a steady current, docs/tether.md).
  /// force_on_vehicle_ned (may be nullptr): the force segment N applies to the vehicle at the
  /// attachment point [N, NED], its tension pulling the vehicle towards node N - 1; zero when that
  /// segment is slack. Does not allocate.
  void Derivative(double t, const double* x, double* dxdt, const Vec3& attachment_ned,
                  const Vec3& attachment_velocity_ned, const Vec3* current_ned,
                  Vec3* force_on_vehicle_ned) const;

  /// Tension of segment j (0 <= j <= N) [N]: max(0, EA e + c de/dt) when its strain
  /// e = l / l0 - 1 is positive, else 0 (a cable does not push).
  double SegmentTension(double t, const double* x, int segment, const Vec3& attachment_ned,
                        const Vec3& attachment_velocity_ned) const;

  /// The largest RK4 step [s] that keeps the axial waves stable (the stiffest part of the model):
  /// every mode of the chain of springs EA / l0 and dashpots c / l0 between node masses mu l0, whose
  /// eigenvalues are bounded by those of mu_k = 4 (Gershgorin), has h lambda inside RK4's stability
  /// region. Without damping this is 2 sqrt(2) / omega_max, omega_max = 2 sqrt(EA / (l0 m)).
  double StableStep() const;

  /// Total mechanical energy [J] with the vehicle end at attachment_ned: kinetic (node mass, plus
  /// added mass on the normal velocity), elastic (0.5 EA e^2 l0 per taut segment) and the potential
  /// of weight minus buoyancy (-w l0 z per node, z down). Conserved without drag and damping, with
  /// fixed ends and normal_added_mass_coefficient = 0 (docs/tether.md says why not with added mass).
  double Energy(double t, const double* x, const Vec3& attachment_ned) const;

 private:
  TetherParameters p_;
  int n_;
  double l0_, mu_, w_, m_, ma_;
  double node_weight_;      // w l0 [N]
  double drag_normal_;      // 0.5 rho Cn d l0 [kg/m]
  double drag_tangential_;  // 0.5 rho Ct pi d l0 [kg/m]
  double inv_mass_;         // 1 / m
  double inv_mass_normal_;  // 1 / (m + ma)
  double ea_, ea_over_l0_, c_over_l0_;
};

}  // namespace rovbench
