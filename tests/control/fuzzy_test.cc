// The fuzzy PD controller: the shipped rule bases, their surfaces, the failure modes of a bad rule
// base, and the book's task through the closed-loop harness.
#include "rovbench/control/fuzzy.h"

#include <fl/Headers.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <system_error>
#include <thread>

#include "rovbench/common/errors.h"
#include "rovbench/control/allocation.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"
#include "test_util.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// The book's task: from rest at the origin to x_d = y_d = 2 m, 100 Hz, pseudoinverse allocation.
ClosedLoopScenario BookTask(double duration = 300.0) {
  ClosedLoopScenario sc;
  sc.duration_s = duration;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  return sc;
}

ClosedLoopResult RunLoop(Controller& c, const ClosedLoopScenario& sc) {
  const Allocator a(Bench(), AllocationMethod::PseudoInverse);
  return RunClosedLoop(Bench(), c, a, sc);
}

// A fresh directory under the test temp dir for the files a test writes, removed when it goes out of scope.
struct Scratch {
  explicit Scratch(const std::string& name)
      : dir(fs::path(::testing::TempDir()) / ("rovbench_fuzzy_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
  fs::path dir;
};

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

fs::path WriteText(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

const std::string& ShippedSurge() {
  static const std::string text = ReadText(fs::path(DefaultFuzzyDir()) / "surge.fll");
  return text;
}

// The shipped surge file with one line replaced (the line must be there).
std::string Edited(const std::string& from, const std::string& to) {
  std::string s = ShippedSurge();
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// A rule base whose error terms leave (-0.5, 0.5) uncovered: nothing fires at error = 0.
constexpr const char* kGapFll = R"(# error terms with a gap in the middle
Engine: gap
InputVariable: error
  enabled: true
  range: -1.000 1.000
  lock-range: true
  term: N Trapezoid -2.000 -2.000 -1.000 -0.500
  term: P Trapezoid 0.500 1.000 2.000 2.000
InputVariable: rate
  enabled: true
  range: -1.000 1.000
  lock-range: true
  term: ANY Trapezoid -2.000 -2.000 2.000 2.000
OutputVariable: command
  enabled: true
  range: -1.000 1.000
  lock-range: false
  aggregation: UnboundedSum
  defuzzifier: Centroid 100
  default: nan
  lock-previous: false
  term: NEG Triangle -1.000 -0.500 0.000
  term: POS Triangle 0.000 0.500 1.000
RuleBlock: gap
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: none
  implication: AlgebraicProduct
  activation: General
  rule: if error is N and rate is ANY then command is NEG
  rule: if error is P and rate is ANY then command is POS
)";

constexpr int kControlled[] = {0, 1, 2, 5};

TEST(Fuzzy, EveryShippedRuleBaseLoadsAndIsReady) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(DefaultFuzzyDir())) {
    if (entry.path().extension() != ".fll") continue;
    names.insert(entry.path().filename().string());
    EXPECT_NO_THROW(CheckFuzzyRuleBase(entry.path().string())) << entry.path();
    std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromFile(entry.path().string()));
    std::string status;
    EXPECT_TRUE(engine->isReady(&status)) << entry.path() << ": " << status;
  }
  for (const char* f : {"surge.fll", "sway.fll", "heave.fll", "yaw.fll"}) EXPECT_EQ(names.count(f), 1u) << f;
}

TEST(Fuzzy, DefaultGainsControlSurgeSwayHeaveYawOnly) {
  const FuzzyGains g = FuzzyGains::Tuned(Bench());
  FuzzyController c(g);
  EXPECT_EQ(c.name(), "fuzzy");
  for (int i = 0; i < 6; ++i) EXPECT_EQ(c.controlled(i), i != 3 && i != 4) << i;
  // The rule of FuzzyGains::Tuned on the benchmark: 0.25 s velocity loops, heave capped by the thrusters.
  EXPECT_NEAR(g.output_scale(0), 95.392 * 0.2 / 0.25, 1e-9);
  EXPECT_NEAR(g.output_scale(2), 217.997 / 2 / 0.8332, 0.01);
  EXPECT_NEAR(g.output_scale(5), 6.993 * 0.2 / 0.25, 1e-3);
  EXPECT_THROW(c.Surface(3, 0.0, 0.0), InputError);
}

