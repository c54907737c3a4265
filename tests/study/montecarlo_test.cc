// Monte Carlo studies: bit-identical results for any thread count and any split into ranges, one
// sample reproduced by hand, failing samples recorded while the others complete, the quantiles and
// the summary.
#include "rovbench/study/montecarlo.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/study/journal.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::Contains;
using test::ErrorOf;

// The book's task cut to `duration` seconds: the tests need many runs, not long ones.
MonteCarloOptions Short(double duration = 20.0) {
  MonteCarloOptions o;
  o.scenario.duration_s = duration;
  return o;
}

ControllerSpec Spec(const std::string& type, const std::string& label = "") {
  ControllerSpec s;
  s.type = type;
  s.label = label;
  return s;
}

Distribution Dist(DistributionKind kind, SpreadKind spread_kind, double spread) {
  Distribution d;
  d.kind = kind;
  d.spread_kind = spread_kind;
  d.spread = spread;
  return d;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Every recorded double compared bit for bit (memcmp: NaN markers of missing values included).
::testing::AssertionResult SameResults(const MonteCarloResult& a, const MonteCarloResult& b) {
  if (a.first != b.first || a.last != b.last || a.samples.size() != b.samples.size())
    return ::testing::AssertionFailure() << "ranges differ";
  if (a.controllers != b.controllers) return ::testing::AssertionFailure() << "controllers differ";
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const SampleResult &x = a.samples[i], &y = b.samples[i];
    if (x.index != y.index || x.seed != y.seed)
      return ::testing::AssertionFailure() << "sample " << i << ": index/seed";
    if (!SameBits(x.parameters, y.parameters))
      return ::testing::AssertionFailure() << "sample " << x.index << ": parameters differ";
    for (std::size_t c = 0; c < x.outcomes.size(); ++c) {
      const ControllerOutcome &p = x.outcomes[c], &q = y.outcomes[c];
      if (p.ok != q.ok || p.reason != q.reason)
        return ::testing::AssertionFailure()
               << "sample " << x.index << ", " << a.controllers[c] << ": status";
      if (std::memcmp(p.metrics.data(), q.metrics.data(), sizeof(MetricValues)) != 0)
        return ::testing::AssertionFailure()
               << "sample " << x.index << ", " << a.controllers[c] << ": metrics";
    }
  }
  return ::testing::AssertionSuccess();
}

int Metric(const std::string& name) {
  for (int i = 0; i < kMonteCarloMetricCount; ++i) {
    if (MonteCarloMetrics()[static_cast<std::size_t>(i)].name == name) return i;
  }
  ADD_FAILURE() << "no metric " << name;
  return 0;
}

TEST(MonteCarlo, ThreadCountChangesNoBit) {
  MonteCarloOptions o = Short();
  o.samples = 12;
  // Every kind of controller state: integrators, a QP warm start, fuzzylite engines, AutoDiff.
  o.controllers = {Spec("pid-p"), Spec("pd-gravity"), Spec("backstepping"), Spec("mpc-central"),
                   Spec("fuzzy")};
  o.uncertainty.parameters.push_back(
      {"initial_state.psi", Dist(DistributionKind::Uniform, SpreadKind::Absolute, 0.3), ""});
  Distribution speed = Dist(DistributionKind::TruncatedNormal, SpreadKind::Absolute, 0.05);
  speed.centre = 0.1;
  o.uncertainty.parameters.push_back({"current.speed_m_s", speed, ""});
  o.scenario.noise_std.head<6>().setConstant(1e-3);  // per-sample noise seeds too
  o.threads = 1;
  const MonteCarloResult one = RunMonteCarlo(o);
  for (const int threads : {2, 3}) {
    o.threads = threads;
    EXPECT_TRUE(SameResults(one, RunMonteCarlo(o))) << threads << " threads";
  }
  // The samples do differ from one another, and every run succeeded.
  std::set<double> iae;
  for (const SampleResult& s : one.samples) {
    for (const ControllerOutcome& oc : s.outcomes) EXPECT_TRUE(oc.ok) << oc.reason;
    iae.insert(s.outcomes[0].metrics[static_cast<std::size_t>(Metric("position_iae"))]);
  }
  EXPECT_EQ(iae.size(), one.samples.size());
}

