// Uncertainty descriptions and draws: the seed mixing, the unit draws' moments and bounds, relative
// and absolute spreads, which entries the default spec touches, and the checks against the vehicle.
#include "rovbench/study/uncertainty.h"

#include "rovbench/sim/control_scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::Contains;
using test::ErrorOf;

ClosedLoopScenario BookTask() { return BookTaskScenario(); }

Distribution Dist(DistributionKind kind, SpreadKind spread_kind, double spread) {
  Distribution d;
  d.kind = kind;
  d.spread_kind = spread_kind;
  d.spread = spread;
  return d;
}

UncertaintySpec One(const std::string& name, const Distribution& d) {
  return UncertaintySpec{{{name, d, ""}}};
}

// Sample mean and variance of n unit draws.
struct Moments {
  double mean = 0.0, variance = 0.0, min = std::numeric_limits<double>::infinity(), max = -min;
};
Moments UnitMoments(const Distribution& d, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Moments m;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = UnitDraw(d, OpenUnitInterval(rng()));
    sum += x;
    sum_sq += x * x;
    m.min = std::min(m.min, x);
    m.max = std::max(m.max, x);
  }
  m.mean = sum / n;
  m.variance = sum_sq / n - m.mean * m.mean;
  return m;
}

TEST(SampleSeed, IsSplitMix64) {
  // Reference outputs of Vigna's splitmix64.c: state 0 gives 0xE220A8397B1DCDAF first; state 1234567
  // gives 6457827717110365317, 3203168211198807973, 9817491932198370423 (the xoshiro test vectors).
  EXPECT_EQ(SampleSeed(0, 0), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(SampleSeed(1234567, 0), 6457827717110365317ULL);
  EXPECT_EQ(SampleSeed(1234567, 1), 3203168211198807973ULL);
  EXPECT_EQ(SampleSeed(1234567, 2), 9817491932198370423ULL);
  // Neighbouring studies and samples are unrelated.
  EXPECT_NE(SampleSeed(1, 0), SampleSeed(2, 0));
  EXPECT_NE(SampleSeed(1, 0), SampleSeed(1, 1));
}

// n = 200,000 seeded draws; the tolerance is 4 standard errors: sd / sqrt(n) for the mean and
// sqrt((mu4 - sigma^4) / n) for the variance (mu4 = 1.8 sigma^4 uniform, 3 sigma^4 normal; a
// truncated normal's fourth moment is below the normal's, so its bound is the normal's).
constexpr int kDraws = 200000;

TEST(UnitDraws, UniformMoments) {
  const Moments m = UnitMoments(Dist(DistributionKind::Uniform, SpreadKind::Relative, 1.0), kDraws, 11);
  const double var = 1.0 / 3.0;
  EXPECT_NEAR(m.mean, 0.0, 4.0 * std::sqrt(var / kDraws));
  EXPECT_NEAR(m.variance, var, 4.0 * var * std::sqrt(0.8 / kDraws));
  EXPECT_GT(m.min, -1.0);
  EXPECT_LT(m.max, 1.0);
  EXPECT_LT(m.min, -0.999);  // it does fill the interval
  EXPECT_GT(m.max, 0.999);
}

TEST(UnitDraws, NormalMoments) {
  const Moments m = UnitMoments(Dist(DistributionKind::Normal, SpreadKind::Relative, 1.0), kDraws, 12);
  EXPECT_NEAR(m.mean, 0.0, 4.0 * std::sqrt(1.0 / kDraws));
  EXPECT_NEAR(m.variance, 1.0, 4.0 * std::sqrt(2.0 / kDraws));
  EXPECT_LT(m.min, -3.5);  // the tails are there (P(|Z| > 3.5) n = 93 expected)
  EXPECT_GT(m.max, 3.5);
}

TEST(UnitDraws, TruncatedNormalMomentsAndBounds) {
  for (const double k : {0.5, 1.5, 2.0, 3.0}) {
    Distribution d = Dist(DistributionKind::TruncatedNormal, SpreadKind::Relative, 1.0);
    d.truncate_sigmas = k;
    const Moments m = UnitMoments(d, kDraws, 13);
    // Variance of N(0, 1) restricted to [-k, k]: 1 - 2 k phi(k) / (2 Phi(k) - 1).
    const double phi = std::exp(-0.5 * k * k) / std::sqrt(2.0 * std::numbers::pi);
    const double var = 1.0 - 2.0 * k * phi / std::erf(k / std::numbers::sqrt2);
    EXPECT_NEAR(m.mean, 0.0, 4.0 * std::sqrt(var / kDraws)) << "k = " << k;
    EXPECT_NEAR(m.variance, var, 4.0 * var * std::sqrt(2.0 / kDraws)) << "k = " << k;
    EXPECT_GE(m.min, -k) << "k = " << k;
    EXPECT_LE(m.max, k) << "k = " << k;
    // The extreme unit draws land on the bounds, not beyond.
    EXPECT_NEAR(UnitDraw(d, OpenUnitInterval(0)), -k, 1e-9 * k);
    EXPECT_NEAR(UnitDraw(d, OpenUnitInterval(~0ULL)), k, 1e-9 * k);
    EXPECT_GE(UnitDraw(d, OpenUnitInterval(0)), -k);
    EXPECT_LE(UnitDraw(d, OpenUnitInterval(~0ULL)), k);
  }
}

TEST(Draw, RelativeAndAbsoluteSpreads) {
  const Vehicle v = BenchmarkVehicle();
  const double nominal = v.added_mass(2, 2);  // 126.144 kg
  const int n = 20000;
  for (const SpreadKind kind : {SpreadKind::Relative, SpreadKind::Absolute}) {
    const UncertaintySpec spec = One("added_mass.w", Dist(DistributionKind::Normal, kind, 0.1));
    const auto params = ResolveUncertainty(spec, v, BookTask());
    std::mt19937_64 rng(5);
    double sum = 0.0, sum_sq = 0.0;
    for (int i = 0; i < n; ++i) {
      const DrawnSample s = Draw(params, v, BookTask(), rng);
      ASSERT_TRUE(s.rejection.empty()) << s.rejection;
      ASSERT_EQ(s.values.size(), 1u);
      EXPECT_EQ(s.vehicle.added_mass(2, 2), s.values[0]);
      sum += s.values[0];
      sum_sq += s.values[0] * s.values[0];
    }
    const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
    // Relative: sd = 0.1 * 126.144 kg; absolute: 0.1 kg.
    const double expected_sd = kind == SpreadKind::Relative ? 0.1 * nominal : 0.1;
    EXPECT_NEAR(mean, nominal, 4.0 * expected_sd / std::sqrt(n));
    EXPECT_NEAR(sd, expected_sd, 4.0 * expected_sd * std::sqrt(0.5 / n));  // SE of s: sigma / sqrt(2n)
  }
}

TEST(Draw, UniformSupportAndCentre) {
  const Vehicle v = BenchmarkVehicle();
  Distribution d = Dist(DistributionKind::Uniform, SpreadKind::Absolute, 0.05);
  d.centre = 0.2;
  const auto params = ResolveUncertainty(One("current.speed_m_s", d), v, BookTask());
  ASSERT_EQ(params.size(), 1u);
  EXPECT_EQ(params[0].nominal, 0.0);  // still water in the book's task
  EXPECT_EQ(params[0].centre, 0.2);
  std::mt19937_64 rng(9);
  for (int i = 0; i < 2000; ++i) {
    const DrawnSample s = Draw(params, v, BookTask(), rng);
    EXPECT_GT(s.values[0], 0.15);
    EXPECT_LT(s.values[0], 0.25);
    // The direction's nominal is atan2(0, 0) = 0: north.
    EXPECT_EQ(s.scenario.environment.current_ned_m_s(0), s.values[0]);
    EXPECT_EQ(s.scenario.environment.current_ned_m_s(1), 0.0);
  }
}

TEST(Draw, DefaultSpecTouchesExactlyAddedMassAndDamping) {
  const Vehicle v = BenchmarkVehicle();
  const ClosedLoopScenario sc = BookTask();
  const auto params = ResolveUncertainty(DefaultUncertainty(), v, sc);
  // Every nonzero diagonal entry: 6 added masses, D_L in u v w, D_Q in u v w r.
  std::vector<std::string> names;
  for (const auto& p : params) names.push_back(p.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"added_mass.u", "added_mass.v", "added_mass.w", "added_mass.p",
                                      "added_mass.q", "added_mass.r", "linear_damping.u", "linear_damping.v",
                                      "linear_damping.w", "quadratic_damping.u", "quadratic_damping.v",
                                      "quadratic_damping.w", "quadratic_damping.r"}));
  std::mt19937_64 rng(21);
  for (int i = 0; i < 200; ++i) {
    const DrawnSample s = Draw(params, v, sc, rng);
    ASSERT_TRUE(s.rejection.empty());
    const Vehicle& d = s.vehicle;
    for (int j = 0; j < 6; ++j) {
      for (int k = 0; k < 6; ++k) {
        for (const auto& [drawn, nominal] :
             {std::pair{&d.added_mass, &v.added_mass}, std::pair{&d.linear_damping, &v.linear_damping},
              std::pair{&d.quadratic_damping, &v.quadratic_damping}}) {
          const double x = (*drawn)(j, k), x0 = (*nominal)(j, k);
          if (j == k && x0 != 0.0) {
            EXPECT_LE(std::abs(x / x0 - 1.0), 0.3 + 1e-12);
            EXPECT_NE(x, x0);
          } else {
            EXPECT_EQ(x, x0) << "entry (" << j << "," << k << ") must not move";
          }
        }
      }
    }
    EXPECT_EQ(d.mass_kg, v.mass_kg);
    EXPECT_EQ(d.inertia_kg_m2, v.inertia_kg_m2);
    EXPECT_EQ(d.r_b_m, v.r_b_m);
    EXPECT_EQ(d.thruster_matrix, v.thruster_matrix);
    EXPECT_EQ(d.command_max_V, v.command_max_V);
    EXPECT_EQ(s.scenario.initial_state, sc.initial_state);
    EXPECT_EQ(s.scenario.environment.current_ned_m_s, sc.environment.current_ned_m_s);
    EXPECT_NO_THROW(ValidateVehicle(d, "drawn"));
  }
}

