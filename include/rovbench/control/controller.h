// The controller interface of the closed-loop harness (book Chapter 4). A controller sees the
// measured state and the reference at its own sample instants and returns the body-frame wrench
// it demands; the harness allocates it to thruster commands (Sect. 1.3), saturates them and holds
// them until the next sample.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rovbench/control/allocation.h"
#include "rovbench/model/dynamics.h"

namespace rovbench {

/// Desired motion in the earth frame: eta_d [m, rad] and its first two derivatives.
struct Reference {
  Vec6 eta = Vec6::Zero();
  Vec6 eta_dot = Vec6::Zero();
  Vec6 eta_ddot = Vec6::Zero();
};

/// What a run tells its controller before the first update (Controller::Start).
struct ControllerRunInfo {
  std::string scenario;           ///< the scenario's name ("" when it has none)
  double control_period_s = 0.0;  ///< the sample period Ts [s]
  int thrusters = 0;              ///< n, the length of a command vector
};

/// What a controller returns: a body wrench for the harness to allocate (the built-in laws), or
/// the thruster commands themselves (a controller that does its own allocation).
enum class ControllerOutput { Wrench, Commands };

class Controller {
 public:
  virtual ~Controller() = default;
  /// The command-line name ("pid-p", "pd-gravity", "backstepping", ...).
  virtual std::string name() const = 0;
  /// Back to the state before the first update (integrators, filters, memories).
  virtual void Reset() = 0;
  /// The demanded body wrench tau [N, N m] at time t [s] for measured state x = [eta; nu] (12);
  /// dt [s] is the time since the previous update (the sample period; 0 at the first).
  virtual Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) = 0;
  /// Called once per run after Reset and before the first update; a controller in another process
  /// (bridge/exec_controller.h) starts it here. Throws RunError when the controller cannot start.
  virtual void Start(const ControllerRunInfo& /*info*/) {}
  /// Called once when the run ends, normally or by an error (then from a destructor guard, so it
  /// must not throw). Default: nothing.
  virtual void Stop() noexcept {}
  /// Wrench (default): the harness calls Update and allocates. Commands: it calls UpdateCommands.
  virtual ControllerOutput output() const { return ControllerOutput::Wrench; }
  /// The thruster commands [V] (n) at time t, for a controller whose output() is Commands; the
  /// harness saturates them (never passing a non-finite one on). Default: throws std::logic_error.
  virtual VecX UpdateCommands(double t, double dt, const Vec12& x, const Reference& ref);
  /// Called after allocation with the wrench the thrusters could not deliver, so that
  /// integrating controllers can stop winding up. Default: ignored.
  virtual void OnSaturation(const Vec6& /*unmet*/) {}
  /// Called after each allocation with its whole result; the harness calls this, not OnSaturation.
  /// The default passes the unmet wrench to OnSaturation. Controllers with integrators override it
  /// to tell what the limits withheld (unmet - unreachable: stop integrating) from what a fault
  /// made unreachable (stop integrating only along those directions, ProjectOutWindup), so that
  /// they neither wind up in a lost degree of freedom nor give up integral action in the others.
  virtual void OnAllocation(const AllocationResult& a) { OnSaturation(a.unmet); }
  /// One line on the controller's internal health since Reset (solver statistics, faults), for
  /// reports; empty when there is nothing to say.
  virtual std::string Diagnostics() const { return {}; }
};

/// Earth-frame pose error eta_d - eta with the three angle errors wrapped to (-pi, pi].
Vec6 PoseError(const Vec6& eta_d, const Vec6& eta);

/// Directional anti-windup for an integrator state I (6) whose wrench contribution changes by
/// d tau = G dI (6x6 sensitivity, given as a = G' w for w the unreachable wrench): removes from the
/// increment `dI` its component along a when that component would push the demand further into the
/// unreachable direction (a'dI > 0); an increment that unwinds passes. No-op when w = 0.
void ProjectOutWindup(const Vec6& a, Vec6* dI);

}  // namespace rovbench
