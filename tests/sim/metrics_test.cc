// The closed-loop metrics (sim/metrics.h) recomputed independently: on a synthetic log whose
// integrals are known in closed form, and on a real run's log with this file's own code.
#include "rovbench/sim/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "rovbench/control/factory.h"
#include "rovbench/model/vehicle.h"
#include "test_util.h"

namespace rovbench {
namespace {

constexpr double kPi = std::numbers::pi;

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// An angle folded into (-pi, pi] through atan2 (not the library's remainder-based WrapAngle).
double Wrap(double a) {
  const double w = std::atan2(std::sin(a), std::cos(a));
  return w == -kPi ? kPi : w;
}

// The error eta_d - eta of degree of freedom i at sample k, angles wrapped.
double Error(const ClosedLoopResult& r, const Vec6& eta_d, int i, int k) {
  const double e = eta_d(i) - r.states(i, k);
  return i >= 3 ? Wrap(e) : e;
}

// Trapezoidal integral of f(k) over the log's times.
template <typename F>
double Trapz(const ClosedLoopResult& r, F f) {
  double s = 0.0;
  for (int k = 0; k + 1 < r.samples(); ++k) s += (r.t(k + 1) - r.t(k)) * (f(k) + f(k + 1)) / 2.0;
  return s;
}

// The 2 % settling time by its definition: the time of the first sample after the last one whose
// distance to the final target exceeds 2 % of the step; 0 if none does, infinity if the last does.
double SettlingTime(const ClosedLoopResult& r, int i) {
  const Vec6 target = r.reference.col(r.samples() - 1);
  const double step = Error(r, target, i, 0);
  int last_outside = -1;
  for (int k = 0; k < r.samples(); ++k) {
    if (std::abs(Error(r, target, i, k)) > 0.02 * std::abs(step)) last_outside = k;
  }
  if (last_outside < 0) return 0.0;
  if (last_outside == r.samples() - 1) return std::numeric_limits<double>::infinity();
  return r.t(last_outside + 1);
}

// A log made by hand: x approaches x_d = 2 m as 2 - 2 exp(-t/2); psi goes from -3 rad the short way
// (through -pi) to psi_d = 3 rad as -3 - delta (1 - exp(-t)), delta = 2 pi - 6, stored wrapped; one
// thruster commands A sin(w t). Everything else is zero.
constexpr double kT = 20.0, kH = 0.01, kDelta = 2.0 * kPi - 6.0, kA = 80.0, kW = 0.7;

ClosedLoopResult SyntheticLog() {
  const int N = static_cast<int>(std::lround(kT / kH)) + 1;
  ClosedLoopResult r;
  r.t = VecX::LinSpaced(N, 0.0, kT);
  r.states = MatX::Zero(12, N);
  r.reference = MatX::Zero(6, N);
  r.commands = MatX::Zero(6, N);
  for (int k = 0; k < N; ++k) {
    const double t = r.t(k);
    r.states(0, k) = 2.0 - 2.0 * std::exp(-t / 2.0);
    r.states(5, k) = Wrap(-3.0 - kDelta * (1.0 - std::exp(-t)));
    r.reference(0, k) = 2.0;
    r.reference(5, k) = 3.0;
    r.commands(2, k) = kA * std::sin(kW * t);
  }
  r.saturated_samples = 123;
  return r;
}

TEST(Metrics, ASyntheticLogGivesTheClosedFormIntegrals) {
  const ClosedLoopResult r = SyntheticLog();
  // psi crossed -pi: the log jumps from near -pi to near +pi, which the wrapped error must absorb.
  ASSERT_EQ(r.states(5, 0), -3.0);
  ASSERT_GT(r.states(5, r.samples() - 1), 2.99);
  const ClosedLoopMetrics m = ComputeMetrics(r, kH);
  // The trapezoidal rule's error is at most T h^2 / 12 max|f''|: for these exponentials
  // (|f''| <= 1 for 2 exp(-t/2) t and below) about 2e-4, so 5e-4 absolute.
  const double itae_x = 2.0 * (4.0 - 2.0 * (kT + 2.0) * std::exp(-kT / 2.0));  // int t 2 exp(-t/2)
  EXPECT_NEAR(m.dof[0].itae, itae_x, 5e-4);
  EXPECT_NEAR(m.dof[0].iae, 4.0 * (1.0 - std::exp(-kT / 2.0)), 5e-4);
  EXPECT_NEAR(m.dof[0].ise, 4.0 * (1.0 - std::exp(-kT)), 5e-4);  // int 4 exp(-t)
  EXPECT_NEAR(m.dof[0].error_2norm, std::sqrt(m.dof[0].ise), 1e-15);
  // Yaw, wrapped: e = -delta exp(-t), so IAE = delta (1 - exp(-T)); unwrapped it would be ~2 pi T.
  EXPECT_NEAR(m.dof[5].iae, kDelta * (1.0 - std::exp(-kT)), 5e-4);
  EXPECT_NEAR(m.dof[5].itae, kDelta * (1.0 - (kT + 1.0) * std::exp(-kT)), 5e-4);
  EXPECT_TRUE(m.dof[5].has_step);
  EXPECT_NEAR(m.dof[5].overshoot_pct, 0.0, 1e-12);  // monotone approach the short way round
  // Settling: |e_x| = 2 exp(-t/2) leaves the 2 % band (0.04 m) at t* = 2 ln 50 = 7.824 s; the
  // metric is the first sample after the last one outside, so in (t*, t* + h].
  const double t_star = 2.0 * std::log(50.0);
  EXPECT_GT(m.dof[0].settling_time_s, t_star);
  EXPECT_LE(m.dof[0].settling_time_s, t_star + kH + 1e-12);
  // Yaw: delta exp(-t) = 0.02 delta at t = ln 50.
  EXPECT_GT(m.dof[5].settling_time_s, std::log(50.0));
  EXPECT_LE(m.dof[5].settling_time_s, std::log(50.0) + kH + 1e-12);
  // Steady state: the mean of e over the last 10 % (t >= 18 s) against the integral mean of
  // 2 exp(-t/2) over [18, 20], which the sample mean matches to O(h) relative: 1 %.
  const double ss_x = 2.0 * 2.0 * (std::exp(-9.0) - std::exp(-10.0)) / 2.0;
  EXPECT_NEAR(m.dof[0].steady_state_error, ss_x, 0.01 * ss_x);
  // Effort: the commands held over each period (left rectangles) against int A^2 sin^2(w t) =
  // A^2 (T/2 - sin(2 w T) / (4 w)); the rectangle rule errs by at most h/2 times the total variation
  // of u^2 (A^2 per half period, 2 w T / pi half periods): 0.005 * 6400 * 9 = 288 V^2 s.
  const double effort_sq = kA * kA * (kT / 2.0 - std::sin(2.0 * kW * kT) / (4.0 * kW));
  EXPECT_NEAR(m.effort_sq, effort_sq, kH / 2.0 * kA * kA * (2.0 * kW * kT / kPi + 1.0));
  // int |A sin(w t)| over [0, T]: 2 A / w per whole half period (n of them), A / w (1 - cos) of the
  // last part; the same rectangle-rule bound with the total variation of |u| (A per quarter period).
  const double halves = std::floor(kW * kT / kPi);
  const double effort_abs = kA / kW * (2.0 * halves + 1.0 - std::cos(kW * kT - halves * kPi));
  EXPECT_NEAR(m.effort_abs, effort_abs, kH / 2.0 * kA * (2.0 * halves + 2.0));
  EXPECT_DOUBLE_EQ(m.time_saturated_s, 123 * kH);  // the harness's count times the period
  EXPECT_EQ(m.max_abs_roll, 0.0);
  EXPECT_EQ(m.max_abs_pitch, 0.0);
}

TEST(Metrics, ARunsMetricsAreWhatItsLogGives) {
  // PID-P from psi = -3 rad to (2 m, 2 m, psi = 3 rad): the yaw error must be wrapped (the short
  // way is 0.28 rad through -pi), and the 2 m steps saturate the thrusters for a while.
  ClosedLoopScenario sc;
  sc.duration_s = 80.0;
  sc.initial_state(5) = -3.0;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 3.0).finished());
  const auto c = MakeController("pid-p", Bench());
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(Bench(), *c, alloc, sc);
  const ClosedLoopMetrics m = ComputeMetrics(r, sc.control_period_s);
  const int N = r.samples();
  const Vec6 target = r.reference.col(N - 1);
  // The same sums in a different order and form: rounding only, 1e-12 relative.
  constexpr double kRel = 1e-12;
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE(i);
    const double itae =
        Trapz(r, [&](int k) { return r.t(k) * std::abs(Error(r, r.reference.col(k), i, k)); });
    EXPECT_NEAR(m.dof[static_cast<std::size_t>(i)].itae, itae, kRel * itae + 1e-300);
    const double iae = Trapz(r, [&](int k) { return std::abs(Error(r, r.reference.col(k), i, k)); });
    EXPECT_NEAR(m.dof[static_cast<std::size_t>(i)].iae, iae, kRel * iae + 1e-300);
    // Steady-state error: the mean error over the samples at t >= 0.9 T.
    double sum = 0.0;
    int count = 0;
    for (int k = 0; k < N; ++k) {
      if (r.t(k) >= 0.9 * r.t(N - 1)) {
        sum += Error(r, r.reference.col(k), i, k);
        ++count;
      }
    }
    EXPECT_EQ(count, 801);  // 72 s .. 80 s at 100 Hz
    EXPECT_NEAR(m.dof[static_cast<std::size_t>(i)].steady_state_error, sum / count,
                1e-15 + kRel * std::abs(sum / count));
    if (std::abs(Error(r, target, i, 0)) > 1e-9) {
      EXPECT_EQ(m.dof[static_cast<std::size_t>(i)].settling_time_s, SettlingTime(r, i));
    }
  }
  // The steps are settled within the run (so a finite settling time was compared), and yaw went the
  // short way: its IAE is that of a 0.28 rad step, not of the unwrapped 6 rad one.
  for (const int i : {0, 1, 5}) {
    EXPECT_GT(m.dof[static_cast<std::size_t>(i)].settling_time_s, 1.0) << i;
    EXPECT_LT(m.dof[static_cast<std::size_t>(i)].settling_time_s, 70.0) << i;
  }
  const double unwrapped = Trapz(r, [&](int k) { return std::abs(r.reference(5, k) - r.states(5, k)); });
  EXPECT_LT(m.dof[5].iae, 0.1 * unwrapped);
  EXPECT_NEAR(Error(r, target, 5, 0), 6.0 - 2.0 * kPi, 1e-12);
  // Effort: commands held over [t_k, t_k+1), so left rectangles over the first N - 1 samples.
  double effort_sq = 0.0, effort_abs = 0.0;
  for (int k = 0; k + 1 < N; ++k) {
    for (int j = 0; j < r.commands.rows(); ++j) {
      effort_sq += r.commands(j, k) * r.commands(j, k) * (r.t(k + 1) - r.t(k));
      effort_abs += std::abs(r.commands(j, k)) * (r.t(k + 1) - r.t(k));
    }
  }
  EXPECT_NEAR(m.effort_sq, effort_sq, kRel * effort_sq);
  EXPECT_NEAR(m.effort_abs, effort_abs, kRel * effort_abs);
  // Saturated time: the samples with some command on its limit, counted from the log, times Ts.
  int saturated = 0;
  for (int k = 0; k < N; ++k) {
    const VecX u = r.commands.col(k);
    saturated += ((u.array() >= Bench().vehicle.command_max_V.array()) ||
                  (u.array() <= Bench().vehicle.command_min_V.array()))
                         .any()
                     ? 1
                     : 0;
  }
  EXPECT_GT(saturated, 0) << "no saturation: the check would be vacuous";
  EXPECT_EQ(r.saturated_samples, saturated);
  EXPECT_NEAR(m.time_saturated_s, saturated * sc.control_period_s, kRel * m.time_saturated_s);
  // The stream form gives the same numbers bit for bit (sim/metrics.h).
  MetricStream stream(target, r.t(N - 1));
  for (int k = 0; k < N; ++k)
    stream.Add(r.t(k), r.states.col(k).head<6>(), r.reference.col(k), r.commands.col(k));
  const ClosedLoopMetrics s = stream.Finish(r.saturated_samples, sc.control_period_s);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(s.dof[static_cast<std::size_t>(i)].itae, m.dof[static_cast<std::size_t>(i)].itae) << i;
    EXPECT_EQ(s.dof[static_cast<std::size_t>(i)].settling_time_s,
              m.dof[static_cast<std::size_t>(i)].settling_time_s)
        << i;
    EXPECT_EQ(s.dof[static_cast<std::size_t>(i)].steady_state_error,
              m.dof[static_cast<std::size_t>(i)].steady_state_error)
        << i;
  }
  EXPECT_EQ(s.effort_sq, m.effort_sq);
  EXPECT_EQ(s.time_saturated_s, m.time_saturated_s);
}

}  // namespace
}  // namespace rovbench
