// The navigation EKF on the benchmark ROV: its Jacobian, convergence from a wrong start,
// statistical consistency (NEES) with and without a position fix, dead reckoning of x and y, angle
// wrapping, and its errors.
//
// The truth in every test is a closed simulation of the model itself: RK4 of StateDerivative at
// dt / 10 (the filter predicts with one RK4 step per dt, so the two discretisations differ) under a
// known, slowly varying thruster wrench.
#include "rovbench/navigation/ekf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"
#include "rovbench/common/random.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/navigation/sensors.h"

namespace rovbench {
namespace {

constexpr double kDt = 0.01;  // 100 Hz control, the book's sampling rate (Sect. 3.6.4)
constexpr int kTruthSubsteps = 10;

const Model& Benchmark() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// A slowly varying wrench [N, N m]: about 0.3 m/s surge, 0.2 m/s sway, 0.1 m/s heave and a yaw rate
// of ~0.3 rad/s (the heading turns through +-pi, so wrapping is exercised), small roll and pitch.
Vec6 Wrench(double t) {
  Vec6 tau;
  tau << 10.0 * std::sin(0.2 * t), 5.0 * std::cos(0.15 * t), 2.0 + 3.0 * std::sin(0.1 * t),
      0.2 * std::sin(0.3 * t), 0.2 * std::cos(0.25 * t), 0.5 * std::sin(0.05 * t + 1.0);
  return tau;
}

// The truth: RK4 at dt / kTruthSubsteps with the wrench (and any process force w) held over dt.
Vec12 TruthStep(const Vec12& x, const Vec6& tau, double dt) {
  const Model& m = Benchmark();
  const Vec3 c = Vec3::Zero();
  const double h = dt / kTruthSubsteps;
  Vec12 y = x;
  for (int s = 0; s < kTruthSubsteps; ++s) {
    const Vec12 k1 = StateDerivative<double>(m, y, tau, c);
    const Vec12 k2 = StateDerivative<double>(m, Vec12(y + 0.5 * h * k1), tau, c);
    const Vec12 k3 = StateDerivative<double>(m, Vec12(y + 0.5 * h * k2), tau, c);
    const Vec12 k4 = StateDerivative<double>(m, Vec12(y + h * k3), tau, c);
    y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return y;
}

Vec12 StartState() {
  Vec12 x = Vec12::Zero();
  x(2) = 2.0;  // 2 m deep
  x(5) = 3.0;  // heading near the seam
  return x;
}

double Chi2Quantile(double dof, double p) {
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}

// --------------------------------------------------------------------------------------------
// The Jacobian and the discretisation

TEST(NavigationFilter, CentralDifferenceJacobianMatchesAutoDiff) {
  NormalGenerator n(11);
  for (int trial = 0; trial < 200; ++trial) {
    Vec12 x;
    for (int i = 0; i < 12; ++i) x(i) = (i < 3 ? 5.0 : 0.5) * n();
    x(4) = std::clamp(x(4), -1.2, 1.2);  // 1/cos(theta) below 3: near 90 deg the derivatives explode
    Vec6 tau;
    for (int i = 0; i < 6; ++i) tau(i) = 10.0 * n();
    const Vec3 current(0.2 * n(), 0.2 * n(), 0.0);
    const Mat12 ad = StateJacobian(Benchmark(), x, tau, current, JacobianMethod::kAutoDiff);
    const Mat12 fd = StateJacobian(Benchmark(), x, tau, current, JacobianMethod::kCentralDifference);
    // Central differences at h = eps^(1/3) err by ~eps^(2/3) ~ 4e-11 relative; the measured worst
    // is 3e-9 absolute on entries up to ~50. 1e-8 (1 + |A|) leaves a factor 3 and covers the kink
    // of |u| u (C1, not C2) when a velocity lies within h of zero.
    const Mat12 bound = 1e-8 * (Mat12::Ones() + ad.cwiseAbs());
    EXPECT_TRUE(((ad - fd).cwiseAbs().array() <= bound.array()).all()) << "trial " << trial;
  }
}

TEST(NavigationFilter, AutoDiffAndCentralDifferenceFiltersAgree) {
  NavigationSensors sensors = NavigationSensors::Book();
  SensorSampler sampler(sensors, kDt, 2);
  NavigationFilterOptions options;
  NavigationFilter fd(Benchmark(), options, sensors);
  options.jacobian = JacobianMethod::kAutoDiff;
  NavigationFilter ad(Benchmark(), options, sensors);
  Vec12 truth = StartState();
  fd.Reset(truth);
  ad.Reset(truth);
  Measurements m;
  for (long k = 0; k < 500; ++k) {
    sampler.Sample(k, truth, &m);
    fd.Update(m);
    ad.Update(m);
    fd.Predict(kDt, Wrench(k * kDt));
    ad.Predict(kDt, Wrench(k * kDt));
    truth = TruthStep(truth, Wrench(k * kDt), kDt);
  }
  // The state prediction is the same RK4; only F differs, by ~1e-10 relative per step, and the
  // filter is stable, so the estimates stay within 1e-9 of each other and P within 1e-8 relative.
  EXPECT_LT((fd.state() - ad.state()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((fd.covariance() - ad.covariance()).cwiseAbs().maxCoeff(),
            1e-8 * fd.covariance().cwiseAbs().maxCoeff());
}

// --------------------------------------------------------------------------------------------
// Convergence with noise-free sensors

struct ConvergenceRun {
  Vec12 worst_after = Vec12::Zero();  ///< largest |error| per state from `after_s` on
  double converged_at_s = -1.0;       ///< last time any state was at or above the tolerance (-1: never)
};

// The truth driven by Wrench only; noise-free readings (the fix included); the filter's belief about
// the noise is `believed`; the start is off by `offset` with P0 = diag(offset^2).
ConvergenceRun RunConvergence(const NavigationSensors& believed, double tol, double after_s,
                              double duration_s) {
  NavigationSensors sensors = NavigationSensors::NoiseFree();
  sensors.position_fix.enabled = true;
  Vec12 offset;
  offset << 1.0, -1.0, 1.0, 0.2, -0.2, 0.2, 0.1, -0.1, 0.1, 0.05, -0.05, 0.05;
  NavigationFilterOptions options;
  options.initial_std = offset.cwiseAbs();  // consistent: the error is one sigma in every state
  NavigationFilter filter(Benchmark(), options, believed);
  SensorSampler sampler(sensors, kDt, 5);
  Vec12 truth = StartState();
  filter.Reset(truth + offset);
  Measurements m;
  ConvergenceRun run;
  const long steps = std::lround(duration_s / kDt);
  for (long k = 0; k <= steps; ++k) {
    sampler.Sample(k, truth, &m);
    filter.Update(m);
    const Vec12 err = NavigationError(truth, filter.state()).cwiseAbs();
    if (k * kDt >= after_s) run.worst_after = run.worst_after.cwiseMax(err);
    if (err.maxCoeff() >= tol) run.converged_at_s = k * kDt;
    const Vec6 tau = Wrench(k * kDt);
    filter.Predict(kDt, tau);
    truth = TruthStep(truth, tau, kDt);
  }
  return run;
}

TEST(NavigationFilter, ConvergesAtTheFirstSampleWhenItTrustsNoiseFreeSensors) {
  // The filter is told the sensors are noise-free (R at the 1e-4 floor) and every state is measured
  // at k = 0, so one update takes the error from 1 m / 0.2 rad / 0.1 m/s to ~(1e-4)^2 / P0 of it;
  // then the exact model keeps it there (the only mismatch is RK4 at dt against dt / 10).
  NavigationSensors believed = NavigationSensors::NoiseFree();
  believed.position_fix.enabled = true;
  const ConvergenceRun run = RunConvergence(believed, 1e-6, 0.0, 10.0);
  // 1e-6 in every state from t = 0 on: measured worst 2e-7 (right after the first update).
  EXPECT_LT(run.worst_after.maxCoeff(), 1e-6);
  EXPECT_LT(run.converged_at_s, 0.0);  // never at or above the tolerance
}

TEST(NavigationFilter, ConvergesWithinFifteenSecondsWhenItAssumesTheBookNoise) {
  // The filter assumes the Book noise (fix 0.1 m) while the readings are exact: it averages the
  // 1 Hz fixes, so x and y converge like 1 / (number of fixes); every other state is measured at
  // 5-100 Hz by a sensor whose assumed noise is far below the initial error.
  NavigationSensors believed = NavigationSensors::Book();
  believed.position_fix.enabled = true;
  // Tolerance 1e-3 [m, rad, m/s, rad/s] in every state: 1000x below the initial position error,
  // 100x below the assumed fix noise. Measured: x, y get there at 9.0 s, the other states within
  // the first sample; 15 s leaves a margin of 6 fixes.
  const ConvergenceRun run = RunConvergence(believed, 1e-3, 15.0, 60.0);
  EXPECT_LT(run.worst_after.maxCoeff(), 1e-3);
  EXPECT_LT(run.converged_at_s, 15.0);
  // The states the fast sensors measure converge at once: below 1e-4 from 1 s on (measured 1.4e-5
  // in z and 1.0e-5 in w, where the fixes' x, y corrections leak in through the correlations; the
  // attitude and rates below 1e-6).
  const ConvergenceRun fast = RunConvergence(believed, 1e-3, 1.0, 5.0);
  EXPECT_LT(fast.worst_after.tail<10>().maxCoeff(), 1e-4) << fast.worst_after.transpose();
  RecordProperty("converged_at_s", std::to_string(run.converged_at_s));
}

// --------------------------------------------------------------------------------------------
// Consistency

struct NeesStudy {
  double final_anees = 0.0;  ///< mean over runs of the NEES at the last step
  double grand_mean = 0.0;   ///< mean over runs and steps
  double inside = 0.0;       ///< fraction of (run, step) NEES in the per-step 95 % chi2(12) interval
  double pxx_first = 0.0, pxx_last = 0.0;  ///< mean over runs of P(0,0) at the first and last step
};

// `runs` independent runs: the truth from StartState driven by Wrench plus the filter's own process
// noise model (per control period a held force w ~ N(0, Qc / dt), Qc the filter's intensity), the
// sensors Book() (no bias), the initial estimate drawn from N(truth, P0). Every seed fixed.
NeesStudy RunNees(bool position_fix, int runs, double duration_s) {
  NavigationSensors sensors = NavigationSensors::Book();
  sensors.position_fix.enabled = position_fix;
  const NavigationFilterOptions options;
  const double lo = Chi2Quantile(12.0, 0.025), hi = Chi2Quantile(12.0, 0.975);
  const long steps = std::lround(duration_s / kDt);
  NeesStudy study;
  long inside = 0;
  for (int run = 0; run < runs; ++run) {
    NormalGenerator draw(1000 + run);
    SensorSampler sampler(sensors, kDt, 5000 + run);
    NavigationFilter filter(Benchmark(), options, sensors);
    Vec12 truth = StartState();
    Vec12 start;
    for (int i = 0; i < 12; ++i) start(i) = truth(i) + options.initial_std(i) * draw();
    filter.Reset(start);
    Measurements m;
    for (long k = 0; k <= steps; ++k) {
      sampler.Sample(k, truth, &m);
      filter.Update(m);
      const double nees = filter.Nees(truth);
      study.grand_mean += nees;
      inside += (nees >= lo && nees <= hi);
      if (k == 0) study.pxx_first += filter.covariance()(0, 0) / runs;
      if (k == steps) {
        study.final_anees += nees / runs;
        study.pxx_last += filter.covariance()(0, 0) / runs;
      }
      const Vec6 tau = Wrench(k * kDt);
      filter.Predict(kDt, tau);
      Vec6 w;
      for (int i = 0; i < 6; ++i) w(i) = std::sqrt(options.force_noise_intensity(i) / kDt) * draw();
      truth = TruthStep(truth, tau + w, kDt);
    }
  }
  const double samples = static_cast<double>(runs) * static_cast<double>(steps + 1);
  study.grand_mean /= samples;
  study.inside = static_cast<double>(inside) / samples;
  return study;
}

// What is asserted (Bar-Shalom 2001 Sect. 5.4), with N = 40 runs of 20 s (2001 steps each):
//  1. the NEES at the last step averaged over the N runs lies in the two-sided 95 % interval of
//     chi2(12 N) / N: the runs are independent, so N times that average is chi2(12 N);
//  2. the NEES averaged over runs and steps lies in the same interval. The steps of one run are
//     correlated (a position error persists), so chi2(12 N K) / (N K) would be far too narrow; but a
//     time average of chi2(12) variables has at most their variance (24), so the average over N
//     independent runs has at most the variance of chi2(12 N) / N, and that interval is the right,
//     slightly conservative, one;
//  3. at least 90 % of all (run, step) NEES values lie in the per-step 95 % interval of chi2(12)
//     (95 % expected; 90 % allows for the correlation of the steps).
void ExpectConsistent(const NeesStudy& s, int runs) {
  const double lo = Chi2Quantile(12.0 * runs, 0.025) / runs, hi = Chi2Quantile(12.0 * runs, 0.975) / runs;
  EXPECT_GE(s.final_anees, lo);
  EXPECT_LE(s.final_anees, hi);
  EXPECT_GE(s.grand_mean, lo);
  EXPECT_LE(s.grand_mean, hi);
  EXPECT_GE(s.inside, 0.90);
}

constexpr int kNeesRuns = 40;
constexpr double kNeesDuration = 20.0;

TEST(NavigationFilter, IsConsistentWithAPositionFix) {
  const NeesStudy s = RunNees(true, kNeesRuns, kNeesDuration);
  ExpectConsistent(s, kNeesRuns);
  // With the fix, P(0,0) settles below the variance of one 0.1 m fix.
  EXPECT_LT(s.pxx_last, 0.01);
  RecordProperty("final_anees", std::to_string(s.final_anees));
  RecordProperty("grand_mean", std::to_string(s.grand_mean));
  RecordProperty("inside", std::to_string(s.inside));
}

TEST(NavigationFilter, IsConsistentWithoutAPositionFixWhileXAndYDrift) {
  const NeesStudy s = RunNees(false, kNeesRuns, kNeesDuration);
  ExpectConsistent(s, kNeesRuns);
  // Dead reckoning: x is never measured, so its variance stays near P0 (1 m^2) and grows.
  EXPECT_GT(s.pxx_last, s.pxx_first);
  EXPECT_GE(s.pxx_first, 0.9);
  RecordProperty("final_anees", std::to_string(s.final_anees));
  RecordProperty("grand_mean", std::to_string(s.grand_mean));
  RecordProperty("inside", std::to_string(s.inside));
}

// --------------------------------------------------------------------------------------------
// Observability without the position fix

TEST(NavigationFilter, DeadReckonsXAndYWhileTheOtherStatesStayBounded) {
  NavigationSensors sensors = NavigationSensors::Book();  // no position fix
  NavigationFilterOptions options;
  options.initial_std.head<3>().setConstant(0.01);  // a known start (say a surface fix), so growth shows
  NavigationFilter filter(Benchmark(), options, sensors);
  SensorSampler sampler(sensors, kDt, 9);
  NormalGenerator draw(3);
  Vec12 truth = StartState();
  filter.Reset(truth);
  Measurements m;
  Vec12 max_early = Vec12::Zero(), max_late = Vec12::Zero();  // largest std in [1, 30) s and [30, 60] s
  double p_prev[2] = {0.0, 0.0}, p_at_30[2] = {0.0, 0.0};
  for (long k = 0; k <= 6000; ++k) {
    sampler.Sample(k, truth, &m);
    filter.Update(m);
    const Mat12& P = filter.covariance();
    // The posterior variance of a directly measured state is at most the sensor's variance:
    // (P^-1 + R^-1)^-1 <= R on the measured block. 1e-12 relative for rounding.
    for (int i = 0; i < kNavigationInstrumentCount; ++i) {
      const auto which = static_cast<NavigationInstrument>(i);
      if (!m.Has(which)) continue;
      for (int c = 0; c < kNavigationInstrumentSize[i]; ++c) {
        const int s = kNavigationInstrumentStates[i][c];
        const double r = std::pow(sensors.NoiseStd(which)(c), 2);
        EXPECT_LE(P(s, s), r * (1.0 + 1e-12)) << kStateNames[s] << " at k = " << k;
      }
    }
    const Vec12 sd = P.diagonal().cwiseSqrt();
    if (k >= 100 && k < 3000) max_early = max_early.cwiseMax(sd);
    if (k >= 3000) max_late = max_late.cwiseMax(sd);
    // x and y: a DVL update may lower P(0,0) slightly through its correlation with u, v and psi, so
    // the growth is checked from one DVL reading to the next (every 0.2 s), where it is strict.
    if (k % 20 == 0) {
      for (int i = 0; i < 2; ++i) {
        if (k > 0) {
          EXPECT_GT(P(i, i), p_prev[i]) << kStateNames[i] << " at k = " << k;
        }
        p_prev[i] = P(i, i);
        if (k == 3000) p_at_30[i] = P(i, i);
      }
    }
    const Vec6 tau = Wrench(k * kDt);
    const double before[2] = {P(0, 0), P(1, 1)};
    filter.Predict(kDt, tau);
    EXPECT_GE(filter.covariance()(0, 0), before[0]);  // a prediction never shrinks them
    EXPECT_GE(filter.covariance()(1, 1), before[1]);
    Vec6 w;
    for (int i = 0; i < 6; ++i) w(i) = std::sqrt(options.force_noise_intensity(i) / kDt) * draw();
    truth = TruthStep(truth, tau + w, kDt);
  }
  // Random-walk growth: the variance grows about linearly in time; measured P(60 s) / P(30 s) = 1.6.
  for (int i = 0; i < 2; ++i) EXPECT_GT(filter.covariance()(i, i), 1.3 * p_at_30[i]) << kStateNames[i];
  // z, attitude and nu are bounded: the second half's largest std is no larger than the first
  // half's (stationary; 1 % for the remaining settling of the coupled states).
  for (int i = 2; i < 12; ++i) EXPECT_LE(max_late(i), 1.01 * max_early(i)) << kStateNames[i];
}

// --------------------------------------------------------------------------------------------
// Angles

TEST(NavigationFilter, HeadingInnovationIsWrappedAndTheEstimateStaysContinuous) {
  constexpr double kPi = std::numbers::pi;
  NavigationFilter filter(Benchmark(), NavigationFilterOptions(), NavigationSensors::Book());
  Vec12 x0 = Vec12::Zero();
  x0(5) = 3.1;  // the estimate just below +pi
  filter.Reset(x0);
  Measurements m;
  m.has_attitude = true;
  m.attitude << 0.0, 0.0, WrapAngle(3.2);  // the sensor reports 3.2 rad as 3.2 - 2 pi = -3.083
  filter.Update(m);
  // P0 = 0.2^2 against R = 0.003^2 (P0 diagonal: psi alone): the estimate moves almost all the way
  // to 3.2, across the seam, not 6.2 rad backwards. 1e-12 for the rounding of 2 pi.
  const double gain = 0.04 / (0.04 + 0.003 * 0.003);
  EXPECT_NEAR(filter.state()(5), 3.1 + gain * 0.1, 1e-12);
  EXPECT_GT(filter.state()(5), kPi);  // not wrapped: continuous, like the plant's psi
  const Vec12 truth = Vec12::Unit(5) * (3.2 - 2.0 * kPi);
  EXPECT_NEAR(NavigationError(truth, filter.state())(5), 0.1 * (1.0 - gain), 1e-12);
}

// --------------------------------------------------------------------------------------------
// Errors

std::string OptionsMessage(const NavigationFilterOptions& o) {
  try {
    ValidateNavigationFilterOptions(o, "navigation.filter");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(NavigationFilter, BadOptionsNameTheirKey) {
  NavigationFilterOptions o;
  EXPECT_EQ(OptionsMessage(o), "");
  o.initial_std(3) = 0.0;
  EXPECT_EQ(OptionsMessage(o),
            "navigation.filter.initial_std[3]: must be positive and finite, got 0 [rad] (state phi)");
  o = NavigationFilterOptions();
  o.force_noise_intensity(5) = -1.0;
  EXPECT_EQ(OptionsMessage(o),
            "navigation.filter.force_noise_intensity[5]: must be non-negative and finite, got -1 [N^2 m^2 s] "
            "(yaw)");
  o = NavigationFilterOptions();
  o.prediction_substeps = 0;
  EXPECT_NE(OptionsMessage(o).find("navigation.filter.prediction_substeps: must be an integer in [1, 1000]"),
            std::string::npos);
  o = NavigationFilterOptions();
  o.measurement_std_floor = 0.0;
  EXPECT_NE(OptionsMessage(o).find("navigation.filter.measurement_std_floor"), std::string::npos);
  o = NavigationFilterOptions();
  o.current_ned(1) = std::nan("");
  EXPECT_NE(OptionsMessage(o).find("navigation.filter.current_ned"), std::string::npos);
  NavigationSensors s = NavigationSensors::Book();
  s.dvl.noise_std(2) = -1.0;
  try {
    NavigationFilter f(Benchmark(), NavigationFilterOptions(), s, "nav");
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "nav.sensors.dvl.noise_std[2]: must be non-negative and finite, got -1");
  }
}

TEST(NavigationFilter, ANonFiniteInputOrStateIsARunErrorNamingTheTime) {
  NavigationFilter filter(Benchmark(), NavigationFilterOptions(), NavigationSensors::Book());
  filter.Reset(StartState());
  for (int k = 0; k < 5; ++k) filter.Predict(kDt, Vec6::Zero());
  Vec6 bad = Vec6::Zero();
  bad(2) = std::nan("");
  try {
    filter.Predict(kDt, bad);
    ADD_FAILURE() << "no throw";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("t = 0.05 s"), std::string::npos) << e.what();
  }
  Measurements m;
  m.has_dvl = true;
  m.dvl(1) = std::numeric_limits<double>::infinity();
  try {
    filter.Update(m);
    ADD_FAILURE() << "no throw";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite dvl reading at t = 0.05 s"), std::string::npos)
        << e.what();
  }
  // An estimate at theta = 90 deg stops the filter, as the plant stops there.
  Vec12 tipped = StartState();
  tipped(4) = std::numbers::pi / 2.0;
  filter.Reset(tipped);
  EXPECT_THROW(filter.Predict(kDt, Vec6::Zero()), RunError);
  EXPECT_THROW(filter.Predict(0.0, Vec6::Zero()), std::invalid_argument);
  Vec12 nan_start = StartState();
  nan_start(0) = std::nan("");
  EXPECT_THROW(filter.Reset(nan_start), InputError);
  EXPECT_THROW(filter.Reset(StartState(), -Mat12::Identity()), InputError);
}

}  // namespace
}  // namespace rovbench
