#include "rovbench/suite/suite.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>

#include "rovbench/common/errors.h"
#include "rovbench/io/scorecard.h"
#include "rovbench/io/suite_yaml.h"
#include "rovbench/model/vehicle.h"
#include "test_util.h"

namespace rovbench {
namespace {

int M(SuiteMetric m) { return static_cast<int>(m); }
double Get(const SuiteMetricValues& v, SuiteMetric m) { return v[static_cast<std::size_t>(m)]; }

// A log of N samples at spacing Ts with a constant position error `e` along x (reference at e, the
// vehicle at 0) and heading error `h`.
ClosedLoopResult ConstantErrorLog(int N, double Ts, double e, double h) {
  ClosedLoopResult r;
  r.t.resize(N);
  r.states = MatX::Zero(12, N);
  r.reference = MatX::Zero(6, N);
  r.commands = MatX::Constant(6, N, -2.0);
  for (int k = 0; k < N; ++k) {
    r.t(k) = k * Ts;
    r.reference(0, k) = e;
    r.reference(5, k) = h;
  }
  r.states(3, N / 2) = -0.25;  // one sample of roll
  r.saturated_samples = 3;
  return r;
}

TEST(SuiteMetrics, ConstantErrorsGiveTheirClosedForms) {
  // 101 samples over 10 s: trapezoidal integrals of constants are exact (to rounding).
  const ClosedLoopResult r = ConstantErrorLog(101, 0.1, 0.2, 0.1);
  const SuiteMetricValues m = ComputeSuiteMetrics(r, 0.1);
  EXPECT_NEAR(Get(m, SuiteMetric::PositionIae), 0.2 * 10, 1e-12);
  EXPECT_NEAR(Get(m, SuiteMetric::PositionIse), 0.04 * 10, 1e-12);
  EXPECT_NEAR(Get(m, SuiteMetric::PositionItae), 0.2 * 50, 1e-11);  // int_0^10 t dt = 50
  EXPECT_NEAR(Get(m, SuiteMetric::PositionRms), 0.2, 1e-12);
  EXPECT_NEAR(Get(m, SuiteMetric::PositionMax), 0.2, 1e-15);
  EXPECT_NEAR(Get(m, SuiteMetric::PositionFinal), 0.2, 1e-15);
  EXPECT_NEAR(Get(m, SuiteMetric::PositionSteadyState), 0.2, 1e-15);
  EXPECT_TRUE(std::isinf(Get(m, SuiteMetric::PositionSettling)));  // 0.2 m never within 0.05 m
  EXPECT_NEAR(Get(m, SuiteMetric::HeadingIae), 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(Get(m, SuiteMetric::HeadingSettling)));
  // Effort: 6 thrusters at |-2| V held over 100 intervals of 0.1 s.
  EXPECT_NEAR(Get(m, SuiteMetric::Effort), 6 * 2.0 * 10, 1e-10);
  EXPECT_NEAR(Get(m, SuiteMetric::TimeSaturated), 0.3, 1e-15);
  EXPECT_DOUBLE_EQ(Get(m, SuiteMetric::MaxRoll), 0.25);
  EXPECT_DOUBLE_EQ(Get(m, SuiteMetric::MaxPitch), 0.0);
}

TEST(SuiteMetrics, SettlingIsTheSampleAfterTheLastOutsideTheBand) {
  ClosedLoopResult r = ConstantErrorLog(101, 0.1, 0.0, 0.0);
  for (int k = 0; k <= 40; ++k) r.reference(0, k) = 1.0 - k * 0.024;  // 1 m down to 0.04 m at k = 40
  const SuiteMetricValues m = ComputeSuiteMetrics(r, 0.1, SettleBands{0.05, 0.05});
  // k = 39 has 0.064 m > 0.05, k = 40 has 0.04 m: settled from t_40 = 4 s.
  EXPECT_NEAR(Get(m, SuiteMetric::PositionSettling), 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(Get(m, SuiteMetric::HeadingSettling), 0.0);  // never outside
}

TEST(SuiteScore, IsBoundedMonotoneAndHalfAtTheReference) {
  EXPECT_DOUBLE_EQ(MetricScore(0.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(MetricScore(2.0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(MetricScore(6.0, 2.0), 0.25);
  EXPECT_EQ(MetricScore(std::numeric_limits<double>::infinity(), 2.0), 0.0);
  EXPECT_EQ(MetricScore(std::numeric_limits<double>::quiet_NaN(), 2.0), 0.0);
  double last = 1.0;
  for (double m = 0.01; m < 100; m *= 1.7) {
    const double s = MetricScore(m, 1.0);
    EXPECT_LT(s, last);
    EXPECT_GT(s, 0.0);
    last = s;
  }
}

// A controller that returns NaN from t >= 1 s: its runs must fail as results, not as exceptions.
class NanAfterOneSecond : public Controller {
 public:
  std::string name() const override { return "nan-after-1s"; }
  void Reset() override {}
  Vec6 Update(double t, double, const Vec12&, const Reference&) override {
    return t >= 1.0 ? Vec6::Constant(std::numeric_limits<double>::quiet_NaN()) : Vec6::Zero();
  }
};

ControllerSpec NanSpec() {
  ControllerType t;
  t.name = "nan-after-1s";
  t.origin = "test";
  t.make = [](const ControllerSpec&, const Model&) { return std::make_unique<NanAfterOneSecond>(); };
  ControllerSpec s;
  s.type = "nan-after-1s";
  s.custom = std::make_shared<const ControllerType>(t);
  return s;
}

// A small suite: a set-point, a family of 4 and a station keeping, each short.
Suite SmallSuite() {
  Suite s;
  s.source = "small";
  s.vehicle = BenchmarkVehicle();
  s.content_hash = "sha256:test";
  SuiteScenario a;
  a.name = "step";
  a.task.scenario = BookTaskScenario();
  a.task.scenario.duration_s = 30;
  a.criteria = {{M(SuiteMetric::MaxRoll), 0.3}};
  a.reference = {{M(SuiteMetric::PositionIae), 20.0}, {M(SuiteMetric::Effort), 500.0}};
  SuiteScenario b = a;
  b.name = "family";
  b.weight = 2;
  b.family = SuiteFamily{4, 5, DefaultUncertainty(), 0.5};
  SuiteScenario c = a;
  c.name = "tight";
  c.criteria = {{M(SuiteMetric::PositionFinal), 1e-6}};  // nobody gets there in 30 s
  s.scenarios = {a, b, c};
  return s;
}

TEST(RunSuite, ScoresFollowTheDefinitionAndDoNotDependOnThreads) {
  const Suite suite = SmallSuite();
  ControllerSpec pid;
  const ControllerIdentity id{"pid-p", "built-in", "pid-p", "tuned", {}, ""};
  SuiteRunOptions one;
  one.threads = 1;
  SuiteRunOptions two = one;
  two.threads = 2;
  const SuiteResult r1 = RunSuite(suite, pid, id, one);
  const SuiteResult r2 = RunSuite(suite, pid, id, two);
  EXPECT_EQ(ScorecardJson(r1.scorecard), ScorecardJson(r2.scorecard));
  const Scorecard& c = r1.scorecard;
  ASSERT_EQ(c.scenarios.size(), 3u);
  const ScenarioScore& step = c.scenarios[0];
  EXPECT_TRUE(step.success) << step.failure;
  const double expected = 100.0 * 0.5 *
                          (MetricScore(Get(step.metrics, SuiteMetric::PositionIae), 20.0) +
                           MetricScore(Get(step.metrics, SuiteMetric::Effort), 500.0));
  EXPECT_DOUBLE_EQ(step.score, expected);
  const ScenarioScore& fam = c.scenarios[1];
  EXPECT_EQ(fam.samples, 4);
  EXPECT_EQ(fam.succeeded, 4);
  EXPECT_DOUBLE_EQ(fam.success_rate, 1.0);
  EXPECT_LE(Get(fam.metrics, SuiteMetric::PositionIae), Get(fam.p95, SuiteMetric::PositionIae));
  const ScenarioScore& tight = c.scenarios[2];
  EXPECT_FALSE(tight.success);
  EXPECT_EQ(tight.score, 0.0);
  EXPECT_NE(tight.failure.find("position_final"), std::string::npos) << tight.failure;
  EXPECT_DOUBLE_EQ(c.score, (1 * step.score + 2 * fam.score + 1 * tight.score) / 4.0);
  // The logs: the run and the PID-P baseline of each scenario.
  ASSERT_EQ(r1.logs.size(), 3u);
  // Kept every 0.1 s (log_period_s): 30 s at 100 Hz is 3001 samples, 301 of them kept.
  EXPECT_EQ(r1.logs[0].run.samples(), 301);
  EXPECT_NEAR(r1.logs[0].run.t(1), 0.1, 1e-12);
  EXPECT_EQ(r1.logs[1].more_samples.size(), 3u);  // the family's samples 1..3
  ASSERT_TRUE(r1.logs[0].baseline.has_value());
  // The baseline of a PID-P run is the same run.
  EXPECT_EQ(r1.logs[0].baseline->states, r1.logs[0].run.states);
}

// A stop request ends the suite after the running runs; the records handed to the checkpoint before
// it, given back as `completed`, give the uninterrupted scorecard and logs bit for bit (timing aside).
TEST(RunSuite, AStopRequestCancelsAndTheCheckpointResumesBitForBit) {
  // Twenty more runs, so that the workers are still busy when the stop comes.
  Suite suite = SmallSuite();
  for (int k = 0; k < 10; ++k) {
    SuiteScenario more = suite.scenarios[0];
    more.name = "step" + std::to_string(k);
    suite.scenarios.push_back(more);
  }
  ControllerSpec pid;
  const ControllerIdentity id{"pid-p", "built-in", "pid-p", "tuned", {}, ""};
  for (const bool batch : {true, false}) {
    for (const int threads : {1, 2}) {
      SCOPED_TRACE(::testing::Message() << "batch " << batch << ", " << threads << " threads");
      SuiteRunOptions o;
      o.batch = batch;
      const SuiteResult full = RunSuite(suite, pid, id, o);
      std::atomic<bool> stop{false};
      SuiteRunOptions first = o;
      first.threads = threads;
      first.stop = &stop;
      std::vector<std::string> records;
      first.checkpoint = [&](const std::string& r) {
        records.push_back(r);
        stop = true;  // as a signal handler would, after the first batch of runs
      };
      EXPECT_THROW(RunSuite(suite, pid, id, first), Cancelled);
      ASSERT_FALSE(records.empty());
      SuiteRunOptions second = o;
      second.threads = 3 - threads;
      second.completed = records;
      long calls = 0;
      second.checkpoint = [&](const std::string&) { ++calls; };
      const SuiteResult resumed = RunSuite(suite, pid, id, second);
      EXPECT_GT(calls, 0) << "the first part must not have run everything";
      EXPECT_EQ(ScorecardJson(full.scorecard), ScorecardJson(resumed.scorecard));
      ASSERT_EQ(full.logs.size(), resumed.logs.size());
      for (std::size_t i = 0; i < full.logs.size(); ++i) {
        EXPECT_EQ(full.logs[i].run.states, resumed.logs[i].run.states) << i;
        EXPECT_EQ(full.logs[i].run.commands, resumed.logs[i].run.commands) << i;
        ASSERT_EQ(full.logs[i].more_samples.size(), resumed.logs[i].more_samples.size());
        for (std::size_t k = 0; k < full.logs[i].more_samples.size(); ++k)
          EXPECT_EQ(full.logs[i].more_samples[k].states, resumed.logs[i].more_samples[k].states) << i << k;
        ASSERT_EQ(full.logs[i].baseline.has_value(), resumed.logs[i].baseline.has_value());
      }
    }
  }
  // A damaged record is bad input, not a crash.
  SuiteRunOptions bad;
  bad.completed = {"garbage"};
  EXPECT_THROW(RunSuite(suite, pid, id, bad), InputError);
}

TEST(RunSuite, AFailingControllerIsAResultWithItsTime) {
  SuiteRunOptions o;
  o.baseline = false;
  const SuiteResult r = RunSuite(SmallSuite(), NanSpec(), ControllerIdentity{}, o);
  for (const ScenarioScore& s : r.scorecard.scenarios) {
    EXPECT_FALSE(s.success) << s.name;
    EXPECT_EQ(s.score, 0.0);
    EXPECT_NE(s.failure.find("t = 1 s"), std::string::npos) << s.failure;
    EXPECT_TRUE(std::isnan(Get(s.metrics, SuiteMetric::PositionIae)));
  }
  EXPECT_EQ(r.scorecard.score, 0.0);
  // The JSON writes the missing metrics as null.
  EXPECT_NE(ScorecardJson(r.scorecard).find("\"position_iae\": null"), std::string::npos);
}

TEST(RunSuite, BadSuitesAreInputErrors) {
  Suite s = SmallSuite();
  s.scenarios[1].name = "step";
  EXPECT_THROW(RunSuite(s, ControllerSpec{}, {}), InputError);
  s = SmallSuite();
  s.scenarios[0].reference.clear();
  EXPECT_THROW(ValidateSuite(s), InputError);
  s = SmallSuite();
  s.scenarios[0].weight = 0;
  EXPECT_THROW(ValidateSuite(s), InputError);
  s = SmallSuite();
  s.scenarios[0].plant_vehicle = BenchmarkVehicle();
  s.scenarios[0].plant_vehicle->command_max_V.setConstant(50);
  EXPECT_THROW(ValidateSuite(s), InputError);
  ControllerSpec unknown;
  unknown.type = "no-such-controller";
  EXPECT_THROW(RunSuite(SmallSuite(), unknown, {}), InputError);
  EXPECT_THROW(SelectScenarios(SmallSuite(), {"nope"}), InputError);
  EXPECT_EQ(SelectScenarios(SmallSuite(), {"tight", "step"}).scenarios.size(), 2u);
}

TEST(SuiteFile, V1LoadsWithEveryScenarioTheIssueNames) {
  const Suite s = LoadSuite(std::string(ROVBENCH_SOURCE_DIR) + "/suites/rovbench-v1.yaml");
  EXPECT_EQ(s.name, "rovbench");
  EXPECT_EQ(s.version, 1);
  EXPECT_EQ(s.content_hash.rfind("sha256:", 0), 0u);
  EXPECT_EQ(s.content_hash.size(), 7u + 64u);
  std::vector<std::string> names;
  for (const SuiteScenario& sc : s.scenarios) names.push_back(sc.name);
  for (const char* n : {"book_task", "current_north", "current_east", "current_south", "current_west",
                        "decoupled_manoeuvre", "depth_step", "heading_step", "lawnmower_survey",
                        "station_keeping_waves", "measurement_noise", "sensors_ekf", "uncertain_vehicles",
                        "thruster_dynamics", "lost_thruster", "tether_current", "heavy_vehicle"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  // The same file hashes the same.
  EXPECT_EQ(LoadSuite(std::string(ROVBENCH_SOURCE_DIR) + "/suites/rovbench-v1.yaml").content_hash,
            s.content_hash);
}

// v1's reference values are typed in the suite file (they must not move with the code), and
// docs/suite.md says where they came from: the tuned PID-P's metrics on v1 rounded to two significant
// figures, with floors. This recomputes them, and the docs' worked example, from a run.
TEST(SuiteFile, V1ReferenceValuesAreThePidPMetricsRounded) {
  const Suite suite = LoadSuite(std::string(ROVBENCH_SOURCE_DIR) + "/suites/rovbench-v1.yaml");
  SuiteRunOptions o;
  o.threads = 2;
  o.baseline = false;
  o.keep_logs = false;
  const SuiteResult r = RunSuite(suite, ControllerSpec{}, ControllerIdentity{}, o);
  const std::map<std::string, double> floors = {
      {"position_steady_state", 0.01}, {"heading_iae", 0.1},     {"heading_rms", 0.01},   {"max_roll", 0.01},
      {"position_max", 0.01},          {"position_settling", 1}, {"heading_settling", 1}, {"effort", 10},
      {"position_rms", 0.01},          {"position_iae", 0.1}};
  auto round2 = [](double x) {
    const double e = std::pow(10.0, std::floor(std::log10(std::abs(x))) - 1);
    return std::round(x / e) * e;
  };
  for (std::size_t i = 0; i < suite.scenarios.size(); ++i) {
    const ScenarioScore& sc = r.scorecard.scenarios[i];
    EXPECT_TRUE(sc.success) << sc.name << ": " << sc.failure;
    for (const auto& [m, ref] : suite.scenarios[i].reference) {
      const std::string name = SuiteMetrics()[static_cast<std::size_t>(m)].name;
      ASSERT_EQ(floors.count(name), 1u) << name;
      const double expected = std::max(round2(sc.metrics[static_cast<std::size_t>(m)]), floors.at(name));
      EXPECT_NEAR(ref, expected, 1e-9 * expected) << sc.name << "." << name;
    }
  }
  // docs/suite.md's worked example: book_task scores 62.7 (to its one decimal).
  EXPECT_EQ(r.scorecard.scenarios[0].name, "book_task");
  EXPECT_NEAR(r.scorecard.scenarios[0].score, 62.7, 0.05);
  EXPECT_NEAR(r.scorecard.score, 59.6, 0.05);  // the leaderboard's and the docs' pid-p figure
}

TEST(SuiteFile, ErrorsNameTheFileLineAndKey) {
  test::TempDir dir;
  auto write = [&](const std::string& text) {
    std::ofstream(dir.Path("s.yaml")) << text;
    return dir.Path("s.yaml");
  };
  const std::string head = "suite: t\nversion: 1\nscenarios:\n  - name: a\n    scenario: {duration_s: 5}\n";
  auto message = [&](const std::string& text) -> std::string {
    try {
      LoadSuite(write(text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message(head + "    reference: {position_iae: 1}\n    colour: red\n").find("colour"),
            std::string::npos);
  const std::string bad_metric = message(head + "    reference: {position_iea: 1}\n");
  EXPECT_NE(bad_metric.find("s.yaml:6"), std::string::npos) << bad_metric;
  EXPECT_NE(bad_metric.find("position_iea"), std::string::npos) << bad_metric;
  EXPECT_NE(message(head + "    reference: {position_iae: 1}\n    reference: {effort: 1}\n").find("twice"),
            std::string::npos);
  EXPECT_NE(message(head + "    reference: {position_iae: -1}\n").find("positive"), std::string::npos);
  EXPECT_NE(message(head + "    reference: {position_iae: 1}\n    plant_vehicle: nowhere.yaml\n")
                .find("nowhere.yaml"),
            std::string::npos);
  const std::string scenario_key = message(
      "suite: t\nversion: 1\nscenarios:\n  - name: a\n    scenario: {duration_s: 5, wind: 3}\n"
      "    reference: {position_iae: 1}\n");
  EXPECT_NE(scenario_key.find("s.yaml:5"), std::string::npos) << scenario_key;
  EXPECT_NE(scenario_key.find("wind"), std::string::npos) << scenario_key;
  // A file the suite names is part of its hash.
  std::filesystem::copy_file(std::string(ROVBENCH_SOURCE_DIR) + "/vehicles/chin2020_heavy_2pct.yaml",
                             dir.Path("v.yaml"));
  const std::string path = write(head + "    reference: {position_iae: 1}\n    plant_vehicle: v.yaml\n");
  const std::string h1 = LoadSuite(path).content_hash;
  std::ofstream(dir.Path("v.yaml"), std::ios::app) << "# a comment\n";
  EXPECT_NE(LoadSuite(path).content_hash, h1);
}

TEST(Scorecard, JsonReadsBackAndTheLeaderboardRanks) {
  Scorecard a;
  a.suite = "rovbench";
  a.suite_hash = "sha256:1";
  a.rovbench_version = "0.1.0";
  a.controller = {"ctl-a", "built-in", "pid-p", "tuned", {{"inner_kp", Vec6::Constant(2.0)}}, ""};
  ScenarioScore s;
  s.name = "x";
  s.success = true;
  s.score = 40;
  s.metrics.fill(0.5);
  s.metrics[static_cast<std::size_t>(M(SuiteMetric::PositionSettling))] =
      std::numeric_limits<double>::infinity();
  s.metrics[static_cast<std::size_t>(M(SuiteMetric::Effort))] = std::numeric_limits<double>::quiet_NaN();
  a.scenarios = {s};
  a.score = 40;
  test::TempDir dir;
  std::ofstream(dir.Path("a.json")) << ScorecardJson(a);
  const Scorecard back = ReadScorecard(dir.Path("a.json"));
  EXPECT_EQ(ScorecardJson(back).substr(0, 200), ScorecardJson(a).substr(0, 200));
  EXPECT_TRUE(std::isinf(Get(back.scenarios[0].metrics, SuiteMetric::PositionSettling)));
  EXPECT_TRUE(std::isnan(Get(back.scenarios[0].metrics, SuiteMetric::Effort)));
  Scorecard b = a;
  b.controller.label = "ctl-b";
  b.score = 60;
  const std::string board = Leaderboard({{"a", a}, {"b", b}}, LeaderboardFormat::Csv);
  EXPECT_LT(board.find("ctl-b"), board.find("ctl-a")) << board;
  EXPECT_NE(board.find("1,ctl-b,built-in,60,1/1,40.0"), std::string::npos) << board;
  Scorecard other = b;
  other.controller.label = "ctl-c";
  other.suite_hash = "sha256:2";
  EXPECT_THROW(Leaderboard({{"a", a}, {"c", other}}, LeaderboardFormat::Text), InputError);
  EXPECT_THROW(Leaderboard({{"a", a}, {"a2", a}}, LeaderboardFormat::Text), InputError);
  std::ofstream(dir.Path("bad.json")) << "{\"schema\": \"rovbench-scorecard\", \"schema_version\": 7}";
  EXPECT_THROW(ReadScorecard(dir.Path("bad.json")), InputError);
}

}  // namespace
}  // namespace rovbench
