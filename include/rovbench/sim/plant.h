// The plant: the vehicle in its environment, driven by thruster commands. Every simulation in
// rovbench (open loop, closed loop, live, Monte Carlo) integrates this one right-hand side:
//
//   x_dot = f(t, x, u_bar) with x = [eta; nu; thruster states; tether nodes],
//   tau = T F(u_bar, thruster states, faults) + tau_env(t, eta) + tau_tether,   (Sect. 3.7)
//   [eta_dot; nu_dot] = StateDerivative(model, [eta; nu], tau, v_c, v_c_dot)   (Eqs. 1.43-1.45)
//
// F is the thrust of each thruster [N]: f_T sat(u_bar) for the book's ideal thrusters, else the
// thruster models of model/thruster.h (their states integrated with the rest) and the faults
// applied so far (ApplyFault). The current v_c is the environment's (constant in NED, or varying in
// time and depth: sim/current.h); tau_env its disturbance (sim/scenario.h). The commands come
// either held (a zero-order hold from the last call of HoldCommands: the closed loop and live) or
// from an open-loop schedule inside one of its segments.
//
// With ideal thrusters, no fault, a constant current and no tether (the book's plant), the
// evaluation is the one of the book's model and gives its results bit for bit.
//
// Model (parameters) and Plant (the workspace: the held wrench and scratch vectors) are separate, as
// in Pinocchio and MuJoCo: a Plant allocates nothing per evaluation. Not thread-safe: one Plant per
// thread.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rovbench/model/dynamics.h"
#include "rovbench/sim/current.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/scenario.h"
#include "rovbench/sim/tether.h"

namespace rovbench {

/// Where each block of states sits in the plant's state vector. The 12 rigid-body states come first
/// in every plant (so a 12-element prefix is always [eta; nu]); extension blocks follow.
struct StateLayout {
  static constexpr int kRigidBody = 12;  ///< [x y z phi theta psi u v w p q r]
  int thrusters = 0;                     ///< one state per thruster with dynamics, in thruster order
  int tether = 0;                        ///< 6 per tether node (sim/tether.h), after the thrusters

  int extension() const { return thrusters + tether; }
  int size() const { return kRigidBody + extension(); }
  int thruster_offset() const { return kRigidBody; }
  int tether_offset() const { return kRigidBody + thrusters; }
};

/// A thruster fault (docs/thrusters.md): from at_s on, thruster `thruster` (0-based here; files
/// count from 1) gives no thrust (Lost), holds the thrust it had at at_s (Stuck), or gives `factor`
/// times its thrust (Degraded, 0 <= factor <= 1).
struct ThrusterFault {
  enum class Kind { Lost, Stuck, Degraded };
  int thruster = 0;
  double at_s = 0.0;
  Kind kind = Kind::Lost;
  double factor = 0.0;  ///< Degraded only
};
const char* FaultKindName(ThrusterFault::Kind k);  ///< "lost", "stuck", "degraded"
/// InputError "source: faults[i].<key>: ..." for a thruster out of range, a negative or non-finite
/// time, or a factor outside [0, 1].
void ValidateFaults(const std::vector<ThrusterFault>& faults, int thruster_count, const std::string& source);

class Plant {
 public:
  /// Keeps references to `model` and `environment`, which must outlive the plant. The environment
  /// must have been validated (ValidateEnvironment). Commands start held at zero.
  Plant(const Model& model, const Environment& environment);
  Plant(Model&&, const Environment&) = delete;
  Plant(const Model&, Environment&&) = delete;

  const Model& model() const { return model_; }
  const Environment& environment() const { return env_; }
  const StateLayout& layout() const { return layout_; }
  int thruster_count() const { return model_.vehicle.thruster_count(); }

  /// A state vector of the layout's size: the rigid body's, then each thruster with dynamics at
  /// the thrust of zero command (at rest).
  OdeState InitialState(const Vec12& rigid_body) const;
  /// The book's plant (ideal thrusters, no fault so far, constant current, no tether).
  bool ideal() const { return ideal_; }