TEST(Draw, OneGeneratorOutputPerParameterInCanonicalOrder) {
  const Vehicle v = BenchmarkVehicle();
  const ClosedLoopScenario sc = BookTask();
  UncertaintySpec spec = DefaultUncertainty();
  spec.parameters.push_back(
      {"initial_state.psi", Dist(DistributionKind::Uniform, SpreadKind::Absolute, 0.5), ""});
  UncertaintySpec reversed{{spec.parameters.rbegin(), spec.parameters.rend()}};
  std::mt19937_64 a(77), b(77), c(77);
  const DrawnSample sa = Draw(spec, v, sc, a);
  const DrawnSample sb = Draw(reversed, v, sc, b);
  EXPECT_EQ(sa.values, sb.values);  // the file's order does not matter
  ASSERT_EQ(sa.values.size(), 14u);
  c.discard(14);
  EXPECT_EQ(a(), c());
  EXPECT_LE(std::abs(sa.scenario.initial_state(5)), 0.5);
  EXPECT_EQ(sa.scenario.initial_state(5), sa.values.back());
}

TEST(Draw, IndividualEntryOverridesItsGroup) {
  const Vehicle v = BenchmarkVehicle();
  UncertaintySpec spec = DefaultUncertainty();
  Distribution fixed = Dist(DistributionKind::Uniform, SpreadKind::Absolute, 0.0);
  fixed.centre = 100.0;
  spec.parameters.insert(spec.parameters.begin(), {"added_mass.w", fixed, ""});
  std::mt19937_64 rng(3);
  const DrawnSample s = Draw(spec, v, BookTask(), rng);
  EXPECT_EQ(s.vehicle.added_mass(2, 2), 100.0);
  EXPECT_NE(s.vehicle.added_mass(0, 0), v.added_mass(0, 0));  // the rest of the group still varies
}

