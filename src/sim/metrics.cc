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

void MetricStream::Add(double tk, const Vec6& eta, const Vec6& eta_d, const VecX& u) {
  const Vec6 e = PoseError(eta_d, eta);
  const Vec6 ef = PoseError(target_, eta);
  if (k_ == 0) step_ = ef;
  const double norm = e.head<3>().norm(), norm2 = e.head<3>().squaredNorm();
  if (k_ > 0) {
    const double t0 = t_prev_, dt = tk - t0;
    for (int i = 0; i < 6; ++i) {
      DofMetrics& d = m_.dof[static_cast<std::size_t>(i)];
      d.iae += 0.5 * (std::abs(e_prev_(i)) + std::abs(e(i))) * dt;
      d.ise += 0.5 * (e_prev_(i) * e_prev_(i) + e(i) * e(i)) * dt;
      d.itae += 0.5 * (t0 * std::abs(e_prev_(i)) + tk * std::abs(e(i))) * dt;
    }
    m_.position_iae += 0.5 * (norm_prev_ + norm) * dt;
    position_ise_ += 0.5 * (norm2_prev_ + norm2) * dt;
    // The previous sample's commands, held over [t_k-1, t_k): rectangle rule, in k order.
    m_.effort_abs += effort_abs_pending_ * dt;
    m_.effort_sq += effort_sq_pending_ * dt;
  }
  for (int i = 0; i < 6; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (tk >= 0.9 * t_end_) {
      ss_sum_[j] += e(i);
      ++ss_count_[j];
    }
    past_[j] = std::max(past_[j], -ef(i) * (step_(i) > 0 ? 1.0 : -1.0));
    if (last_outside_[j] == k_ - 1) settle_time_[j] = tk;  // the sample after the last one outside
    if (std::abs(ef(i)) > 0.02 * std::abs(step_(i))) last_outside_[j] = k_;
  }
  effort_abs_pending_ = u.cwiseAbs().sum();
  effort_sq_pending_ = u.squaredNorm();
  m_.max_abs_roll = std::max(m_.max_abs_roll, std::abs(eta(3)));
  m_.max_abs_pitch = std::max(m_.max_abs_pitch, std::abs(eta(4)));
  e_prev_ = e;
  norm_prev_ = norm;
  norm2_prev_ = norm2;
  t_prev_ = tk;
  ++k_;
}

ClosedLoopMetrics MetricStream::Finish(long saturated_samples, double control_period_s) {
  ClosedLoopMetrics m = m_;
  if (k_ == 0) return m;
  for (int i = 0; i < 6; ++i) {
    const auto j = static_cast<std::size_t>(i);
    DofMetrics& d = m.dof[j];
    d.error_2norm = std::sqrt(d.ise);
    d.steady_state_error = ss_count_[j] > 0 ? ss_sum_[j] / static_cast<double>(ss_count_[j]) : e_prev_(i);
    d.has_step = std::abs(step_(i)) > 1e-9;
    if (d.has_step) {
      d.overshoot_pct = 100.0 * past_[j] / std::abs(step_(i));
      d.settling_time_s = last_outside_[j] < 0         ? 0.0
                          : last_outside_[j] == k_ - 1 ? std::numeric_limits<double>::infinity()
                                                       : settle_time_[j];
    }
  }
  m.position_error_2norm = std::sqrt(position_ise_);
  m.position_error_final = e_prev_.head<3>().norm();
  m.time_saturated_s = static_cast<double>(saturated_samples) * control_period_s;
  return m;
}

}  // namespace rovbench
