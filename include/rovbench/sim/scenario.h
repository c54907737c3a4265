// What an open-loop run is made of: thruster commands over time, the environment (current and
// disturbance wrench), the initial state, the solver and the sampling of the results.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rovbench/model/types.h"
#include "rovbench/sim/current.h"
#include "rovbench/sim/solver.h"
#include "rovbench/sim/tether.h"

namespace rovbench {

/// Thruster commands u_bar(t) [V], one value per thruster (n).
/// Previous: each row holds until the next (steps; a row at t = 0 is a constant command).
/// Linear: linear interpolation between rows. Before the first and after the last row the
/// nearest row holds.
struct InputSchedule {
  enum class Interpolation { Previous, Linear };
  std::vector<double> times_s;   ///< strictly increasing
  std::vector<VecX> commands_V;  ///< same length as times_s, each of size n
  Interpolation interpolation = Interpolation::Previous;

  static InputSchedule Constant(const VecX& commands_V);
  int thruster_count() const { return commands_V.empty() ? 0 : static_cast<int>(commands_V[0].size()); }
  /// Right-continuous value at t.
  VecX At(double t) const;
  /// The same into a buffer (no allocation once `out` has the right size).
  void At(double t, VecX* out) const;
  /// Value on the segment [seg_start, seg_end] with t clamped to it, so that a solver step that
  /// overshoots a breakpoint keeps integrating the segment's own (smooth) input.
  void AtInSegment(double t, double seg_start, double seg_end, VecX* out) const;
};

/// An external wrench tau_env(t) on the vehicle [N, N m], in the body or the earth (NED) frame.
/// Earth-frame wrenches are rotated into the body frame with R(eta)^T; their moments are taken
/// about the body origin.
struct Disturbance {
  enum class Kind { None, Constant, Sinusoid, Table };
  enum class Frame { Body, Earth };
  Kind kind = Kind::None;
  Frame frame = Frame::Body;
  Vec6 constant = Vec6::Zero();  ///< Constant: the wrench
  Vec6 offset = Vec6::Zero();    ///< Sinusoid: offset + amplitude sin(frequency t + phase)
  Vec6 amplitude = Vec6::Zero();
  Vec6 frequency_rad_s = Vec6::Zero();
  Vec6 phase_rad = Vec6::Zero();
  std::vector<double> times_s;  ///< Table: strictly increasing times
  std::vector<Vec6> values;     ///< Table: wrench at each time, linearly interpolated

  /// The wrench in the frame it was given, at time t.
  Vec6 At(double t) const;
  /// Absent, or constant in the body frame: then it depends on neither t nor the attitude.
  bool FixedInBody() const { return kind == Kind::None || (kind == Kind::Constant && frame == Frame::Body); }
};

/// Ocean current (irrotational; Fossen 2011 Sect. 10.3) and disturbance.
struct Environment {
  Vec3 current_ned_m_s = Vec3::Zero();  ///< the constant current in NED [m/s]
  /// Variation in time and depth (sim/current.h); inactive by default: the constant current.
  CurrentVariation current_variation;
  Disturbance disturbance;
  /// A tether from an anchor to the vehicle (sim/tether.h); absent by default.
  std::optional<TetherParameters> tether;
};

struct Scenario {
  double duration_s = 300.0;            ///< simulated time [s]
  double sample_time_s = 0.1;           ///< spacing of the result rows [s]
  Vec12 initial_state = Vec12::Zero();  ///< [eta; nu] at t = 0
  InputSchedule inputs;                 ///< thruster commands [V]
  Environment environment;
  SolverOptions solver;
};

/// InputError naming `source` for a non-finite current or disturbance, or a disturbance table whose
/// times do not increase.
void ValidateEnvironment(const Environment& e, const std::string& source);

/// InputError "source: tether.length_m: ..." when the tether, unstretched, cannot reach from its
/// anchor to the attachment point of a vehicle at `initial_state`: it would start strained by
/// more than a cable survives (its length below the distance).
void CheckTetherReach(const Environment& e, const Vec12& initial_state, const std::string& source);

/// Throws InputError naming `source` when the scenario is inconsistent with a vehicle of
/// `thruster_count` thrusters (sizes, non-finite numbers, non-increasing times, bad tolerances).
void ValidateScenario(const Scenario& s, int thruster_count, const std::string& source);

}  // namespace rovbench
