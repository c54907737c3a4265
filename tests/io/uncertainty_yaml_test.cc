// Uncertainty files: every form of entry, the shipped example, and errors that name file, line and key.
#include "rovbench/io/uncertainty_yaml.h"

#include <gtest/gtest.h>

#include <fstream>

#include "rovbench/common/errors.h"
#include "rovbench/study/montecarlo.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::Contains;
using test::ErrorOf;

const UncertainParameter& Find(const UncertaintySpec& s, const std::string& name) {
  for (const UncertainParameter& p : s.parameters) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no entry " + name);
}

TEST(UncertaintyYaml, ReadsEveryForm) {
  const UncertaintySpec s = UncertaintyFromYaml(R"(added_mass: {relative_uniform: 0.3}
linear_damping.u: {absolute_normal: 0.5}
quadratic_damping.r: {relative_truncated_normal: 0.1, truncate_sigmas: 1.5}
current.speed_m_s: {absolute_truncated_normal: 0.05, centre: 0.2}
current.direction_rad: {absolute_uniform: 3.14}
initial_state.psi: {relative_normal: 0.2, centre: 1}
)",
                                                "u.yaml");
  ASSERT_EQ(s.parameters.size(), 6u);
  const UncertainParameter& am = Find(s, "added_mass");
  EXPECT_EQ(am.distribution.kind, DistributionKind::Uniform);
  EXPECT_EQ(am.distribution.spread_kind, SpreadKind::Relative);
  EXPECT_EQ(am.distribution.spread, 0.3);
  EXPECT_FALSE(am.distribution.centre.has_value());
  EXPECT_EQ(am.where, "u.yaml:1");
  const UncertainParameter& ld = Find(s, "linear_damping.u");
  EXPECT_EQ(ld.distribution.kind, DistributionKind::Normal);
  EXPECT_EQ(ld.distribution.spread_kind, SpreadKind::Absolute);
  EXPECT_EQ(ld.where, "u.yaml:2");
  const UncertainParameter& qd = Find(s, "quadratic_damping.r");
  EXPECT_EQ(qd.distribution.kind, DistributionKind::TruncatedNormal);
  EXPECT_EQ(qd.distribution.truncate_sigmas, 1.5);
  const UncertainParameter& cs = Find(s, "current.speed_m_s");
  EXPECT_EQ(cs.distribution.truncate_sigmas, 2.0);  // the default
  EXPECT_EQ(cs.distribution.centre.value(), 0.2);
  EXPECT_EQ(Find(s, "initial_state.psi").distribution.kind, DistributionKind::Normal);
}

TEST(UncertaintyYaml, TheDefaultWrittenOutDrawsTheSame) {
  const UncertaintySpec file = UncertaintyFromYaml(
      "added_mass: {relative_uniform: 0.3}\nlinear_damping: {relative_uniform: 0.3}\n"
      "quadratic_damping: {relative_uniform: 0.3}\n");
  const ClosedLoopScenario sc = BookTaskScenario();
  std::mt19937_64 a(3), b(3);
  EXPECT_EQ(Draw(file, BenchmarkVehicle(), sc, a).values,
            Draw(DefaultUncertainty(), BenchmarkVehicle(), sc, b).values);
}

TEST(UncertaintyYaml, TheShippedExampleLoadsAndResolves) {
  const std::string path = std::string(ROVBENCH_SOURCE_DIR) + "/examples/montecarlo/uncertainty.yaml";
  const UncertaintySpec s = LoadUncertainty(path);
  const auto params = ResolveUncertainty(s, BenchmarkVehicle(), BookTaskScenario());
  std::vector<std::string> names;
  for (const ResolvedParameter& p : params) names.push_back(p.name);
  // 13 added-mass and damping entries, then the current and the heading.
  ASSERT_EQ(names.size(), 16u);
  EXPECT_EQ(names[5], "added_mass.r");
  EXPECT_EQ(params[5].distribution.kind, DistributionKind::TruncatedNormal);  // the override
  EXPECT_EQ(names[13], "current.speed_m_s");
  EXPECT_EQ(names[14], "current.direction_rad");
  EXPECT_EQ(names[15], "initial_state.psi");
  std::mt19937_64 rng(1);
  for (int i = 0; i < 500; ++i) {
    const DrawnSample d = Draw(params, BenchmarkVehicle(), BookTaskScenario(), rng);
    ASSERT_TRUE(d.rejection.empty()) << d.rejection;
    const double speed = d.scenario.environment.current_ned_m_s.head<2>().norm();
    EXPECT_GE(speed, 0.1 - 1e-12);
    EXPECT_LE(speed, 0.3 + 1e-12);
    EXPECT_LE(std::abs(d.scenario.initial_state(5)), 0.2);
  }
}