// Batches of any size on any number of threads give the same bits: vectorised laws (PID-P,
// backstepping) and a controller run per lane on the batched plant (fuzzy).
TEST(MonteCarlo, BatchSizeAndThreadCountChangeNoBit) {
  MonteCarloOptions o = Short(20.0);
  o.samples = 13;
  o.controllers = {Spec("pid-p"), Spec("backstepping"), Spec("fuzzy")};
  Distribution speed = Dist(DistributionKind::TruncatedNormal, SpreadKind::Absolute, 0.05);
  speed.centre = 0.1;
  o.uncertainty.parameters.push_back({"current.speed_m_s", speed, ""});
  o.uncertainty.parameters.push_back(
      {"initial_state.psi", Dist(DistributionKind::Uniform, SpreadKind::Absolute, 0.3), ""});
  o.batch = 1;
  o.threads = 1;
  const MonteCarloResult one = RunMonteCarlo(o);
  for (const auto& [batch, threads] :
       std::vector<std::pair<long, int>>{{5, 1}, {8, 2}, {kBatchAuto, 2}, {64, 1}}) {
    o.batch = batch;
    o.threads = threads;
    EXPECT_TRUE(SameResults(one, RunMonteCarlo(o))) << "batch " << batch << ", " << threads << " threads";
  }
  for (const SampleResult& s : one.samples) {
    for (const ControllerOutcome& oc : s.outcomes) EXPECT_TRUE(oc.ok) << oc.reason;
  }
}

// The batched study agrees with the scalar one sample by sample. PID-P's closed loop barely
// amplifies rounding (tests/sim/batch_closed_loop_test.cc measures ~1e-16 over 300 s), so every
// metric agrees to 1e-12 relative; the summaries' quantiles too.
TEST(MonteCarlo, BatchedAgreesWithTheScalarLoop) {
  MonteCarloOptions o = Short(60.0);
  o.samples = 24;
  o.threads = 2;
  const MonteCarloResult batched = RunMonteCarlo(o);
  o.batch = kBatchOff;
  const MonteCarloResult scalar = RunMonteCarlo(o);
  ASSERT_EQ(batched.samples.size(), scalar.samples.size());
  for (std::size_t i = 0; i < scalar.samples.size(); ++i) {
    const ControllerOutcome &b = batched.samples[i].outcomes[0], &s = scalar.samples[i].outcomes[0];
    ASSERT_TRUE(b.ok && s.ok) << b.reason << s.reason;
    for (int m = 0; m < kMonteCarloMetricCount; ++m) {
      const double x = b.metrics[static_cast<std::size_t>(m)], y = s.metrics[static_cast<std::size_t>(m)];
      if (std::isnan(y) || std::isinf(y)) {
        EXPECT_EQ(std::isnan(x), std::isnan(y));
        EXPECT_EQ(std::isinf(x), std::isinf(y));
        continue;
      }
      EXPECT_NEAR(x, y, 1e-12 * std::max(1.0, std::abs(y)))
          << MonteCarloMetrics()[static_cast<std::size_t>(m)].name;
    }
  }
  const MonteCarloSummary sb = Summarize(batched), ss = Summarize(scalar);
  for (int m = 0; m < kMonteCarloMetricCount; ++m) {
    const MetricSummary &x = sb.controllers[0].metrics[static_cast<std::size_t>(m)],
                        &y = ss.controllers[0].metrics[static_cast<std::size_t>(m)];
    EXPECT_EQ(x.count, y.count);
    if (std::isfinite(y.median)) {
      EXPECT_NEAR(x.median, y.median, 1e-12 * std::max(1.0, std::abs(y.median)));
    }
  }
  for (const SampleResult& x : batched.samples) EXPECT_TRUE(x.on_lanes && x.not_batched.empty());
  for (const SampleResult& x : scalar.samples) EXPECT_FALSE(x.on_lanes);
  // Samples that do not batch (here: measurement noise) run on the scalar loop, and say why: the
  // same bits.
  o.scenario.noise_std.head<6>().setConstant(1e-3);
  o.samples = 4;
  const MonteCarloResult noisy_off = RunMonteCarlo(o);
  o.batch = kBatchAuto;
  const MonteCarloResult noisy = RunMonteCarlo(o);
  EXPECT_TRUE(SameResults(noisy_off, noisy));
  for (const SampleResult& x : noisy.samples) {
    EXPECT_FALSE(x.on_lanes);
    EXPECT_EQ(x.not_batched, "measurement noise");
  }
}

