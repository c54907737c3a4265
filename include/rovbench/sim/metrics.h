// Performance metrics of a closed-loop run (the comparison of Chapter 4's controllers).
#pragma once

#include <array>
#include <string>

#include "rovbench/sim/closed_loop.h"

namespace rovbench {

/// Metrics of one degree of freedom. The integrals use the tracking error e(t) = eta_d(t) - eta(t)
/// (angles wrapped), by the trapezoidal rule over the logged samples; the step-response figures
/// (overshoot, settling) use the error to the reference's final pose, so that a waypoint path is
/// judged by its arrival as a set-point is.
struct DofMetrics {
  double iae = 0.0;                 ///< int |e| dt
  double ise = 0.0;                 ///< int e^2 dt
  double itae = 0.0;                ///< int t |e| dt
  double error_2norm = 0.0;         ///< sqrt(ISE), the L2 norm of the error signal
  bool has_step = false;            ///< the final target differs from the start by more than 1e-9
  double overshoot_pct = 0.0;       ///< travel past the final target, % of the step (has_step only)
  double settling_time_s = 0.0;     ///< last time |eta - final target| > 2 % of the step; +inf if still
                                    ///< outside at the end
  double steady_state_error = 0.0;  ///< mean e over the last 10 % of the run
};

struct ClosedLoopMetrics {
  std::array<DofMetrics, 6> dof;                   ///< x y z phi theta psi
  double position_iae = 0.0;                       ///< int ||e_xyz|| dt [m s]
  double position_error_2norm = 0.0;               ///< sqrt(int ||e_xyz||^2 dt) [m s^0.5]
  double position_error_final = 0.0;               ///< ||e_xyz|| at the end [m]
  double effort_abs = 0.0;                         ///< int sum_j |u_j| dt [V s]
  double effort_sq = 0.0;                          ///< int sum_j u_j^2 dt [V^2 s]
  double time_saturated_s = 0.0;                   ///< time with some command on its limit [s]
  double max_abs_roll = 0.0, max_abs_pitch = 0.0;  ///< [rad]
};

ClosedLoopMetrics ComputeMetrics(const ClosedLoopResult& r, double control_period_s);

/// ComputeMetrics one sample at a time, without a log: the batched closed loop's per-lane metrics
/// (sim/batch_closed_loop.h) and the Monte Carlo study's. The sums run over k in ComputeMetrics's
/// order, each term formed the same way, so the result is the same bit for bit (tests/sim/
/// metrics_test.cc). The final pose of the reference and the last sample's time are needed from the
/// start (the step-response figures refer to them).
class MetricStream {
 public:
  /// target: eta_d at the last sample (6) [m, rad]; t_end: the last sample's time [s].
  MetricStream(const Vec6& target, double t_end) : target_(target), t_end_(t_end) { last_outside_.fill(-1); }
  /// Sample k at time t [s]: the true pose eta (6), the reference pose eta_d (6) and the commands
  /// held over [t, t_next) [V] (n).
  void Add(double t, const Vec6& eta, const Vec6& eta_d, const VecX& command_V);
  /// The metrics after the last sample; saturated_samples counts samples with a command on a limit.
  ClosedLoopMetrics Finish(long saturated_samples, double control_period_s);
  long samples() const { return k_; }

 private:
  Vec6 target_, step_ = Vec6::Zero(), e_prev_ = Vec6::Zero();
  double t_end_, t_prev_ = 0.0, norm_prev_ = 0.0, norm2_prev_ = 0.0, position_ise_ = 0.0;
  double effort_abs_pending_ = 0.0, effort_sq_pending_ = 0.0;
  std::array<double, 6> ss_sum_{}, past_{}, settle_time_{};
  std::array<long, 6> ss_count_{}, last_outside_{};
  long k_ = 0;
  ClosedLoopMetrics m_;
};

}  // namespace rovbench
