// A simulation driven by a person: the viewer's live mode (the book's joystick of Sect. 3.6.1).
//
// The plant (sim/plant.h) is integrated by fixed-step RK4 at the control period, with the
// environment's current and disturbance, exactly as in the closed-loop harness. Commands come
// in two modes:
// - manual (no controller): six stick axes in [-1, 1] (surge, sway, heave, roll, pitch, yaw) ask
//   for that fraction of the largest pure wrench the thrusters can deliver in each degree of
//   freedom, which the allocator turns into thruster commands; or thruster commands directly [V];
// - controller: the axes move the controller's set-point at `setpoint_speed` (surge and sway in the
//   set-point's heading frame), or a set-point is given outright.
// A dead-man zeroes the axes (and direct commands) when none arrive for `deadman_s` of simulated
// time, so a page that closes with a key held does not leave the vehicle running.
//
// Not thread-safe: the caller serialises calls (the live command holds one mutex).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "rovbench/control/allocation.h"
#include "rovbench/control/controller.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"
#include "rovbench/sim/scenario.h"

namespace rovbench {

struct LiveOptions {
  double control_period_s = 0.01;  ///< plant step and controller period [s]
  AllocationMethod allocation = AllocationMethod::PseudoInverse;
  VecX allocation_weights;  ///< for the weighted inverse (n); empty means ones
  Vec12 initial_state = Vec12::Zero();
  std::optional<Vec6> initial_setpoint;  ///< controller mode; default: the initial pose
  Environment environment;
  double deadman_s = 0.5;  ///< simulated time without a command after which it is dropped [s]
  /// Set-point speed at full axis [m/s for surge, sway, heave; rad/s for roll, pitch, yaw].
  Vec6 setpoint_speed = (Vec6() << 0.5, 0.5, 0.3, 0.0, 0.0, 0.5).finished();
};

class LiveSimulation {
 public:
  /// `controller` may be null (manual mode). Keeps a pointer to `model`, which must outlive it.
  /// Throws InputError for a non-positive period or dead-man time or a non-finite initial state.
  LiveSimulation(const Model& model, std::unique_ptr<Controller> controller, const LiveOptions& options);
  ~LiveSimulation();
  LiveSimulation(Model&&, std::unique_ptr<Controller>, const LiveOptions&) = delete;

  bool manual() const { return controller_ == nullptr; }
  std::string controller_name() const;

  /// Stick axes in [-1, 1] (6). InputError when one is non-finite or outside [-1, 1].
  void SetAxes(const Vec6& axes);
  /// Thruster commands [V] (n), manual mode only; clipped to the limits. InputError when the size
  /// is wrong, a value is non-finite or a controller is in charge.
  void SetThrusters(const VecX& command_V);
  /// The controller's set-point eta_d [m, rad] (6), controller mode only. InputError when non-finite
  /// or in manual mode.
  void SetSetpoint(const Vec6& eta_d);
  /// Back to the initial state, set-point and time 0; the controller is reset.
  void Reset();

  /// Advances by whole control periods up to `seconds` of simulated time (the remainder carries to
  /// the next call, so many short calls make the same run as one long one). Throws RunError, and
  /// stays where it was, when the state becomes non-finite or the Euler kinematics singular.
  void Advance(double seconds);

  double time() const { return t_; }
  const Vec12& state() const { return x_; }
  const VecX& command() const { return command_; }  ///< saturated commands held now [V] (n)
  VecX thrust() const;                              ///< f_T * command [N] (n)
  const Vec6& axes() const { return axes_; }
  std::optional<Vec6> setpoint() const;
  /// The largest pure wrench per degree of freedom within the limits [N, N m] (6): full axis.
  const Vec6& full_axis_wrench() const { return full_axis_; }

 private:
  void Step();

  const Model* model_;
  std::unique_ptr<Controller> controller_;
  LiveOptions options_;
  Allocator allocator_;
  AllocationResult allocation_;
  Plant plant_;  // drives from options_.environment, declared above it
  Rk4Integrator<> rk4_;
  OdeState xs_, next_;  // the plant's whole state, and the step's scratch copy (kept on failure)
  Vec6 full_axis_ = Vec6::Zero();
  double t_ = 0.0;
  double pending_ = 0.0;  // simulated time asked for but not yet stepped [s]
  Vec12 x_;               // the rigid-body part of xs_, for state()
  VecX command_;
  Vec6 axes_ = Vec6::Zero();
  VecX direct_;  // direct thruster commands; empty when the axes are in charge
  double last_command_t_ = 0.0;
  Vec6 setpoint_ = Vec6::Zero();
  double last_update_t_ = -1.0;
};

}  // namespace rovbench