TEST(MonteCarlo, RangesReproduceTheFullRun) {
  MonteCarloOptions o = Short(10.0);
  o.samples = 10;
  o.threads = 2;
  o.seed = 42;
  const MonteCarloResult full = RunMonteCarlo(o);
  for (long i = 0; i < 10; ++i) EXPECT_EQ(full.samples[static_cast<std::size_t>(i)].seed, SampleSeed(42, i));
  const MonteCarloResult a = RunMonteCarlo(o, 0, 4), b = RunMonteCarlo(o, 4, 10);
  EXPECT_TRUE(SameResults(full, ConcatenateResults({a, b})));
  EXPECT_TRUE(SameResults(full, ConcatenateResults({b, a})));  // chunks may come back in any order
  // A chunk in the middle, on one thread, holds exactly the full run's samples.
  o.threads = 1;
  const MonteCarloResult mid = RunMonteCarlo(o, 3, 7);
  MonteCarloResult slice = full;
  slice.first = 3;
  slice.last = 7;
  slice.samples.assign(full.samples.begin() + 3, full.samples.begin() + 7);
  EXPECT_TRUE(SameResults(slice, mid));
  EXPECT_TRUE(Contains(ErrorOf([&] { ConcatenateResults({a, mid}); }), "gap or overlap at sample 4"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { RunMonteCarlo(o, 5, 11); }), "sample range [5, 11) is not within [0, 10)"));
  EXPECT_TRUE(Contains(ErrorOf([&] { RunMonteCarlo(o, 6, 5); }), "sample range"));
  EXPECT_EQ(RunMonteCarlo(o, 5, 5).samples.size(), 0u);
}

// Sample i by hand: SampleSeed, Draw, the plant from the drawn vehicle, the controller from the
// nominal one (or the drawn one), RunClosedLoop, ComputeMetrics.
MetricValues ByHand(const MonteCarloOptions& o, long i, bool design_on_drawn) {
  std::mt19937_64 rng(SampleSeed(o.seed, static_cast<std::uint64_t>(i)));
  const DrawnSample d = Draw(o.uncertainty, o.vehicle, o.scenario, rng);
  const Model plant = MakeModel(d.vehicle);
  const Model nominal = MakeModel(o.vehicle);
  const Model& design = design_on_drawn ? plant : nominal;
  const auto controller = MakeController(o.controllers[0], design);
  const Allocator allocator(design, o.allocation);
  const ClosedLoopResult r = RunClosedLoop(plant, *controller, allocator, d.scenario);
  return ExtractMetrics(ComputeMetrics(r, d.scenario.control_period_s));
}

TEST(MonteCarlo, OneSampleReproducedByHand) {
  MonteCarloOptions o = Short(30.0);
  o.samples = 6;
  o.seed = 7;
  o.batch = kBatchOff;  // the scalar loop, as by hand (the batched one: BatchedAgreesWithTheScalarLoop)
  const MonteCarloResult nominal = RunMonteCarlo(o, 5, 6);
  const MetricValues hand = ByHand(o, 5, false);
  EXPECT_EQ(std::memcmp(hand.data(), nominal.samples[0].outcomes[0].metrics.data(), sizeof(MetricValues)), 0);
  o.design = ControllerDesign::Drawn;
  const MonteCarloResult drawn = RunMonteCarlo(o, 5, 6);
  const MetricValues hand_drawn = ByHand(o, 5, true);
  EXPECT_EQ(std::memcmp(hand_drawn.data(), drawn.samples[0].outcomes[0].metrics.data(), sizeof(MetricValues)),
            0);
  // The tuned PID-P's gains follow the model's inertia, so the design model matters.
  const auto k = static_cast<std::size_t>(Metric("position_iae"));
  EXPECT_NE(nominal.samples[0].outcomes[0].metrics[k], drawn.samples[0].outcomes[0].metrics[k]);
  EXPECT_TRUE(SameBits(nominal.samples[0].parameters, drawn.samples[0].parameters));
}