TEST(Fuzzy, PdSurfacesAreOddMonotoneAndZeroAtTheOrigin) {
  FuzzyController c(FuzzyGains::Tuned(Bench()));
  for (int dof : kControlled) {
    // f(0, 0) = 0 up to the rounding of the centroid's 100-term sum of x mu(x) (~1e-17).
    EXPECT_NEAR(c.Surface(dof, 0.0, 0.0), 0.0, 1e-12) << dof;
    // Odd: the terms and the table are mirror images, so f(-e, -r) and -f(e, r) differ only by the
    // rounding of the centroid sums (the midpoints are not exact mirrors in binary and are summed in
    // the opposite order): ~3e-15 measured. 1e-9 is far above that and far below what a wrong table
    // entry does (it moves the output by 0.1 or more).
    double worst_odd = 0.0;
    for (int i = 0; i <= 40; ++i) {
      for (int j = 0; j <= 40; ++j) {
        const double e = -1.0 + i / 20.0, r = -1.0 + j / 20.0;
        worst_odd = std::max(worst_odd, std::abs(c.Surface(dof, -e, -r) + c.Surface(dof, e, r)));
      }
    }
    EXPECT_LT(worst_odd, 1e-9) << dof;
    // Monotone non-decreasing along 201 points in each input at 21 fixed values of the other. Exact
    // for product-sum inference (a weighted mean of fixed centroids whose weights shift towards the
    // larger ones); the 1e-12 slack covers rounding (~5e-16 measured). Min-max inference would fail
    // here by 4e-3.
    double worst_e = 0.0, worst_r = 0.0;
    for (int k = 0; k <= 20; ++k) {
      const double fixed = -1.0 + k / 10.0;
      double prev_e = c.Surface(dof, -1.0, fixed), prev_r = c.Surface(dof, fixed, -1.0);
      for (int i = 1; i <= 200; ++i) {
        const double v = -1.0 + i / 100.0;
        const double fe = c.Surface(dof, v, fixed), fr = c.Surface(dof, fixed, v);
        worst_e = std::max(worst_e, prev_e - fe);
        worst_r = std::max(worst_r, prev_r - fr);
        prev_e = fe;
        prev_r = fr;
      }
    }
    EXPECT_LE(worst_e, 1e-12) << dof;
    EXPECT_LE(worst_r, 1e-12) << dof;
    // The saturated corners and the rules' centre line.
    EXPECT_NEAR(c.Surface(dof, 1.0, 1.0), 0.8332, 1e-12) << dof;
    EXPECT_NEAR(c.Surface(dof, 1.0, -1.0), 0.0, 1e-12) << dof;
    EXPECT_NEAR(c.Surface(dof, 0.5, 0.0), 0.5, 1e-12) << dof;
    // Inputs beyond the range are clamped, as in Update.
    EXPECT_EQ(c.Surface(dof, 7.0, -0.3), c.Surface(dof, 1.0, -0.3)) << dof;
  }
}

TEST(Fuzzy, UpdateScalesTheBodyFrameErrorAndTheRate) {
  const FuzzyGains g = FuzzyGains::Tuned(Bench());
  FuzzyController c(g);
  Vec12 x = Vec12::Zero();
  x(5) = 0.6;    // heading [rad]
  x(6) = 0.05;   // u [m/s]
  x(7) = -0.02;  // v [m/s]
  x(11) = 0.01;  // r [rad/s]
  Reference ref;
  ref.eta << 0.1, 0.05, 0.02, 0, 0, 0.65;
  // At a set-point the rate is -nu; the position error is rotated into the body frame.
  const double cp = std::cos(0.6), sp = std::sin(0.6);
  const double ex = cp * 0.1 + sp * 0.05, ey = -sp * 0.1 + cp * 0.05;
  const Vec6 tau = c.Update(0.0, 0.0, x, ref);  // dt = 0: no integral yet
  EXPECT_NEAR(tau(0), g.output_scale(0) * c.Surface(0, ex / g.error_scale(0), -0.05 / g.rate_scale(0)),
              1e-12);
  EXPECT_NEAR(tau(1), g.output_scale(1) * c.Surface(1, ey / g.error_scale(1), 0.02 / g.rate_scale(1)), 1e-12);
  EXPECT_NEAR(tau(2), g.output_scale(2) * c.Surface(2, 0.02 / g.error_scale(2), 0.0), 1e-12);
  EXPECT_NEAR(tau(5), g.output_scale(5) * c.Surface(5, 0.05 / g.error_scale(5), -0.01 / g.rate_scale(5)),
              1e-12);
  EXPECT_EQ(tau(3), 0.0);  // roll and pitch are not controlled
  EXPECT_EQ(tau(4), 0.0);
}