TEST(Draw, CurrentSpeedAndDirection) {
  const Vehicle v = BenchmarkVehicle();
  ClosedLoopScenario sc = BookTask();
  sc.environment.current_ned_m_s = Vec3(0.1414, 0.1414, 0.05);
  Distribution east = Dist(DistributionKind::Uniform, SpreadKind::Absolute, 0.0);
  east.centre = std::numbers::pi / 2;
  std::mt19937_64 rng(1);
  const DrawnSample s = Draw(One("current.direction_rad", east), v, sc, rng);
  const Vec3& c = s.scenario.environment.current_ned_m_s;
  EXPECT_NEAR(c(0), 0.0, 1e-15);
  EXPECT_NEAR(c(1), std::hypot(0.1414, 0.1414), 1e-15);  // the speed kept
  EXPECT_EQ(c(2), 0.05);                                 // the vertical component kept
  // Without a current parameter the current is copied, not rebuilt from speed and direction.
  const DrawnSample t = Draw(DefaultUncertainty(), v, sc, rng);
  EXPECT_EQ(t.scenario.environment.current_ned_m_s, sc.environment.current_ned_m_s);
}

TEST(Draw, NormalBelowThePhysicalBoundRejectsTheSample) {
  const Vehicle v = BenchmarkVehicle();
  // d < -1 / 0.8 = -1.25 makes the coefficient negative: P = Phi(-1.25) = 0.10565.
  const auto params = ResolveUncertainty(
      One("quadratic_damping.u", Dist(DistributionKind::Normal, SpreadKind::Relative, 0.8)), v, BookTask());
  std::mt19937_64 rng(4);
  const int n = 4000;
  int rejected = 0;
  for (int i = 0; i < n; ++i) {
    const DrawnSample s = Draw(params, v, BookTask(), rng);
    EXPECT_EQ(s.values[0] < 0.0, !s.rejection.empty());
    if (!s.rejection.empty()) {
      ++rejected;
      EXPECT_TRUE(Contains(s.rejection, "quadratic_damping.u"));
      EXPECT_TRUE(Contains(s.rejection, "below its physical bound 0"));
    }
  }
  const double p = 0.5 * std::erfc(1.25 / std::numbers::sqrt2);
  EXPECT_NEAR(static_cast<double>(rejected) / n, p, 4.0 * std::sqrt(p * (1 - p) / n));
}

