#include "rovbench/identification/experiments.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "rovbench/common/errors.h"
#include "rovbench/model/vehicle.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Benchmark() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// Heave with T3 = T4 only: (m - Z_wdot) w_dot = Z - 5.682 w - 273.8 |w| w.
constexpr double kHeaveMass = 75.0 + 126.144;
constexpr double kZw = 5.682, kZww = 273.8;
// Yaw: N = 6.079 |r| r at steady state (no linear yaw damping in Table 3.11).
constexpr double kNrr = 6.079;

double SteadyHeave(double force) { return (-kZw + std::sqrt(kZw * kZw + 4.0 * kZww * force)) / (2.0 * kZww); }

// The heave step from rest in closed form: M w' = F - a w - b w^2 is a Riccati equation with
// constant coefficients. With the roots w1 > 0 > w2 of b w^2 + a w - F, c = w1 / w2 < 0 and
// k = b (w1 - w2) / M, separation of variables gives w(t) = w1 (1 - E) / (1 - c E), E = exp(-k t),
// and integrating (1 - E) / (1 - c E) = 1/c + (1 - 1/c) / (1 - c E) once more the depth
// z(t) = w1 [t / c + (1 - 1/c) (ln(exp(k t) - c) - ln(1 - c)) / k].
struct HeaveClosedForm {
  double w1, w2, c, k;
  explicit HeaveClosedForm(double force)
      : w1(SteadyHeave(force)),
        w2((-kZw - std::sqrt(kZw * kZw + 4.0 * kZww * force)) / (2.0 * kZww)),
        c(w1 / w2),
        k(kZww * (w1 - w2) / kHeaveMass) {}
  double W(double t) const {
    const double E = std::exp(-k * t);
    return w1 * (1.0 - E) / (1.0 - c * E);
  }
  double Z(double t) const {
    return w1 * (t / c + (1.0 - 1.0 / c) * (std::log(std::exp(k * t) - c) - std::log(1.0 - c)) / k);
  }
  // The time at which z reaches `depth` (z increases monotonically): bisection to 1e-13 s.
  double TimeAtDepth(double depth) const {
    double lo = 0.0, hi = 1.0;
    while (Z(hi) < depth) hi *= 2.0;
    while (hi - lo > 1e-13) {
      const double mid = 0.5 * (lo + hi);
      (Z(mid) < depth ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

using test::ErrorOf;

// Mean and ripple (max - min) of row `i` of the states over the last `n` samples.
std::pair<double, double> Tail(const SimulationResult& r, int i, int n) {
  const auto row = r.states.row(i).tail(n);
  return {row.mean(), row.maxCoeff() - row.minCoeff()};
}

TEST(CommandPattern, BenchmarkUsesTheBookThrusters) {
  const Model& m = Benchmark();
  VecX heave(6), yaw(6);
  heave << 0, 0, 1, 1, 0, 0;
  yaw << -1, 1, 0, 0, -1, 1;
  EXPECT_EQ(CommandPattern(m, 2), heave);
  EXPECT_EQ(CommandPattern(m, 5), yaw);
  // Eq. 3.8: T1, T2, T5, T6 at +-1 V give N = 2 (0.3945 + 0.6605) sin 45 deg and no X, Y, Z, M; the
  // roll moment 2 * 0.155 cos 45 deg is what the book's choice leaves.
  const Vec6 w = m.thrust_map * yaw;
  const double s45 = std::sqrt(0.5);
  Vec6 expected;
  expected << 0, 0, 0, -0.31 * s45, 0, 2.11 * s45;
  EXPECT_TRUE(test::Near(w, expected, 1e-12));
}

TEST(CommandPattern, OtherVehiclesGetTheMinimumNormCommand) {
  Vehicle v = BenchmarkVehicle();
  FourThrusterGeometry g{0.3, 0.5, 0.2, 0.25, 0.05};
  v.thruster_matrix = FourThrusterConfiguration(g);
  v.command_min_V = VecX::Constant(4, -100.0);
  v.command_max_V = VecX::Constant(4, 100.0);
  const Model m = MakeModel(v);
  for (const int dof : {2, 5}) {
    const VecX u = CommandPattern(m, dof);
    EXPECT_DOUBLE_EQ(u.cwiseAbs().maxCoeff(), 1.0);
    const Vec6 w = m.thrust_map * u;
    EXPECT_GT(w(dof), 0.0);
    Vec6 off = w;
    off(dof) = 0.0;
    EXPECT_LT(off.norm(), 1e-9 * w(dof)) << dof;
  }
  // Surge-only thrusters cannot yaw.
  v.thruster_matrix = Mat6X::Zero(6, 4);
  v.thruster_matrix.row(0).setOnes();
  const Model surge_only = MakeModel(v);
  EXPECT_NE(ErrorOf([&] { CommandPattern(surge_only, 5); }).find("cannot produce a pure yaw moment"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { CommandPattern(m, 0); }).find("dof 0"), std::string::npos);
}

TEST(Sensors, NoiseFreeChannelsAreTheTrueStates) {
  const Model& m = Benchmark();
  std::mt19937_64 rng(7);
  YawSineOptions o;
  o.duration_s = 12.0;
  const Experiment e = YawSine(m, o, ExperimentSetup{}, rng);
  const IdentificationData& d = e.data;
  ASSERT_EQ(d.samples(), 1201);
  ASSERT_EQ(d.channel_count(), 16);
  EXPECT_EQ(d.t, e.truth.t);
  EXPECT_EQ(d.commands, e.truth.commands);
  const std::vector<std::pair<std::string, int>> direct = {
      {"u", 6}, {"v", 7}, {"w", 8}, {"p", 9}, {"q", 10}, {"r", 11}, {"phi", 3}, {"theta", 4}, {"z", 2}};
  for (const auto& [name, state] : direct) {
    EXPECT_EQ(d.Channel(name), e.truth.states.row(state).transpose()) << name;
  }
  // psi is reported in (-pi, pi].
  const VecX psi = d.Channel("psi");
  for (int k = 0; k < d.samples(); ++k) {
    ASSERT_GT(psi(k), -std::numbers::pi);
    ASSERT_LE(psi(k), std::numbers::pi);
    ASSERT_NEAR(std::remainder(psi(k) - e.truth.states(5, k), 2.0 * std::numbers::pi), 0.0, 1e-12) << k;
  }

  // The IMU accelerations are nu_dot of the model at the sampled state and command.
  const std::vector<std::string> accel = {"ax", "ay", "az", "pdot", "qdot", "rdot"};
  VecX sat;
  for (int k = 0; k < d.samples(); ++k) {
    const Vec12 x = e.truth.states.col(k);
    const Vec6 tau = ThrusterWrench(m, e.truth.commands.col(k), &sat);
    const Vec6 nu_dot = StateDerivative<double>(m, x, tau, Vec3::Zero()).tail<6>();
    for (int i = 0; i < 6; ++i) ASSERT_NEAR(d.values(9 + i, k), nu_dot(i), 1e-9) << accel[i] << " " << k;
  }
  // ... and agree with a central difference of the true velocities to its O(h^2) error,
  // h^2 / 6 max|nu'''|: 1.3e-5 rad/s^2 in yaw and 9e-6 rad/s^2 in roll on this run.
  const double h = 0.01;
  double err_r = 0.0, err_p = 0.0;
  for (int k = 1; k + 1 < d.samples(); ++k) {
    const double fd_r = (e.truth.states(11, k + 1) - e.truth.states(11, k - 1)) / (2 * h);
    const double fd_p = (e.truth.states(9, k + 1) - e.truth.states(9, k - 1)) / (2 * h);
    err_r = std::max(err_r, std::abs(fd_r - d.Channel("rdot")(k)));
    err_p = std::max(err_p, std::abs(fd_p - d.Channel("pdot")(k)));
  }
  EXPECT_LT(err_r, 3e-5) << err_r;
  EXPECT_LT(err_p, 3e-5) << err_p;
  EXPECT_GT(d.Channel("rdot").cwiseAbs().maxCoeff(), 0.4);
}

TEST(Sensors, HeadingIsWrapped) {
  std::mt19937_64 rng(7);
  YawConstantOptions o;
  o.commands_V = {2.7};
  o.duration_s = 12.0;
  const Experiment e = YawConstant(Benchmark(), o, ExperimentSetup{}, rng).front();
  EXPECT_GT(e.truth.states.row(5).maxCoeff(), 2.0 * std::numbers::pi);
  const VecX psi = e.data.Channel("psi");
  EXPECT_LE(psi.maxCoeff(), std::numbers::pi);
  EXPECT_GT(psi.minCoeff(), -std::numbers::pi);
  for (int k = 0; k < e.data.samples(); ++k) {
    ASSERT_NEAR(std::remainder(psi(k) - e.truth.states(5, k), 2.0 * std::numbers::pi), 0.0, 1e-12) << k;
  }
}

TEST(Sensors, SeededNoiseHasTheStatedBiasAndDeviation) {
  const Model& m = Benchmark();
  std::mt19937_64 rng(20201234);
  ExperimentSetup setup;
  setup.sensors = NoisyBookSensors();
  FreeDecayOptions o;
  o.duration_s = 60.0;
  const Experiment e = FreeDecay(m, o, setup, rng);
  ExperimentSetup clean;
  std::mt19937_64 rng2(1);
  const Experiment truth = FreeDecay(m, o, clean, rng2);
  const int n = e.data.samples();
  ASSERT_EQ(n, 6001);
  for (int i = 0; i < e.data.channel_count(); ++i) {
    const SensorChannel& c = setup.sensors.channels[static_cast<std::size_t>(i)];
    SCOPED_TRACE(c.name);
    ASSERT_GT(c.noise_std, 0.0);
    VecX err(n);
    for (int k = 0; k < n; ++k) {
      err(k) = e.data.values(i, k) - truth.data.values(i, k);
      if (c.wrap_angle) err(k) = std::remainder(err(k), 2.0 * std::numbers::pi);
    }
    const double mean = err.mean();
    const double sd = std::sqrt((err.array() - mean).square().sum() / (n - 1));
    EXPECT_NEAR(mean, c.bias, 4.0 * c.noise_std / std::sqrt(n));
    EXPECT_NEAR(sd, c.noise_std, 0.05 * c.noise_std);
  }
}

TEST(Sensors, StandardNormalIsStandard) {
  std::mt19937_64 rng(3);
  constexpr int kN = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int k = 0; k < kN; ++k) {
    const double x = StandardNormal(rng);
    sum += x, sum2 += x * x, sum4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / kN, 0.0, 4.0 / std::sqrt(kN));
  EXPECT_NEAR(sum2 / kN, 1.0, 0.02);
  EXPECT_NEAR(sum4 / kN, 3.0, 0.1);  // Gaussian kurtosis
}

TEST(Sensors, SameSeedSameDataOtherSeedOtherData) {
  const Model& m = Benchmark();
  ExperimentSetup setup;
  setup.sensors = NoisyBookSensors();
  HeaveStepOptions o;
  auto run = [&](std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    return HeaveStep(m, o, setup, rng).data;
  };
  const IdentificationData a = run(42), b = run(42), c = run(43);
  EXPECT_EQ(a.values, b.values);  // bit for bit
  EXPECT_EQ(a.t, c.t);
  EXPECT_EQ(a.commands, c.commands);
  EXPECT_NE(a.values, c.values);
  for (int i = 0; i < a.channel_count(); ++i) EXPECT_NE(a.values.row(i), c.values.row(i)) << a.channels[i];
}

TEST(Sensors, MeasureRejectsARunOffTheGrid) {
  const Model& m = Benchmark();
  Scenario sc;
  sc.duration_s = 1.0;
  sc.sample_time_s = 0.1;
  sc.inputs = InputSchedule::Constant(VecX::Zero(6));
  const SimulationResult r = Simulate(m, sc);
  std::mt19937_64 rng(1);
  EXPECT_NE(
      ErrorOf([&] { Measure(m, sc, r, BookSensors(), rng, "coarse"); }).find("off the sensors' 0.01 s grid"),
      std::string::npos);
  SensorSuite bad = BookSensors();
  bad.channels[2].unit = "ft_s";
  EXPECT_NE(ErrorOf([&] { ValidateSensorSuite(bad, "suite"); }).find("unknown unit 'ft_s'"),
            std::string::npos);
  bad = BookSensors();
  bad.channels[0].noise_std = -1.0;
  EXPECT_THROW(ValidateSensorSuite(bad, "suite"), InputError);
}

TEST(HeaveStep, ReachesOneMetreNearTheSteadyHeaveVelocity) {
  const Model& m = Benchmark();
  std::mt19937_64 rng(1);
  const Experiment e = HeaveStep(m, HeaveStepOptions{}, ExperimentSetup{}, rng);
  const int n = e.truth.samples();
  // T3 = T4 = 5 V give 10 N (f_T = 1 N/V).
  EXPECT_EQ(e.truth.commands(2, 0), 5.0);
  EXPECT_EQ(e.truth.commands(3, 0), 5.0);
  EXPECT_EQ(e.truth.commands.row(0).cwiseAbs().maxCoeff(), 0.0);
  // The run stops at the first sample of the 0.01 s grid at or below 1 m. The decoupled heave
  // equation above, in closed form, reaches 1 m at t* = 8.06923 s, so at the sample 8.07 s. The full
  // model adds the pitch the T3/T4 moment starts (theta <= 2.4 mrad, u <= 4.4e-4 m/s by 8 s), so
  // z_dot = w cos(theta) - u sin(theta) departs from w by < 2e-6 m/s: under 2e-5 m of depth, 1e-4 s
  // of time; t* is 7.7e-4 s from the nearest grid point (asserted above 1e-4 s).
  const HeaveClosedForm heave(10.0);
  const double t_star = heave.TimeAtDepth(1.0);
  const double t_stop = std::ceil(t_star / 0.01) * 0.01;
  ASSERT_GT(std::min(t_star - std::floor(t_star / 0.01) * 0.01, t_stop - t_star), 1e-4);
  EXPECT_GE(e.truth.states(2, n - 1), 1.0);
  EXPECT_LT(e.truth.states(2, n - 2), 1.0);
  EXPECT_NEAR(e.truth.t(n - 1), t_stop, 1e-9);
  EXPECT_NEAR(t_stop, 8.07, 1e-9);  // the figure docs/identification.md quotes
  EXPECT_EQ(e.scenario.duration_s, e.truth.t(n - 1));
  EXPECT_EQ(e.data.samples(), n);
  // Still accelerating slightly at 1 m: w(8.07 s) of the closed form (0.175958 m/s), 97 % of the
  // steady w1 = (-a + sqrt(a^2 + 4 b F)) / (2 b). The run's solver (rtol 1e-9) and the pitch
  // coupling leave it 6e-9 m/s from the closed form (measured); 1e-7 asserted.
  const double w_ss = SteadyHeave(10.0);
  EXPECT_NEAR(kZw * w_ss + kZww * w_ss * w_ss, 10.0, 1e-12);  // the root solves F = a w + b w^2
  EXPECT_NEAR(e.truth.states(8, n - 1), heave.W(t_stop), 1e-7);
  EXPECT_NEAR(heave.W(t_stop) / w_ss, 0.97, 0.005);
  EXPECT_EQ(e.data.Channel("w")(n - 1), e.truth.states(8, n - 1));

  // Run on: w settles where 10 N = 5.682 w + 273.8 w^2 (docs/model.md: w = 0.1109 m/s at 4 N). The
  // residual ripple (< 1e-6) is the undamped pitch oscillation the T3/T4 pitch moment starts.
  HeaveStepOptions o;
  o.stop_depth_m = std::numeric_limits<double>::infinity();
  o.duration_s = 30.0;
  const Experiment full = HeaveStep(m, o, ExperimentSetup{}, rng);
  EXPECT_EQ(full.truth.samples(), 3001);
  const auto [w_end, ripple] = Tail(full.truth, 8, 500);
  EXPECT_NEAR(w_end, w_ss, 2e-6);
  EXPECT_LT(ripple, 2e-6);
  EXPECT_NEAR(kZw * w_end + kZww * w_end * w_end, 10.0, 1e-3);

  // 4 N: the steady root of 4 = a w + b w^2, which docs/model.md quotes as 0.1109 m/s.
  o.total_force_N = 4.0;
  const Experiment four = HeaveStep(m, o, ExperimentSetup{}, rng);
  EXPECT_EQ(four.truth.commands(2, 0), 2.0);
  // At 4 N the approach is slower (k = 0.33 /s): at 25-30 s w is still 2e-5 below the root, so the
  // tail is compared with the closed form on the same samples, to the 2e-6 of the 10 N case.
  const HeaveClosedForm heave4(4.0);
  const int n4 = four.truth.samples();
  double closed_tail = 0.0;
  for (int k = n4 - 500; k < n4; ++k) closed_tail += heave4.W(four.truth.t(k)) / 500.0;
  EXPECT_NEAR(Tail(four.truth, 8, 500).first, closed_tail, 2e-6);
  EXPECT_NEAR(SteadyHeave(4.0), 0.1109, 5e-5);
}

TEST(YawConstant, EachCommandReachesASteadyYawRate) {
  const Model& m = Benchmark();
  std::mt19937_64 rng(1);
  const std::vector<Experiment> runs = YawConstant(m, YawConstantOptions{}, ExperimentSetup{}, rng);
  ASSERT_EQ(runs.size(), 8u);
  const double n_per_volt = (m.thrust_map * CommandPattern(m, 5))(5);  // 1.492 N m/V
  EXPECT_NEAR(n_per_volt, 2.11 * std::sqrt(0.5), 1e-12);
  double previous = 0.0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Experiment& e = runs[i];
    SCOPED_TRACE(e.name);
    const double volts = 1.3 + 0.2 * static_cast<double>(i);
    EXPECT_EQ(e.name, fmt::format("yaw_constant_{}V", YawConstantOptions{}.commands_V[i]));
    EXPECT_NEAR(e.truth.commands(1, 0), volts, 1e-12);
    EXPECT_EQ(e.truth.samples(), 3001);
    // Steady state of 6.079 |r| r = 1.492 V: 0.5649 rad/s at 1.3 V ... 0.8140 rad/s at 2.7 V.
    const double r_ss = std::sqrt(n_per_volt * volts / kNrr);
    const auto [r_end, ripple] = Tail(e.truth, 11, 200);
    EXPECT_NEAR(r_end, r_ss, 1e-6);
    EXPECT_LT(ripple, 2e-5);
    EXPECT_NEAR(e.truth.states(11, 1500), r_ss, 1e-5);  // settled by 15 s
    EXPECT_GT(r_end, previous);
    previous = r_end;
    // Pure yaw: no surge or sway; the roll stays within 2.5 mrad.
    EXPECT_LT(e.truth.states.row(6).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(e.truth.states.row(7).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(e.truth.states.row(3).cwiseAbs().maxCoeff(), 5e-3);
  }
}

struct YawSinePeaks {
  double rate, acceleration;  // largest |r| [rad/s] and |r'| [rad/s^2] over the second half
};

// The decoupled yaw equation M r' = N sin(2 pi f t) - N_rr |r| r from rest, by classical RK4 at 1 ms,
// sampled every 0.01 s; the peaks over the samples after duration / 2 (as the test reads the run).
YawSinePeaks YawAlone(double mass, double moment, double f, double duration) {
  auto rdot = [&](double t, double r) {
    return (moment * std::sin(2.0 * std::numbers::pi * f * t) - kNrr * std::abs(r) * r) / mass;
  };
  const double h = 1e-3;
  const long steps = std::lround(duration / h);
  double r = 0.0;
  YawSinePeaks p{0.0, 0.0};
  for (long i = 0; i < steps; ++i) {
    const double t = i * h;
    const double k1 = rdot(t, r), k2 = rdot(t + h / 2, r + h / 2 * k1), k3 = rdot(t + h / 2, r + h / 2 * k2),
                 k4 = rdot(t + h, r + h * k3);
    r += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if ((i + 1) % 10 == 0 && (i + 1) * h > duration / 2 + 1e-9) {
      p.rate = std::max(p.rate, std::abs(r));
      p.acceleration = std::max(p.acceleration, std::abs(rdot((i + 1) * h, r)));
    }
  }
  return p;
}

TEST(YawSine, PeakYawRateStaysBelowTheSteadyRate) {
  const Model& m = Benchmark();
  std::mt19937_64 rng(1);
  for (const double amplitude : {2.7, 2.9}) {
    YawSineOptions o;
    o.amplitude_V = amplitude;
    const Experiment e = YawSine(m, o, ExperimentSetup{}, rng);
    SCOPED_TRACE(e.name);
    ASSERT_EQ(e.truth.samples(), 6001);
    for (int k = 0; k < e.truth.samples(); k += 37) {
      ASSERT_NEAR(e.truth.commands(5, k), amplitude * std::sin(2 * std::numbers::pi * 0.1 * e.truth.t(k)),
                  1e-14);
      ASSERT_EQ(e.truth.commands(0, k), -e.truth.commands(5, k));
    }
    // The book: 0.385 rad/s under the sine against 0.435 rad/s steady (89 %); the benchmark at 0.1 Hz
    // gives 85-86 % (0.6915 / 0.8140 at 2.7 V, 0.7263 / 0.8437 at 2.9 V).
    const double n_per_volt = (m.thrust_map * CommandPattern(m, 5))(5);
    const double r_ss = std::sqrt(n_per_volt * amplitude / kNrr);
    const double peak = e.truth.states.row(11).tail(3000).cwiseAbs().maxCoeff();
    // The oracle: the yaw equation alone, (I_z - N_rdot) r' = N_V A sin(2 pi 0.1 t) - N_rr |r| r,
    // integrated here by RK4 (h = 1 ms) and read on the same 0.01 s grid over the last 30 s.
    const YawSinePeaks oracle = YawAlone(m.M(5, 5), n_per_volt * amplitude, 0.1, 60.0);
    // The full model adds the roll the yaw pattern's moment starts (|phi| < 5 mrad, as in the
    // constant test above) and its small inertial coupling into yaw (the off-diagonal entries of
    // M's yaw row sum to 0.01 against M_66 = 6.99): measured 1.4e-7 rad/s here, so 1e-6 asserted.
    EXPECT_NEAR(peak, oracle.rate, 1e-6);
    EXPECT_NEAR(peak, amplitude == 2.7 ? 0.69146 : 0.72629, 1e-4);  // the figures quoted above
    EXPECT_GT(peak / r_ss, 0.84);
    EXPECT_LT(peak / r_ss, 0.87);
    // The IMU's r_dot against the oracle's: measured 2e-6 rad/s^2 apart, 1e-5 asserted.
    EXPECT_NEAR(e.data.Channel("rdot").tail(3000).cwiseAbs().maxCoeff(), oracle.acceleration, 1e-5);
    EXPECT_NEAR(oracle.acceleration, amplitude == 2.7 ? 0.5045 : 0.5353, 1e-3);  // as quoted before
  }
}

TEST(FreeDecay, HeaveDecayMatchesTheClosedFormSolution) {
  const Model& m = Benchmark();
  std::mt19937_64 rng(1);
  const Experiment e = FreeDecay(m, FreeDecayOptions{}, ExperimentSetup{}, rng);
  EXPECT_EQ(e.name, "free_decay_heave");
  EXPECT_EQ(e.truth.commands.cwiseAbs().maxCoeff(), 0.0);
  // M w' = -a w - b w^2 from w0: w(t) = a w0 E / (a + b w0 (1 - E)), E = exp(-a t / M).
  const double w0 = 0.3;
  for (int k = 0; k < e.truth.samples(); ++k) {
    const double decay = std::exp(-kZw * e.truth.t(k) / kHeaveMass);
    const double w = kZw * w0 * decay / (kZw + kZww * w0 * (1.0 - decay));
    ASSERT_NEAR(e.truth.states(8, k), w, 1e-9) << e.truth.t(k);
  }

  // A roll displacement is released into an undamped oscillation (docs/model.md, erratum 11).
  FreeDecayOptions roll;
  roll.dof = 3;
  roll.initial_velocity = 0.0;
  roll.initial_displacement = 0.1;
  roll.duration_s = 10.0;
  const Experiment r = FreeDecay(m, roll, ExperimentSetup{}, rng);
  EXPECT_EQ(r.truth.states(3, 0), 0.1);
  EXPECT_GT(r.truth.states.row(3).tail(200).maxCoeff(), 0.099);
}

TEST(Experiments, BadOptionsAreInputErrors) {
  const Model& m = Benchmark();
  std::mt19937_64 rng(1);
  const ExperimentSetup s;
  HeaveStepOptions h;
  h.total_force_N = -1.0;
  EXPECT_NE(ErrorOf([&] { HeaveStep(m, h, s, rng); }).find("total_force_N"), std::string::npos);
  h = HeaveStepOptions{};
  h.pattern = VecX::Ones(4);
  EXPECT_NE(ErrorOf([&] { HeaveStep(m, h, s, rng); }).find("6 finite numbers"), std::string::npos);
  YawConstantOptions y;
  y.commands_V.clear();
  EXPECT_THROW(YawConstant(m, y, s, rng), InputError);
  YawSineOptions w;
  w.frequency_hz = 0.0;
  EXPECT_NE(ErrorOf([&] { YawSine(m, w, s, rng); }).find("frequency_hz"), std::string::npos);
  FreeDecayOptions f;
  f.dof = 6;
  EXPECT_NE(ErrorOf([&] { FreeDecay(m, f, s, rng); }).find("dof"), std::string::npos);
  ExperimentSetup no_channels;
  no_channels.sensors.channels.clear();
  EXPECT_THROW(FreeDecay(m, FreeDecayOptions{}, no_channels, rng), InputError);
}

TEST(IdentificationData, ChannelAccessNamesAMissingChannel) {
  IdentificationData d;
  d.source = "tank_run_3";
  d.t = VecX::LinSpaced(3, 0.0, 0.02);
  d.commands = MatX::Zero(2, 3);
  d.channels = {"w", "z"};
  d.units = {"m_s", "m"};
  d.values = MatX::Random(2, 3);
  EXPECT_EQ(d.Channel("z"), d.values.row(1).transpose());
  EXPECT_EQ(d.Unit("w"), "m_s");
  EXPECT_TRUE(d.HasChannel("w"));
  EXPECT_FALSE(d.HasChannel("r"));
  const std::string msg = ErrorOf([&] { d.Channel("r"); });
  EXPECT_NE(msg.find("tank_run_3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'r'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("w, z"), std::string::npos) << msg;
  EXPECT_NO_THROW(ValidateIdentificationData(d, "d"));
  d.channels[1] = "u2";
  EXPECT_NE(ErrorOf([&] { ValidateIdentificationData(d, "d"); }).find("'u2'"), std::string::npos);
  d.channels[1] = "w";
  EXPECT_NE(ErrorOf([&] { ValidateIdentificationData(d, "d"); }).find("twice"), std::string::npos);
}

}  // namespace
}  // namespace rovbench
