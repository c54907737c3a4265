// The plant: the vehicle in its environment, driven by thruster commands. Every simulation in
// rovbench (open loop, closed loop, live, Monte Carlo) integrates this one right-hand side:
//
//   x_dot = f(t, x, u_bar) with x = [eta; nu; extension states],
//   tau = T F_T sat(u_bar) + tau_env(t, eta),       (Sect. 3.7; docs/model.md)
//   [eta_dot; nu_dot] = StateDerivative(model, [eta; nu], tau, v_c)   (Eqs. 1.43-1.45)
//
// with the current v_c constant in NED and the disturbance tau_env of the environment
// (sim/scenario.h). The commands come either held (a zero-order hold from the last call of
// HoldCommands: the closed loop and live) or from an open-loop schedule inside one of its segments.
//
// Model (parameters) and Plant (the workspace: the held wrench and scratch vectors) are separate, as
// in Pinocchio and MuJoCo: a Plant allocates nothing per evaluation. Not thread-safe: one Plant per
// thread.
#pragma once

#include "rovbench/model/dynamics.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/scenario.h"

namespace rovbench {

/// Where each block of states sits in the plant's state vector. The 12 rigid-body states come first
/// in every plant (so a 12-element prefix is always [eta; nu]); extension blocks follow.
struct StateLayout {
  static constexpr int kRigidBody = 12;  ///< [x y z phi theta psi u v w p q r]
  int extension = 0;                     ///< states after the rigid body (none yet)

  int size() const { return kRigidBody + extension; }
};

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

  /// A state vector of the layout's size: [initial; 0 for the extension states].
  OdeState InitialState(const Vec12& rigid_body) const;

  /// Holds thruster commands u_bar [V] (n) from now until the next call (zero-order hold): they
  /// are saturated and their wrench T F_T sat(u_bar) computed once here, not per evaluation.
  void HoldCommands(const VecX& command_V);
  /// Takes the commands from `schedule` on its segment [start, end] (no step of the schedule inside;
  /// a Linear schedule is interpolated at each evaluation, with t clamped to the segment, as is the
  /// disturbance). The schedule must outlive the segment.
  void FollowSchedule(const InputSchedule& schedule, double start, double end);

  /// The held commands after saturation [V] (n) (HoldCommands only).
  const VecX& saturated_commands() const { return saturated_; }
  /// The held thruster wrench T F_T sat(u_bar) [N, N m] (HoldCommands only).
  const Vec6& thruster_wrench() const { return thrust_; }

  /// dx/dt at (t, x); odeint calls this. Throws RunError when theta reaches the Euler kinematics'
  /// singularity (within the model's margin of +-90 deg).
  void operator()(const OdeState& x, OdeState& dxdt, double t);

  /// RunError naming t and the first non-finite state, if any.
  void CheckFinite(const OdeState& x, double t) const;

  /// Right-hand-side evaluations since construction.
  long evaluations() const { return evaluations_; }

 private:
  const Model& model_;
  const Environment& env_;
  StateLayout layout_;
  // A disturbance that is absent or constant in the body frame is added into the held wrench once,
  // not at each of the integrator's stages.
  bool fixed_disturbance_ = false;
  const InputSchedule* schedule_ = nullptr;  // FollowSchedule mode when set
  double segment_start_ = 0.0, segment_end_ = 0.0;
  Vec6 thrust_ = Vec6::Zero();  // T F_T sat(u_bar) of the held commands
  Vec6 held_ = Vec6::Zero();    // thrust_ plus the fixed disturbance, when fixed_disturbance_
  VecX command_, saturated_;    // scratch and held values (n): sized once
  long evaluations_ = 0;
};

/// Throws RunError naming t and theta when theta is within the model's margin of +-90 deg (the
/// Euler kinematics' singularity, Eq. 1.25). One compare in the common case |theta| < pi/2 - 0.01.
void CheckEulerSingularity(const Model& model, double t, double theta);

/// The body-frame disturbance wrench at time t and attitude eta (rotates earth-frame wrenches with
/// R(eta)^T, Eq. 1.25) [N, N m].
Vec6 DisturbanceBodyWrench(const Disturbance& d, double t, const Vec6& eta);

}  // namespace rovbench