  /// Holds thruster commands u_bar [V] (n) from now until the next call (zero-order hold): they
  /// are saturated and their wrench T F_T sat(u_bar) computed once here, not per evaluation.
  void HoldCommands(const VecX& command_V);
  /// Takes the commands from `schedule` on its segment [start, end] (no step of the schedule inside;
  /// a Linear schedule is interpolated at each evaluation, with t clamped to the segment, as is the
  /// disturbance). The schedule must outlive the segment.
  void FollowSchedule(const InputSchedule& schedule, double start, double end);

  /// The held commands after saturation [V] (n) (HoldCommands only).
  const VecX& saturated_commands() const { return saturated_; }
  /// The held thruster wrench T F_T sat(u_bar) [N, N m] (HoldCommands only, ideal thrusters).
  const Vec6& thruster_wrench() const { return thrust_; }

  /// From now on thruster fault.thruster acts as `fault` says; x is the state now (a stuck
  /// thruster keeps the thrust it has in x). Faults compose: a later fault on the same thruster
  /// replaces the earlier one.
  void ApplyFault(const ThrusterFault& fault, const OdeState& x);
  /// Each thruster's thrust [N] (n) in state x under the held commands and the faults so far.
  void Thrust(const OdeState& x, VecX* thrust_N) const;
  /// Names of the extension states, for result files ("thrust1_N", "n3_rad_s", ...,
  /// "tether1_x", ..., "tether1_vz", ...).
  std::vector<std::string> ExtensionStateNames() const;

  /// The tether (sim/tether.h), when the environment has one.
  const Tether* tether() const { return tether_ ? &*tether_ : nullptr; }
  /// The largest RK4 step [s] the plant's stiffest part allows (the tether's axial waves), or
  /// infinity without a tether. Integrators of a tethered plant step below it.
  double StableStep() const;
  /// The tether's force on the vehicle [N, NED] in state x (zero without a tether), with the
  /// wet weight of the half segment at the vehicle.
  Vec3 TetherForce(const OdeState& x, double t) const;
  /// dx/dt at (t, x); odeint calls this. Throws RunError when theta reaches the Euler kinematics'
  /// singularity (within the model's margin of +-90 deg).
  void operator()(const OdeState& x, OdeState& dxdt, double t);

  /// RunError naming t and the first non-finite state, if any.
  void CheckFinite(const OdeState& x, double t) const;

  /// Right-hand-side evaluations since construction.
  long evaluations() const { return evaluations_; }

 private:
  void ThrustInto(const double* x, VecX* out) const;
  void MakeGeneralWorkspace();
  void SteadyFromSaturated();

  const Model& model_;
  const Environment& env_;
  StateLayout layout_;
  bool ideal_ = true;
  std::vector<int> state_index_;  // per thruster: its state's index in x, or -1 (static)
  VecX steady_;                   // F_ss of the saturated commands [N] (n)
  VecX fault_gain_;               // 1, 0 (lost) or the degraded factor (n)
  std::vector<char> stuck_;       // per thruster: stuck
  VecX stuck_thrust_;             // the thrust a stuck thruster holds [N] (n)
  mutable VecX thrust_scratch_;   // (n)
  std::optional<Tether> tether_;
  mutable std::vector<Vec3> node_current_;  // water velocity at each tether node (N)
  // A disturbance that is absent or constant in the body frame is added into the held wrench once,
  // not at each of the integrator's stages.
  bool fixed_disturbance_ = false;
  const InputSchedule* schedule_ = nullptr;  // FollowSchedule mode when set
  double segment_start_ = 0.0, segment_end_ = 0.0;
  Vec6 thrust_ = Vec6::Zero();  // T F_T sat(u_bar) of the held commands
  Vec6 held_ = Vec6::Zero();    // thrust_ plus the fixed disturbance, when fixed_disturbance_
  VecX command_, saturated_;    // scratch and held values (n): sized once
  CurrentField current_;
  long evaluations_ = 0;
};

/// Throws RunError naming t and theta when theta is within the model's margin of +-90 deg (the
/// Euler kinematics' singularity, Eq. 1.25). One compare in the common case |theta| < pi/2 - 0.01.
void CheckEulerSingularity(const Model& model, double t, double theta);

/// The body-frame disturbance wrench at time t and attitude eta (rotates earth-frame wrenches with
/// R(eta)^T, Eq. 1.25) [N, N m].
Vec6 DisturbanceBodyWrench(const Disturbance& d, double t, const Vec6& eta);

}  // namespace rovbench