TEST(MonteCarlo, RejectedDrawsAreRecordedAndTheOthersComplete) {
  MonteCarloOptions o = Short(5.0);
  o.samples = 100;
  o.threads = 2;
  // P(d < -1 / 0.8) = 10.6 %: some samples draw negative surge damping.
  o.uncertainty = UncertaintySpec{
      {{"quadratic_damping.u", Dist(DistributionKind::Normal, SpreadKind::Relative, 0.8), ""}}};
  const MonteCarloResult r = RunMonteCarlo(o);
  int failed = 0;
  for (const SampleResult& s : r.samples) {
    const ControllerOutcome& oc = s.outcomes[0];
    ASSERT_EQ(s.parameters.size(), 1u);
    EXPECT_EQ(oc.ok, s.parameters[0] >= 0.0) << "sample " << s.index;
    if (!oc.ok) {
      ++failed;
      EXPECT_TRUE(Contains(oc.reason, "draw rejected: quadratic_damping.u = -"));
      for (const double v : oc.metrics) EXPECT_TRUE(std::isnan(v));  // missing, all of them
    } else {
      EXPECT_TRUE(oc.reason.empty());
      EXPECT_TRUE(std::isfinite(oc.metrics[static_cast<std::size_t>(Metric("position_error_2norm"))]));
    }
  }
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, 30);
  const MonteCarloSummary s = Summarize(r);
  EXPECT_EQ(s.controllers[0].failed, failed);
  EXPECT_EQ(s.controllers[0].ok, 100 - failed);
  EXPECT_EQ(s.controllers[0].metrics[static_cast<std::size_t>(Metric("x_iae"))].count, 100 - failed);
  EXPECT_TRUE(std::isfinite(s.controllers[0].metrics[static_cast<std::size_t>(Metric("x_iae"))].median));
}

TEST(MonteCarlo, SingularStartFailsThoseSamplesOnly) {
  // Pitch uniform in +-1.6 rad: a sample that starts within 0.01 rad of +-90 deg stops at once with
  // the Euler singularity. The others run one 0.01 s step, in which pitch moves by at most about
  // 0.5 x 21 rad/s^2 x (0.01 s)^2 = 1.1e-3 rad (restoring 292 N m and at most 60 N m of thrust on
  // 17.1 kg m^2), so a start more than 2e-3 rad from the band's edges decides the outcome.
  MonteCarloOptions o = Short(0.01);
  o.samples = 300;
  o.threads = 2;
  o.uncertainty = UncertaintySpec{
      {{"initial_state.theta", Dist(DistributionKind::Uniform, SpreadKind::Absolute, 1.6), ""}}};
  const MonteCarloResult r = RunMonteCarlo(o);
  const double edge_lo = std::numbers::pi / 2 - 0.01, edge_hi = std::numbers::pi / 2 + 0.01;
  int failed = 0, undecided = 0;
  for (const SampleResult& s : r.samples) {
    const double theta = std::abs(s.parameters[0]);
    if (std::min(std::abs(theta - edge_lo), std::abs(theta - edge_hi)) < 2e-3) {
      ++undecided;  // the first step may carry it across the edge
      continue;
    }
    const bool singular = theta > edge_lo && theta < edge_hi;
    EXPECT_EQ(s.outcomes[0].ok, !singular) << "sample " << s.index << ", theta " << s.parameters[0];
    if (singular) {
      ++failed;
      EXPECT_TRUE(Contains(s.outcomes[0].reason, "Euler kinematics singular at t = 0 s"));
    }
  }
  EXPECT_GE(failed, 1);
  EXPECT_LE(failed, 12);
  EXPECT_LE(undecided, 3);  // 4 x 2e-3 / 3.2 of 300 samples: 0.75 expected
}

