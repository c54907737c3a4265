#include "rovbench/io/scenario_yaml.h"

#include <gtest/gtest.h>

#include "rovbench/common/errors.h"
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

namespace rovbench {
namespace {

std::string ControlError(const std::string& text) {
  try {
    ControlScenarioFromYaml(text, 6, "c.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ControlScenarioYaml, ReadsEveryPart) {
  const ControlScenario c = ControlScenarioFromYaml(R"(
duration_s: 120
control_period_s: 0.02
plant_substeps: 2
initial_state: [0, 0, 0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0]
reference:
  waypoints:
    - {pose: {x: 3, z: 1}, hold_s: 5}
    - {pose: [3, 3, 1, 0, 0, 1.5]}
  limits: {speed_m_s: 0.2, acceleration_m_s2: 0.05}
current_ned_m_s: [0.1, 0, 0]
disturbance: {constant: [1, 0, 0, 0, 0, 0]}
noise: {std: [0.01, 0.01, 0.01, 0, 0, 0, 0, 0, 0, 0, 0, 0], seed: 42}
allocation: {method: weighted, weights: [1, 1, 2, 2, 1, 1]}
controllers:
  - {type: pid-p, preset: book, label: book}
  - type: pd-gravity
    gains: {kp: 2, kd: [1, 1, 1, 2, 2, 2]}
)",
                                                    6, "c.yaml");
  const ClosedLoopScenario& s = c.scenario;
  EXPECT_EQ(s.duration_s, 120);
  EXPECT_EQ(s.control_period_s, 0.02);
  EXPECT_EQ(s.plant_substeps, 2);
  EXPECT_EQ(s.initial_state(2), 0.5);
  EXPECT_EQ(s.reference.kind(), "waypoints");
  ASSERT_EQ(s.reference.corners().size(), 3u);
  EXPECT_EQ(s.reference.corners()[0](2), 0.5);  // the path starts at the initial pose
  EXPECT_EQ(s.reference.corners()[1](0), 3.0);
  EXPECT_EQ(s.reference.corners()[2](5), 1.5);
  EXPECT_EQ(s.reference.At(1e3).eta(1), 3.0);
  EXPECT_EQ(s.environment.current_ned_m_s(0), 0.1);
  EXPECT_EQ(s.environment.disturbance.kind, Disturbance::Kind::Constant);
  EXPECT_EQ(s.noise_std(0), 0.01);
  EXPECT_EQ(s.noise_seed, 42u);
  EXPECT_EQ(c.allocation, AllocationMethod::Weighted);
  EXPECT_EQ(c.allocation_weights(2), 2.0);
  ASSERT_EQ(c.controllers.size(), 2u);
  EXPECT_EQ(ControllerLabel(c.controllers[0]), "book");
  EXPECT_EQ(c.controllers[0].preset, "book");
  ASSERT_EQ(c.controllers[1].gains.size(), 2u);
  EXPECT_EQ(c.controllers[1].gains[0].first, "kp");
  EXPECT_EQ(c.controllers[1].gains[0].second.size(), 1);
  EXPECT_EQ(c.controllers[1].gains[1].second(5), 2.0);
}

TEST(ControlScenarioYaml, SetpointAndDecoupledReferences) {
  const ControlScenario a = ControlScenarioFromYaml("reference: {setpoint: {x: 2, y: 2}}\n", 6);
  EXPECT_EQ(a.scenario.reference.kind(), "setpoint");
  EXPECT_EQ(a.scenario.reference.final_pose(), (Vec6() << 2, 2, 0, 0, 0, 0).finished());
  const ControlScenario b =
      ControlScenarioFromYaml("reference: {decoupled: {target: {x: 2, y: 2, z: 1}, hold_s: 3}}\n", 6);
  EXPECT_EQ(b.scenario.reference.kind(), "decoupled");
  EXPECT_EQ(b.scenario.reference.final_pose()(2), 1.0);
  EXPECT_TRUE(b.controllers.empty());
}

TEST(ControlScenarioYaml, EveryShippedExampleLoads) {
  for (const char* name : {"book_task", "current_0p2", "decoupled_manoeuvre", "waypoints"}) {
    const std::string path = std::string(ROVBENCH_SOURCE_DIR) + "/examples/control/" + name + ".yaml";
    EXPECT_NO_THROW(LoadControlScenario(path, 6)) << path;
  }
  EXPECT_NO_THROW(
      LoadControlScenario(std::string(ROVBENCH_SOURCE_DIR) + "/scenarios/current_disturbance.yaml", 6));
}

TEST(ControlScenarioYaml, ErrorsNameTheLineAndKey) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"duration_s: 10\ncontrollers:\n  - {type: lqr}\n",
       "c.yaml:3: controllers[0].type: unknown controller 'lqr'"},
      {"controllers:\n  - {type: pid-p, preset: fast}\n",
       "c.yaml:2: controllers[0].preset: unknown preset 'fast'"},
      {"controllers:\n  - type: pd-gravity\n    gains:\n      ki: 1\n",
       "c.yaml:4: controllers[0].gains.ki: unknown gain 'ki' for controller 'pd-gravity'"},
      {"controllers:\n  - type: pd-gravity\n    gains: {kp: [1, 2]}\n", "controllers[0].gains.kp: gain 'kp'"},
      {"controllers:\n  - {type: pid-p}\n  - {type: pid-p}\n",
       "c.yaml:3: controllers[1]: a second controller labelled 'pid-p'"},
      {"reference: {setpoint: [1, 2, 3], waypoints: []}\n", "reference: give exactly one of"},
      {"reference:\n  setpoint: [1, 2, 3, 0, 0, 0]\n  limits: {speed_m_s: 1}\n",
       "reference: limits apply to waypoints and decoupled only"},
      {"reference:\n  waypoints:\n    - {pose: [1, 0, 0, 0, 0, 0]}\n  limits: {speed_m_s: -1}\n",
       "c.yaml:4: reference.limits.speed_m_s: must be positive"},
      {"reference: {setpoint: {x: 1, q: 2}}\n", "reference.setpoint.q: unknown key"},
      {"allocation: {method: pseudoinverse, weights: [1, 1, 1, 1, 1, 1]}\n",
       "allocation.weights: weights apply to the weighted method only"},
      {"allocation: {method: weighted, weights: [1, 1, 1]}\n", "allocation.weights"},
      {"noise: {std: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1]}\n",
       "noise.std: standard deviations must be >= 0"},
      {"noise: {seed: 1.5}\n", "noise.seed: must be a non-negative integer"},
      {"plant_substeps: 0\n", "plant_substeps: must be an integer from 1 to 1000"},
      {"control_period_s: 0\n", "c.yaml: control_period_s: must be a positive finite number"},
      {"setpoint: [2, 2, 0, 0, 0, 0]\n", "c.yaml:1: setpoint: unknown key"},
  };
  for (const Case& c : cases) {
    const std::string e = ControlError(c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "input:\n" << c.text << "error: " << e;
  }
}

}  // namespace
}  // namespace rovbench
