#include "rovbench/io/scenario_yaml.h"

#include <gtest/gtest.h>

#include "rovbench/model/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

TEST(ScenarioYaml, ReadsEveryPart) {
  const Scenario s = ScenarioFromYaml(R"(
duration_s: 50
sample_time_s: 0.5
initial_state: [1, 2, 3, 0, 0, 0.5, 0.1, 0, 0, 0, 0, 0]
inputs:
  table:
    - [0, 0, 0, 2, 2, 0, 0]
    - [10, 1, 1, 0, 0, 0, 0]
  interpolation: linear
current_ned_m_s: [0.2, -0.1, 0]
disturbance:
  frame: earth
  sinusoid: {amplitude: [1, 0, 0, 0, 0, 0], frequency_rad_s: [0.5, 0, 0, 0, 0, 0]}
solver: {method: rk4, step_s: 0.02}
)",
                                      6, "s.yaml");
  EXPECT_EQ(s.duration_s, 50);
  EXPECT_EQ(s.sample_time_s, 0.5);
  EXPECT_EQ(s.initial_state(5), 0.5);
  ASSERT_EQ(s.inputs.times_s.size(), 2u);
  EXPECT_EQ(s.inputs.interpolation, InputSchedule::Interpolation::Linear);
  EXPECT_EQ(s.inputs.commands_V[1](0), 1.0);
  EXPECT_EQ(s.environment.current_ned_m_s(1), -0.1);
  EXPECT_EQ(s.environment.disturbance.kind, Disturbance::Kind::Sinusoid);
  EXPECT_EQ(s.environment.disturbance.frame, Disturbance::Frame::Earth);
  EXPECT_EQ(s.solver.kind, SolverKind::Rk4);
  EXPECT_EQ(s.solver.rk4_step_s, 0.02);
}

TEST(ScenarioYaml, StepsAndConstantInputs) {
  const Scenario a = ScenarioFromYaml("inputs: {constant_V: [0, 0, 2, 2, 0, 0]}\n", 6);
  EXPECT_EQ(a.inputs.At(100)(2), 2.0);
  EXPECT_EQ(a.duration_s, 300.0);  // defaults
  const Scenario b = ScenarioFromYaml(R"(
inputs:
  steps:
    - {t_s: 0, commands_V: [0, 0, 2, 2, 0, 0]}
    - {t_s: 100, commands_V: [0, 0, 0, 0, 0, 0]}
)",
                                      6);
  EXPECT_EQ(b.inputs.At(99.9)(2), 2.0);
  EXPECT_EQ(b.inputs.At(100)(2), 0.0);
}

void ExpectError(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    ScenarioFromYaml(text, 6, "s.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(ScenarioYaml, BadInputNamesFileLineAndKey) {
  ExpectError("duration_s: 10\nspeed: 3\n", {"s.yaml:2", "speed", "unknown key"});
  ExpectError("duration_s: -1\n", {"s.yaml", "duration_s", "positive"});
  ExpectError("duration_s: ten\n", {"s.yaml:1", "duration_s", "not a number"});
  ExpectError("inputs: {constant_V: [1, 2]}\n", {"s.yaml:1", "inputs.constant_V", "expected 6 numbers"});
  ExpectError("inputs:\n  table:\n    - [0, 1, 1, 1, 1, 1, 1]\n    - [0, 1, 1, 1, 1, 1, 1]\n",
              {"s.yaml:4", "strictly increasing"});
  ExpectError("inputs: {constant_V: [1, 1, 1, 1, 1, 1], table: [[0, 1, 1, 1, 1, 1, 1]]}\n", {"exactly one"});
  ExpectError("solver: {method: euler}\n", {"solver.method", "dopri5, rk4"});
  ExpectError("initial_state: [0, 0, 0, 0, 1.5707963, 0, 0, 0, 0, 0, 0, 0]\n",
              {"initial_state", "singularity"});
  ExpectError("disturbance: {frame: moon, constant: [0, 0, 0, 0, 0, 0]}\n", {"disturbance.frame"});
  ExpectError("current_ned_m_s: [1, 2]\n", {"current_ned_m_s", "expected 3"});
  ExpectError("duration_s: [1\n", {"s.yaml:", "YAML syntax error"});
}

}  // namespace
}  // namespace rovbench