TEST(MonteCarlo, AFailingControllerFailsAloneOnEachSample) {
  MonteCarloOptions o = Short(5.0);
  o.samples = 4;
  ControllerSpec broken = Spec("pid-p", "broken");
  broken.gains.emplace_back("outer_kp", VecX::Constant(1, 1e308));  // 2 m x 1e308 overflows
  o.controllers = {Spec("pid-p"), broken};
  const MonteCarloResult r = RunMonteCarlo(o);
  EXPECT_EQ(r.controllers, (std::vector<std::string>{"pid-p", "broken"}));
  for (const SampleResult& s : r.samples) {
    EXPECT_TRUE(s.outcomes[0].ok);
    EXPECT_FALSE(s.outcomes[1].ok);
    EXPECT_TRUE(Contains(s.outcomes[1].reason, "returned a non-finite wrench at t = 0 s"));
  }
  const MonteCarloSummary sum = Summarize(r);
  EXPECT_EQ(sum.controllers[1].ok, 0);
  EXPECT_EQ(sum.controllers[1].failed, 4);
  for (const MetricSummary& m : sum.controllers[1].metrics) {
    EXPECT_EQ(m.count, 0);
    EXPECT_TRUE(std::isnan(m.median));  // missing, which the reports write as "-" or an empty cell
  }
}

