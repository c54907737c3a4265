#include "rovbench/sim/metrics.h"

#include <cmath>
#include <limits>

#include "rovbench/control/controller.h"

namespace rovbench {

ClosedLoopMetrics ComputeMetrics(const ClosedLoopResult& r, double control_period_s) {
  ClosedLoopMetrics m;
  const int N = r.samples();
  if (N == 0) return m;
  MatX e(6, N), ef(6, N);  // error to the reference at t_k, and to its final pose
  const Vec6 target = r.reference.col(N - 1);
  for (int k = 0; k < N; ++k) {
    const Vec6 eta = r.states.col(k).head<6>();
    e.col(k) = PoseError(Vec6(r.reference.col(k)), eta);
    ef.col(k) = PoseError(target, eta);
  }
  auto trapz = [&](auto f) {
    double s = 0.0;
    for (int k = 1; k < N; ++k) s += 0.5 * (f(k - 1) + f(k)) * (r.t(k) - r.t(k - 1));
    return s;
  };
  const double t_end = r.t(N - 1);
  for (int i = 0; i < 6; ++i) {
    DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
    d.iae = trapz([&](int k) { return std::abs(e(i, k)); });
    d.ise = trapz([&](int k) { return e(i, k) * e(i, k); });
    d.itae = trapz([&](int k) { return r.t(k) * std::abs(e(i, k)); });
    d.error_2norm = std::sqrt(d.ise);
    double sum = 0.0;
    int count = 0;
    for (int k = 0; k < N; ++k) {
      if (r.t(k) >= 0.9 * t_end) {
        sum += e(i, k);
        ++count;
      }
    }
    d.steady_state_error = count > 0 ? sum / count : e(i, N - 1);
    // Step response figures refer to where the reference ends, so that a moving reference
    // (waypoints) is judged by its arrival like a set-point is.
    const double step = ef(i, 0);
    d.has_step = std::abs(step) > 1e-9;
    if (d.has_step) {
      double past = 0.0;
      for (int k = 0; k < N; ++k) past = std::max(past, -ef(i, k) * (step > 0 ? 1.0 : -1.0));
      d.overshoot_pct = 100.0 * past / std::abs(step);
      const double band = 0.02 * std::abs(step);
      d.settling_time_s = 0.0;
      for (int k = N - 1; k >= 0; --k) {
        if (std::abs(ef(i, k)) > band) {
          d.settling_time_s = k == N - 1 ? std::numeric_limits<double>::infinity() : r.t(k + 1);
          break;
        }
      }
    }
  }
  m.position_iae = trapz([&](int k) { return e.col(k).head<3>().norm(); });
  m.position_error_2norm = std::sqrt(trapz([&](int k) { return e.col(k).head<3>().squaredNorm(); }));
  m.position_error_final = e.col(N - 1).head<3>().norm();
  // Commands are held over [t_k, t_k + Ts): rectangle rule, not trapezoid.
  for (int k = 0; k + 1 < N; ++k) {
    const double dt = r.t(k + 1) - r.t(k);
    m.effort_abs += r.commands.col(k).cwiseAbs().sum() * dt;
    m.effort_sq += r.commands.col(k).squaredNorm() * dt;
  }
  m.time_saturated_s = static_cast<double>(r.saturated_samples) * control_period_s;
  for (int k = 0; k < N; ++k) {
    m.max_abs_roll = std::max(m.max_abs_roll, std::abs(r.states(3, k)));
    m.max_abs_pitch = std::max(m.max_abs_pitch, std::abs(r.states(4, k)));
  }
  return m;
}

}  // namespace rovbench