void ExpectError(const std::string& text, std::initializer_list<std::string> fragments) {
  const std::string e = ErrorOf([&] { UncertaintyFromYaml(text, "u.yaml"); });
  for (const std::string& f : fragments) EXPECT_TRUE(Contains(e, f)) << "for:\n" << text;
}

TEST(UncertaintyYaml, ErrorsNameFileLineAndKey) {
  ExpectError("added_mass: {relative_uniform: 0.3}\nadded_mas.u: {relative_uniform: 0.1}\n",
              {"u.yaml:2", "added_mas.u: unknown parameter"});
  ExpectError("added_mass.u: {relative_uniform: 0.1, absolute_normal: 2}\n",
              {"u.yaml:1", "added_mass.u: give exactly one distribution"});
  ExpectError("added_mass.u: {}\n", {"u.yaml:1", "give exactly one distribution"});
  ExpectError("\n\nadded_mass.u: {relative_uniform: -0.1}\n",
              {"u.yaml:3", "added_mass.u.relative_uniform: the spread must be >= 0"});
  ExpectError("added_mass.u: {relative_uniform: lots}\n", {"u.yaml:1", "'lots' is not a number"});
  ExpectError("added_mass.u: {relative_uniform: 0.1, truncate_sigmas: 2}\n",
              {"added_mass.u.truncate_sigmas: applies to a truncated normal only"});
  ExpectError("added_mass.u: {relative_truncated_normal: 0.1, truncate_sigmas: 0}\n",
              {"added_mass.u.truncate_sigmas: must be in (0, 10]"});
  ExpectError("damping: {relative_uniform: 0.1}\n", {"u.yaml:1", "damping: unknown parameter"});
  ExpectError("added_mass: {relative_uniform: 0.1, centre: 3}\n",
              {"added_mass.centre: a group takes no centre"});
  ExpectError("added_mass.u: {relative_uniform: 0.1, spread: 3}\n", {"added_mass.u.spread: unknown key"});
  ExpectError("added_mass.u: 0.3\n", {"u.yaml:1", "added_mass.u: expected a map of keys"});
  ExpectError("- added_mass\n", {"u.yaml", "expected a YAML map"});
  ExpectError("added_mass.u: {relative_uniform: 0.1\n", {"u.yaml:", "YAML syntax error"});
  ExpectError("added_mass: {relative_uniform: 0.1}\nadded_mass: {relative_uniform: 0.2}\n",
              {"u.yaml:2", "given twice"});
}

TEST(UncertaintyYaml, ChecksAgainstTheVehicleNameTheLine) {
  // The benchmark has no roll damping: the entry would do nothing, and the message points at line 2.
  const UncertaintySpec s = UncertaintyFromYaml(
      "added_mass: {relative_uniform: 0.3}\nlinear_damping.p: {relative_uniform: 0.3}\n", "u.yaml");
  EXPECT_TRUE(Contains(ErrorOf([&] { ResolveUncertainty(s, BenchmarkVehicle(), BookTaskScenario()); }),
                       "u.yaml:2: linear_damping.p: the centre is 0"));
  const UncertaintySpec wide =
      UncertaintyFromYaml("\nquadratic_damping: {relative_uniform: 1.5}\n", "w.yaml");
  EXPECT_TRUE(Contains(ErrorOf([&] { ResolveUncertainty(wide, BenchmarkVehicle(), BookTaskScenario()); }),
                       "w.yaml:2: quadratic_damping (quadratic_damping.u): the distribution reaches"));
}

TEST(UncertaintyYaml, UnreadableFileIsNamed) {
  EXPECT_TRUE(
      Contains(ErrorOf([] { LoadUncertainty("/nonexistent/u.yaml"); }), "/nonexistent/u.yaml: cannot open"));
  test::TempDir dir;
  std::ofstream(dir.Path("bad.yaml")) << "added_mass:\n  relative_uniform: 0.3\n  relative_normal: 0.1\n";
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadUncertainty(dir.Path("bad.yaml")); }), dir.Path("bad.yaml") + ":2"));
}

}  // namespace
}  // namespace rovbench
