// The ODE integrators of every simulation in rovbench: open loop, closed loop, live and the
// identification models. Boost.Odeint does the stepping; this module fixes how the steps are laid
// out in time, so that each caller gets the same arithmetic for the same request.
//
// A system is any callable `f(const State& x, State& dxdt, double t)` (odeint's convention). State
// is any odeint state type: std::vector<double> for the plant (its size follows the plant's state
// layout), std::array<double, 1> for a scalar identification model.
#pragma once

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <functional>
#include <vector>

namespace rovbench {

/// The plant's state: the rigid-body states first, then any extension states (sim/plant.h).
using OdeState = std::vector<double>;

/// Classical fixed-step fourth-order Runge-Kutta (Butcher's tableau 1/6, 1/3, 1/3, 1/6).
template <class State = OdeState>
class Rk4Integrator {
 public:
  /// One step of length h from (t, x).
  template <class System>
  void Step(System& f, State& x, double t, double h) {
    stepper_.do_step(std::ref(f), x, t, h);
  }

  /// n steps of length h from t0 (the closed loop's substeps: step i starts at t0 + i h).
  template <class System>
  void Steps(System& f, State& x, double t0, double h, int n) {
    for (int i = 0; i < n; ++i) stepper_.do_step(std::ref(f), x, t0 + i * h, h);
  }

  /// From t0 to t1 in the fewest equal steps no longer than h_max (less 1e-9 of slack, so that a span
  /// of exactly k h_max takes k steps); the last step ends exactly at t1. Returns the steps taken.
  template <class System>
  long Advance(System& f, State& x, double t0, double t1, double h_max) {
    const double span = t1 - t0;
    const long n = std::max(1L, static_cast<long>(std::ceil(span / h_max - 1e-9)));
    const double he = span / static_cast<double>(n);
    double t = t0;
    for (long i = 0; i < n; ++i) {
      stepper_.do_step(std::ref(f), x, t, he);
      t = (i + 1 == n) ? t1 : t + he;
    }
    return n;
  }

 private:
  boost::numeric::odeint::runge_kutta4<State> stepper_;
};

/// Adaptive Dormand-Prince 5(4) with dense output (the book's ode45): steps are chosen for the
/// tolerances and states between steps come from the step's interpolant, so output samples never
/// shorten a step.
template <class State = OdeState>
class Dopri5Integrator {
 public:
  Dopri5Integrator(double atol, double rtol)
      : stepper_(boost::numeric::odeint::make_dense_output(
            atol, rtol, boost::numeric::odeint::runge_kutta_dopri5<State>())) {}

  /// Starts at (t, x) with a first trial step dt (it is shortened when it fails the tolerances).
  void Initialize(const State& x, double t, double dt) { stepper_.initialize(x, t, dt); }

  /// Steps until the current time is within `eps` of t or past it. After each step
  /// `after_step(state, time)` is called (the plant checks finiteness there). Returns the steps.
  template <class System, class AfterStep>
  long StepUntil(System& f, double t, double eps, AfterStep&& after_step) {
    long steps = 0;
    while (stepper_.current_time() < t - eps) {
      stepper_.do_step(std::ref(f));
      ++steps;
      after_step(stepper_.current_state(), stepper_.current_time());
    }
    return steps;
  }

  /// The state at t, which must lie in the last step: the step's end when t is within `eps` of it
  /// (no interpolation error at all), else the dense-output interpolant.
  void StateAt(double t, double eps, State& x) const {
    if (std::abs(t - stepper_.current_time()) <= eps) {
      x = stepper_.current_state();
    } else {
      stepper_.calc_state(t, x);
    }
  }

  double time() const { return stepper_.current_time(); }
  /// The step size the controller proposes next [s]: the start of the next segment reuses it.
  double step_size() const { return stepper_.current_time_step(); }

 private:
  using Stepper = decltype(boost::numeric::odeint::make_dense_output(
      1.0, 1.0, boost::numeric::odeint::runge_kutta_dopri5<State>()));
  Stepper stepper_;
};

}  // namespace rovbench