TEST(Fuzzy, NoRuleFiredIsARunErrorNeverANan) {
  const Scratch scratch("gap");
  const fs::path& dir = scratch.dir;
  FuzzyGains g = FuzzyGains::Tuned(Bench());
  g.rule_files[0] = WriteText(dir / "gap.fll", kGapFll).string();
  FuzzyController c(g);  // it loads: the gap is only found when an input falls into it
  EXPECT_NEAR(c.Surface(0, 0.8, 0.0), 0.5, 1e-12);
  try {
    c.Surface(0, 0.0, 0.3);
    ADD_FAILURE() << "no exception";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("no rule fired"), std::string::npos) << e.what();
  }
  // Through Update: the message names the degree of freedom, the file, the time and the inputs.
  Reference ref;
  try {
    c.Update(1.5, 0.01, Vec12::Zero(), ref);
    ADD_FAILURE() << "no exception";
  } catch (const RunError& e) {
    const std::string m = e.what();
    for (const std::string& part : {std::string("no rule fired"), std::string("surge"), g.rule_files[0],
                                    std::string("t = 1.5 s"), std::string("error = 0")}) {
      EXPECT_NE(m.find(part), std::string::npos) << part << " in: " << m;
    }
  }
  // A `default:` value in the file does not hide it: the aggregate is checked, not the value.
  g.rule_files[0] =
      WriteText(dir / "gap_default.fll",
                std::regex_replace(std::string(kGapFll), std::regex("default: nan"), "default: 0"))
          .string();
  FuzzyController c0(g);
  EXPECT_THROW(c0.Surface(0, 0.0, 0.0), RunError);
  // In the loop the run stops before the wrench reaches the thrusters: the vehicle leaves x = 0 under
  // `P`, and the run fails as soon as the surge error enters the gap.
  FuzzyController loop(g);
  try {
    RunLoop(loop, BookTask(60.0));
    ADD_FAILURE() << "no exception";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("no rule fired"), std::string::npos) << e.what();
  }
}

TEST(Fuzzy, BadRuleBasesAreInputErrorsNamingTheFile) {
  const Scratch scratch("bad");
  const fs::path& dir = scratch.dir;
  const struct {
    const char* file;
    std::string text;
    const char* reason;
  } cases[] = {
      {"garbage.fll", "Engine: x\nthis is not fll\n", "expected a colon"},
      {"term_type.fll", Edited("NS Triangle -1.000 -0.500 0.000", "NS Triangel -1.000 -0.500 0.000"),
       "Triangel"},
      {"number.fll", Edited("ZE Triangle -0.500 0.000 0.500", "ZE Triangle -0.500 zero 0.500"), "zero"},
      {"rule.fll", Edited("then command is NB\n", "then command is XX\n"), "XX"},
      {"no_defuzzifier.fll", Edited("defuzzifier: Centroid 100", "defuzzifier: none"), "not ready"},
      {"no_rate.fll", Edited("InputVariable: rate", "InputVariable: speed"), "'rate'"},
      {"no_command.fll", std::regex_replace(ShippedSurge(), std::regex("command"), "thrust"), "'command'"},
      {"range.fll",
       Edited("  lock-range: false\n  aggregation", "  lock-range: false\n  range: -2 2\n  aggregation"),
       "[-1, 1]"},
      {"no_rules.fll", std::regex_replace(ShippedSurge(), std::regex("  rule: [^\n]*\n"), ""),
       "has no rules"},
      {"disabled.fll", Edited("  enabled: true\n  conjunction", "  enabled: false\n  conjunction"),
       "no enabled rule"},
  };
  for (const auto& k : cases) {
    const std::string path = WriteText(dir / k.file, k.text).string();
    FuzzyGains g = FuzzyGains::Tuned(Bench());
    g.rule_files[5] = path;
    try {
      FuzzyController c(g);
      ADD_FAILURE() << k.file << ": no exception";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path), std::string::npos) << m;
      EXPECT_NE(m.find(k.reason), std::string::npos) << k.file << ": " << m;
    }
  }
  FuzzyGains g = FuzzyGains::Tuned(Bench());
  g.rule_files[1] = (dir / "missing.fll").string();
  try {
    FuzzyController c(g);
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.fll: cannot open"), std::string::npos) << e.what();
  }
  // Gains of a controlled degree of freedom are checked too.
  g = FuzzyGains::Tuned(Bench());
  g.error_scale(0) = 0.0;
  EXPECT_THROW(FuzzyController{g}, InputError);
  g = FuzzyGains::Tuned(Bench());
  g.integral_gain(2) = -1.0;
  EXPECT_THROW(FuzzyController{g}, InputError);
  g = FuzzyGains::Tuned(Bench());
  g.rate_scale(3) = 0.0;  // roll is not controlled: its scales are not used
  EXPECT_NO_THROW(FuzzyController{g});
}