TEST(Quantile, HandComputedType7) {
  // R: quantile(c(1, 2, 3, 4), c(0, .05, .25, .5, .95, 1), type = 7) = 1, 1.15, 1.75, 2.5, 3.85, 4.
  const std::vector<double> x{1, 2, 3, 4};
  EXPECT_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_NEAR(Quantile(x, 0.05), 1.15, 1e-15);
  EXPECT_NEAR(Quantile(x, 0.25), 1.75, 1e-15);
  EXPECT_EQ(Quantile(x, 0.5), 2.5);
  EXPECT_NEAR(Quantile(x, 0.95), 3.85, 1e-15);
  EXPECT_EQ(Quantile(x, 1.0), 4.0);
  // Five values: h = 4 p lands on order statistics at the quartiles.
  const std::vector<double> y{10, 20, 30, 40, 50};
  EXPECT_EQ(Quantile(y, 0.25), 20.0);
  EXPECT_EQ(Quantile(y, 0.75), 40.0);
  EXPECT_NEAR(Quantile(y, 0.05), 12.0, 1e-12);
  EXPECT_NEAR(Quantile(y, 0.95), 48.0, 1e-12);
  EXPECT_EQ(Quantile({7.0}, 0.95), 7.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
  // "Never settled" (+inf) sorts last: interpolating towards it gives inf, never NaN.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Quantile({1.0, 2.0, inf}, 0.5), 2.0);
  EXPECT_EQ(Quantile({1.0, 2.0, inf}, 0.75), inf);
  EXPECT_EQ(Quantile({1.0, 2.0, inf}, 0.25), 1.5);
  EXPECT_EQ(Quantile({1.0, inf, inf}, 0.75), inf);
  EXPECT_THROW(Quantile(x, 1.5), std::invalid_argument);
}

TEST(Summarize, CountsOnlyOkSamplesAndSkipsMissingValues) {
  MonteCarloResult r;
  r.controllers = {"a"};
  const auto iae = static_cast<std::size_t>(Metric("x_iae"));
  const auto settle = static_cast<std::size_t>(Metric("z_settling_time_s"));
  for (const double v : {4.0, 1.0, 3.0, 2.0, 100.0}) {
    SampleResult s;
    ControllerOutcome oc;
    oc.ok = v != 100.0;  // the last one failed: its value must not count
    oc.metrics = MissingMetrics();
    oc.metrics[iae] = v;
    if (v == 2.0) oc.metrics[settle] = 8.0;  // present on one sample only
    s.outcomes.push_back(oc);
    r.samples.push_back(s);
  }
  const MonteCarloSummary sum = Summarize(r);
  ASSERT_EQ(sum.controllers.size(), 1u);
  const ControllerSummary& c = sum.controllers[0];
  EXPECT_EQ(c.ok, 4);
  EXPECT_EQ(c.failed, 1);
  EXPECT_EQ(c.metrics[iae].count, 4);
  EXPECT_EQ(c.metrics[iae].median, 2.5);
  EXPECT_NEAR(c.metrics[iae].q05, 1.15, 1e-15);
  EXPECT_NEAR(c.metrics[iae].q95, 3.85, 1e-15);
  EXPECT_EQ(c.metrics[settle].count, 1);
  EXPECT_EQ(c.metrics[settle].median, 8.0);
  EXPECT_EQ(c.metrics[static_cast<std::size_t>(Metric("effort_abs"))].count, 0);
}

TEST(ExtractMetrics, ColumnsMapToTheirFields) {
  ClosedLoopMetrics m;
  for (int i = 0; i < 6; ++i) {
    DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
    d.iae = 10 * i + 1;
    d.ise = 10 * i + 2;
    d.itae = 10 * i + 3;
    d.error_2norm = 10 * i + 4;
    d.settling_time_s = 10 * i + 5;
    d.overshoot_pct = 10 * i + 6;
    d.has_step = i != 2;  // z without a step
  }
  m.dof[1].settling_time_s = std::numeric_limits<double>::infinity();
  m.position_iae = 101;
  m.position_error_2norm = 102;
  m.position_error_final = 103;
  m.effort_abs = 104;
  m.effort_sq = 105;
  m.time_saturated_s = 106;
  m.max_abs_roll = 107;
  m.max_abs_pitch = 108;
  const MetricValues v = ExtractMetrics(m);
  auto at = [&](const char* name) { return v[static_cast<std::size_t>(Metric(name))]; };
  EXPECT_EQ(at("x_iae"), 1);
  EXPECT_EQ(at("y_ise"), 12);
  EXPECT_EQ(at("z_itae"), 23);
  EXPECT_EQ(at("x_error_2norm"), 4);
  EXPECT_EQ(at("position_iae"), 101);
  EXPECT_EQ(at("position_error_2norm"), 102);
  EXPECT_EQ(at("position_error_final"), 103);
  EXPECT_EQ(at("x_settling_time_s"), 5);
  EXPECT_TRUE(std::isinf(at("y_settling_time_s")));
  EXPECT_TRUE(std::isnan(at("z_settling_time_s")));  // no step: missing
  EXPECT_EQ(at("psi_settling_time_s"), 55);
  EXPECT_EQ(at("x_overshoot_pct"), 6);
  EXPECT_TRUE(std::isnan(at("z_overshoot_pct")));
  EXPECT_EQ(at("effort_abs"), 104);
  EXPECT_EQ(at("effort_sq"), 105);
  EXPECT_EQ(at("time_saturated_s"), 106);
  EXPECT_EQ(at("max_abs_roll"), 107);
  EXPECT_EQ(at("max_abs_pitch"), 108);
}

// RunMetrics replaces ComputeMetrics in the study for speed; it must give the same bits.
TEST(RunMetrics, EqualsComputeMetricsBitForBit) {
  const Model m = MakeModel(BenchmarkVehicle());
  const Allocator a(m, AllocationMethod::PseudoInverse);
  struct Case {
    const char* name;
    const char* controller;
    ClosedLoopScenario sc;
  };
  std::vector<Case> cases;
  ClosedLoopScenario book = BookTaskScenario();
  book.duration_s = 60.0;
  cases.push_back({"book task, settles", "pid-p", book});
  ClosedLoopScenario current = book;
  current.duration_s = 30.0;
  current.environment.current_ned_m_s = Vec3(0.2, 0.1, 0.0);
  cases.push_back({"current, never settles", "pd-gravity", current});
  ClosedLoopScenario path = book;
  path.duration_s = 40.0;
  path.reference = ReferenceTrajectory::Waypoints(Vec6::Zero(),
                                                  {{(Vec6() << 1, 0.5, 0.3, 0, 0, 0.8).finished(), 2.0},
                                                   {(Vec6() << 2, 1, 0, 0, 0, -0.5).finished(), 0.0}},
                                                  PathLimits{});
  cases.push_back({"waypoints", "backstepping", path});
  ClosedLoopScenario offset = book;
  offset.initial_state << 0.3, -0.2, 0.4, 0.05, -0.05, 2.9, 0.1, 0, 0, 0, 0, 0.05;  // steps in z, psi
  offset.noise_std.head<6>().setConstant(2e-3);
  cases.push_back({"offset start with noise", "pid-p", offset});
  ClosedLoopScenario one = book;
  one.duration_s = 0.005;  // a single logged sample
  cases.push_back({"one sample", "pid-p", one});
  for (const Case& c : cases) {
    const auto controller = MakeController(c.controller, m);
    const ClosedLoopResult r = RunClosedLoop(m, *controller, a, c.sc);
    const MetricValues expected = ExtractMetrics(ComputeMetrics(r, c.sc.control_period_s));
    const MetricValues got = RunMetrics(r, c.sc.control_period_s);
    for (int i = 0; i < kMonteCarloMetricCount; ++i) {
      const auto u = static_cast<std::size_t>(i);
      EXPECT_EQ(std::memcmp(&expected[u], &got[u], sizeof(double)), 0)
          << c.name << ": " << MonteCarloMetrics()[u].name << " " << expected[u] << " vs " << got[u];
    }
  }
}

TEST(MonteCarlo, ProgressRunsOnTheCallingThreadAndMayCancel) {
  MonteCarloOptions o = Short(2.0);
  o.samples = 20;
  o.threads = 2;
  const std::thread::id caller = std::this_thread::get_id();
  long last = 0;
  bool other_thread = false;
  RunMonteCarlo(o, [&](long done, long total) {
    other_thread |= std::this_thread::get_id() != caller;
    EXPECT_GT(done, last);
    EXPECT_EQ(total, 20);
    last = done;
  });
  EXPECT_FALSE(other_thread);
  EXPECT_EQ(last, 20);
  struct Cancelled {};
  EXPECT_THROW(RunMonteCarlo(o,
                             [](long done, long) {
                               if (done >= 3) throw Cancelled{};
                             }),
               Cancelled);
}

TEST(MonteCarlo, BadOptionsAreInputErrors) {
  MonteCarloOptions o = Short(1.0);
  o.samples = 0;
  EXPECT_TRUE(Contains(ErrorOf([&] { ValidateMonteCarloOptions(o); }), "samples: must be >= 1"));
  o.samples = 3;
  o.threads = 0;
  EXPECT_TRUE(Contains(ErrorOf([&] { ValidateMonteCarloOptions(o); }), "threads: must be >= 1"));
  o.threads = 1;
  o.batch = -2;
  EXPECT_TRUE(Contains(ErrorOf([&] { ValidateMonteCarloOptions(o); }), "batch: must be a lane count"));
  o.batch = kBatchAuto;
  o.controllers = {Spec("pid-p"), Spec("pid-p")};
  EXPECT_TRUE(Contains(ErrorOf([&] { RunMonteCarlo(o); }), "'pid-p' is listed twice"));
  o.controllers = {Spec("pid-q")};
  EXPECT_TRUE(Contains(ErrorOf([&] { RunMonteCarlo(o); }), "pid-q"));
  o.controllers = {Spec("pid-p")};
  o.uncertainty =
      UncertaintySpec{{{"linear_damping.r", Dist(DistributionKind::Uniform, SpreadKind::Relative, 0.3), ""}}};
  EXPECT_TRUE(Contains(ErrorOf([&] { RunMonteCarlo(o); }), "linear_damping.r: the centre is 0"));
}

// A stop request ends the study after the chunks that are running; the samples handed to the
// checkpoint before it, given back as `completed`, make a study equal to the uninterrupted one bit
// for bit, whatever the thread count and batching of either half.
TEST(MonteCarlo, AStopRequestCancelsAndTheCheckpointResumesBitForBit) {
  for (const long batch : {kBatchAuto, kBatchOff}) {
    for (const int threads : {1, 2}) {
      SCOPED_TRACE(::testing::Message() << "batch " << batch << ", " << threads << " threads");
      // Fifty chunks or more, so that the workers are still busy when the stop comes.
      MonteCarloOptions o = Short(2.0);
      o.samples = 200;
      o.batch = batch == kBatchAuto ? 4 : kBatchOff;
      o.controllers = {Spec("pid-p"), Spec("backstepping")};
      const MonteCarloResult full = RunMonteCarlo(o);

      std::atomic<bool> stop{false};
      std::vector<std::string> records;
      MonteCarloOptions first = o;
      first.threads = threads;
      first.stop = &stop;
      first.checkpoint = [&](const std::vector<const SampleResult*>& samples) {
        records.push_back(EncodeSamples(samples));
        if (records.size() == 2) stop = true;  // as a signal handler would, between two chunks
      };
      EXPECT_THROW(RunMonteCarlo(first), Cancelled);
      ASSERT_GE(records.size(), 2u);
      MonteCarloOptions second = o;
      second.threads = 3 - threads;
      for (const std::string& r : records)
        for (SampleResult& sample : DecodeSamples(r, "test")) second.completed.push_back(std::move(sample));
      ASSERT_LT(second.completed.size(), 200u) << "the stop came too late to test anything";
      long ran = 0;
      second.checkpoint = [&](const std::vector<const SampleResult*>& samples) {
        ran += static_cast<long>(samples.size());
      };
      EXPECT_TRUE(SameResults(full, RunMonteCarlo(second)));
      EXPECT_EQ(ran + static_cast<long>(second.completed.size()), 200) << "each sample ran once";
    }
  }
}

TEST(MonteCarlo, CompletedSamplesOfAnotherStudyAreRefused) {
  MonteCarloOptions o = Short(1.0);
  o.samples = 4;
  const MonteCarloResult r = RunMonteCarlo(o, 0, 2);
  MonteCarloOptions other = o;
  other.seed = 2;  // the samples' seeds no longer match
  other.completed = r.samples;
  EXPECT_TRUE(
      Contains(ErrorOf([&] { RunMonteCarlo(other); }), "completed sample 0: not a sample of this study"));
  MonteCarloOptions twice = o;
  twice.completed = {r.samples[0], r.samples[0]};
  EXPECT_THROW(RunMonteCarlo(twice), InputError);
  // A damaged record is bad input naming its source, never a crash.
  const std::string rec = EncodeSamples({&r.samples[0]});
  EXPECT_TRUE(Contains(ErrorOf([&] { DecodeSamples(rec.substr(0, rec.size() - 3), "j.bin"); }),
                       "j.bin: damaged record"));
}

class JournalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("rovbench_journal_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path() const { return (dir_ / "j.journal").string(); }
  std::filesystem::path dir_;
};

TEST_F(JournalTest, RecordsComeBackAndAnotherKeyIsRefusedNamingWhatDiffers) {
  const JournalKey key = {{"--samples", "40"}, {"--seed", "1"}};
  {
    Journal j(Path(), key, false);
    EXPECT_FALSE(j.resumed());
    j.Append("first");
    j.Append(std::string("with\0nul", 8));
  }
  EXPECT_EQ(CountJournalRecords(Path()), 2);
  {
    Journal j(Path(), key, true);
    EXPECT_TRUE(j.resumed());
    ASSERT_EQ(j.records().size(), 2u);
    EXPECT_EQ(j.records()[0], "first");
    EXPECT_EQ(j.records()[1], std::string("with\0nul", 8));
  }
  const std::string e = ErrorOf([&] { Journal(Path(), {{"--samples", "40"}, {"--seed", "2"}}, true); });
  EXPECT_TRUE(Contains(e, "--seed: '1' in the journal, '2' now")) << e;
  EXPECT_FALSE(Contains(e, "--samples")) << e;
  EXPECT_TRUE(Contains(ErrorOf([&] {
                         Journal(Path(), {{"--seed", "1"}}, true);
                       }),
                       "--samples: '40' in the journal, (not given) now"));
  // Without --resume a fresh journal replaces the old one.
  { Journal j(Path(), key, false); }
  EXPECT_EQ(CountJournalRecords(Path()), 0);
  // --resume without a journal starts one.
  std::filesystem::remove(Path());
  Journal fresh(Path(), key, true);
  EXPECT_FALSE(fresh.resumed());
  fresh.Remove();
  EXPECT_FALSE(std::filesystem::exists(Path()));
}

// A record cut short (the process killed while appending) is dropped with what follows it, and the
// next append continues after the last complete record.
TEST_F(JournalTest, ARecordCutShortIsDropped) {
  const JournalKey key = {{"k", "v"}};
  {
    Journal j(Path(), key, false);
    j.Append("kept");
    j.Append("cut short");
  }
  std::filesystem::resize_file(Path(), std::filesystem::file_size(Path()) - 3);
  EXPECT_EQ(CountJournalRecords(Path()), 1);
  {
    Journal j(Path(), key, true);
    ASSERT_EQ(j.records(), std::vector<std::string>{"kept"});
    j.Append("next");
  }
  Journal j(Path(), key, true);
  EXPECT_EQ(j.records(), (std::vector<std::string>{"kept", "next"}));
  std::ofstream(Path(), std::ios::binary) << "not a journal";
  EXPECT_TRUE(Contains(ErrorOf([&] { Journal(Path(), key, true); }), "not a rovbench journal"));
}

}  // namespace
}  // namespace rovbench