TEST(ResolveUncertainty, RejectsBadSpecsNamingTheEntry) {
  const Vehicle v = BenchmarkVehicle();
  const ClosedLoopScenario sc = BookTask();
  const Distribution u30 = Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.3);
  auto error = [&](const UncertaintySpec& s) { return ErrorOf([&] { ResolveUncertainty(s, v, sc); }); };
  EXPECT_TRUE(Contains(error(One("added_mass.x", u30)), "added_mass.x: unknown parameter"));
  EXPECT_TRUE(
      Contains(error(UncertaintySpec{{{"added_mass", u30, ""}, {"added_mass", u30, ""}}}), "given twice"));
  // The benchmark has no roll damping: a relative spread of 0 would silently do nothing.
  EXPECT_TRUE(Contains(error(One("linear_damping.p", u30)), "linear_damping.p: the centre is 0"));
  EXPECT_TRUE(
      Contains(error(One("initial_state.psi", Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.1))),
               "an angle takes an absolute spread"));
  // +-120 % reaches below zero: named with the group and the entry, in the vehicle's units.
  EXPECT_TRUE(
      Contains(error(One("added_mass", Dist(DistributionKind::Uniform, SpreadKind::Relative, 1.2))),
               "added_mass (added_mass.u): the distribution reaches -4.0784 kg, below the physical bound 0"));
  Distribution trunc = Dist(DistributionKind::TruncatedNormal, SpreadKind::Relative, 0.4);
  trunc.truncate_sigmas = 3.0;  // 1 - 3 x 0.4 < 0
  EXPECT_TRUE(Contains(error(One("quadratic_damping.r", trunc)), "below the physical bound"));
  trunc.truncate_sigmas = 2.0;  // 1 - 2 x 0.4 > 0: accepted
  EXPECT_NO_THROW(ResolveUncertainty(One("quadratic_damping.r", trunc), v, sc));
  trunc.truncate_sigmas = 0.0;
  EXPECT_TRUE(Contains(error(One("quadratic_damping.r", trunc)), "truncate_sigmas must be in (0, 10]"));
  EXPECT_TRUE(Contains(error(One("added_mass.u", Dist(DistributionKind::Normal, SpreadKind::Relative, -0.1))),
                       "the spread must be a finite number >= 0"));
  Distribution centred = u30;
  centred.centre = 1.0;
  EXPECT_TRUE(Contains(error(One("added_mass", centred)), "a group takes no centre"));
  // The entry's location leads the message when the spec came from a file.
  EXPECT_EQ(
      error(UncertaintySpec{{{"linear_damping.q", u30, "u.yaml:7"}}}),
      "u.yaml:7: linear_damping.q: the centre is 0, so a relative spread changes nothing (give an absolute "
      "spread)");
  // A normal has unbounded support: accepted, and rejects samples instead (test above).
  EXPECT_NO_THROW(ResolveUncertainty(
      One("added_mass", Dist(DistributionKind::Normal, SpreadKind::Relative, 2.0)), v, sc));
}