TEST(Fuzzy, TheEnvironmentOverridesTheRuleDirectory) {
  const char* old = std::getenv("ROVBENCH_FUZZY_DIR");
  const std::string saved = old ? old : "";
  ::unsetenv("ROVBENCH_FUZZY_DIR");
  const std::string built_in = DefaultFuzzyDir();
  ::setenv("ROVBENCH_FUZZY_DIR", "/some/where", 1);
  EXPECT_EQ(DefaultFuzzyDir(), "/some/where");
  EXPECT_EQ(FuzzyGains::Tuned(Bench()).rule_files[0], "/some/where/surge.fll");
  ::setenv("ROVBENCH_FUZZY_DIR", "", 1);
  EXPECT_EQ(DefaultFuzzyDir(), built_in);  // empty means unset
  if (old) {
    ::setenv("ROVBENCH_FUZZY_DIR", saved.c_str(), 1);
  } else {
    ::unsetenv("ROVBENCH_FUZZY_DIR");
  }
}

TEST(Fuzzy, ReachesTheBooksTarget) {
  FuzzyController c(FuzzyGains::Tuned(Bench()));
  const ClosedLoopResult r = RunLoop(c, BookTask());
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  const Vec12 xf = r.states.rightCols<1>();
  // The project's common bound (2 cm; the runs end within 1e-6 m: with W = B nothing needs a steady
  // force), settled well inside the run, almost no overshoot, roll and pitch small, no saturation.
  EXPECT_NEAR(xf(0), 2.0, 0.02);
  EXPECT_NEAR(xf(1), 2.0, 0.02);
  EXPECT_NEAR(xf(2), 0.0, 0.02);
  EXPECT_NEAR(xf(5), 0.0, 0.01);
  EXPECT_LT(m.dof[0].settling_time_s, 30.0);
  EXPECT_LT(m.dof[1].settling_time_s, 30.0);
  EXPECT_LT(m.dof[0].overshoot_pct, 2.0);
  EXPECT_LT(m.dof[1].overshoot_pct, 2.0);
  EXPECT_LT(m.max_abs_roll, 0.1);
  EXPECT_LT(m.max_abs_pitch, 0.1);
  EXPECT_EQ(r.saturated_samples, 0);
}

TEST(Fuzzy, RunsAreDeterministicAcrossResetsCopiesAndThreads) {
  const ClosedLoopScenario sc = BookTask(30.0);
  FuzzyController a(FuzzyGains::Tuned(Bench()));
  const ClosedLoopResult first = RunLoop(a, sc);
  FuzzyController b(a);  // a copy of a used controller: its own engines, then reset
  b.Reset();
  a.Reset();
  ClosedLoopResult in_thread_a, in_thread_b;
  std::thread ta([&] { in_thread_a = RunLoop(a, sc); });
  std::thread tb([&] { in_thread_b = RunLoop(b, sc); });
  ta.join();
  tb.join();
  EXPECT_TRUE(first.states == in_thread_a.states);
  EXPECT_TRUE(first.states == in_thread_b.states);
  EXPECT_TRUE(first.tau_demand == in_thread_b.tau_demand);
}

}  // namespace
}  // namespace rovbench