TEST(Draw, ThrusterLagTetherLengthAndGaussMarkovCurrent) {
  // The harder plant's parameters (docs/montecarlo.md): thruster lags scale together, a tether's
  // length is drawn and a draw too short to reach the vehicle is rejected, and a Gauss-Markov
  // current's mean speed and time constant are drawn.
  Vehicle v = BenchmarkVehicle();
  ThrusterModel lag;
  lag.kind = ThrusterModel::Kind::FirstOrder;
  lag.time_constant_s = 0.2;
  v.thruster_models.assign(6, ThrusterModel{});
  v.thruster_models[1] = lag;
  lag.time_constant_s = 0.4;
  v.thruster_models[3] = lag;
  ClosedLoopScenario sc = BookTask();
  TetherParameters t;
  t.length_m = 30.0;
  t.diameter_m = 0.02;
  t.wet_weight_N_m = 0.1;
  t.axial_stiffness_N = 3e5;
  t.anchor_ned_m = Vec3(-20.0, 0.0, 0.0);  // 20 m from the vehicle's start
  sc.environment.tether = t;
  CurrentVariation& cv = sc.environment.current_variation;
  cv.gauss_markov = true;
  cv.speed = {
      .mean = 0.2, .time_constant_s = 60, .noise_intensity = 0.01, .min = 0, .max = 1, .initial = 0.25};
  cv.direction = {
      .mean = 0.5, .time_constant_s = 60, .noise_intensity = 0.0, .min = -1, .max = 1, .initial = 0.5};
  UncertaintySpec spec;
  spec.parameters = {
      {"thrusters.time_constant_s", Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.5), ""},
      {"tether.length_m", Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.5), ""},
      {"current.time_constant_s", Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.5), ""},
      {"current.speed_m_s", Dist(DistributionKind::Uniform, SpreadKind::Absolute, 0.1), ""}};
  const auto params = ResolveUncertainty(spec, v, sc);
  ASSERT_EQ(params.size(), 4u);
  // Canonical order: the current first (slot 18), the new parameters after the initial state.
  EXPECT_EQ(params[0].name, "current.speed_m_s");
  EXPECT_EQ(params[0].nominal, 0.2);  // the process's mean
  EXPECT_EQ(params[1].name, "thrusters.time_constant_s");
  EXPECT_EQ(params[1].nominal, 0.2);  // the first lagging thruster's
  EXPECT_EQ(params[2].name, "tether.length_m");
  EXPECT_EQ(params[3].name, "current.time_constant_s");
  std::mt19937_64 rng(3);
  int rejected = 0;
  for (int i = 0; i < 400; ++i) {
    const DrawnSample s = Draw(params, v, sc, rng);
    const double f = s.values[1] / 0.2;
    EXPECT_DOUBLE_EQ(s.vehicle.thruster_models[1].time_constant_s, 0.2 * f);
    EXPECT_DOUBLE_EQ(s.vehicle.thruster_models[3].time_constant_s, 0.4 * f);
    EXPECT_EQ(s.vehicle.thruster_models[0].time_constant_s, 0.0);
    EXPECT_EQ(s.scenario.environment.tether->length_m, s.values[2]);
    EXPECT_EQ(s.scenario.environment.current_variation.speed.time_constant_s, s.values[3]);
    EXPECT_EQ(s.scenario.environment.current_variation.speed.mean, s.values[0]);
    // The start keeps its offset from the mean (0.05 m/s above it).
    EXPECT_NEAR(s.scenario.environment.current_variation.speed.initial, s.values[0] + 0.05, 1e-15);
    // Lengths from 15 to 45 m: those under the 20 m reach are rejected, the others are not.
    const bool short_tether = s.values[2] < 20.0;
    EXPECT_EQ(!s.rejection.empty(), short_tether) << s.values[2] << ": " << s.rejection;
    rejected += short_tether ? 1 : 0;
  }
  // 1/6 of 400 draws expected (67, standard deviation 7.5): within 4 standard deviations.
  EXPECT_GT(rejected, 37);
  EXPECT_LT(rejected, 97);
  // Naming a parameter the vehicle or scenario lacks is an error.
  const ClosedLoopScenario plain = BookTask();
  EXPECT_TRUE(Contains(ErrorOf([&] {
                         ResolveUncertainty(One("thrusters.time_constant_s",
                                                Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.1)),
                                            BenchmarkVehicle(), plain);
                       }),
                       "no thruster with a time constant"));
  EXPECT_TRUE(Contains(ErrorOf([&] {
                         ResolveUncertainty(One("tether.length_m",
                                                Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.1)),
                                            BenchmarkVehicle(), plain);
                       }),
                       "no tether"));
}

}  // namespace
}  // namespace rovbench
