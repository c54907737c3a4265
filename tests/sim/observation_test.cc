// What the controller sees in closed loop: the true state, the noisy state, or the navigation
// filter's estimate from the sensors (docs/navigation.md); and the scenario file's observation key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Benchmark() {
  static const Model m = MakeModel(BenchmarkVehicle(), "benchmark");
  return m;
}

ClosedLoopResult RunPidP(const ClosedLoopScenario& sc) {
  ControllerSpec spec;
  spec.type = "pid-p";
  const auto c = MakeController(spec, Benchmark());
  const Allocator alloc(Benchmark(), AllocationMethod::PseudoInverse);
  return RunClosedLoop(Benchmark(), *c, alloc, sc);
}

TEST(Observation, PidPReachesTheBookTargetOnTheEkfEstimate) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 150.0;
  sc.observation = Observation::SensorsEkf;  // the book's DVL, IMU and depth, noisy, no position fix
  const ClosedLoopResult r = RunPidP(sc);
  ASSERT_EQ(r.estimate.rows(), 12);
  const Vec12 xf = r.states.rightCols<1>();
  // Dead reckoning from a 5 Hz DVL with 0.005 m/s noise drifts by about 0.005 sqrt(0.2 s * 150 s) =
  // 0.03 m (1 sigma) in x and y; the controller holds the estimate on target, so the truth is
  // within 0.15 m (5 sigma) of it, and depth and attitude, measured directly, much closer.
  EXPECT_LT(std::hypot(xf(0) - 2.0, xf(1) - 2.0), 0.15);
  EXPECT_LT(std::abs(xf(2)), 0.02);
  EXPECT_LT(r.states.bottomRows(9).rightCols(100).topRows(3).cwiseAbs().maxCoeff(), 0.02);
  // The estimate follows the truth: position within 0.15 m throughout, and the filter is not
  // overconfident: the mean NEES over the run stays below the 99.9 % point of chi2(12) (32.9).
  EXPECT_LT((r.estimate.topRows(2) - r.states.topRows(2)).cwiseAbs().maxCoeff(), 0.15);
  EXPECT_LT(r.nees.mean(), 32.9);
  // Seeded: the same run again is identical; another seed differs.
  EXPECT_EQ(RunPidP(sc).states, r.states);
  sc.noise_seed = 2;
  EXPECT_NE(RunPidP(sc).states, r.states);
}

TEST(Observation, StateWithNoiseIsTheNoisyStateAsBefore) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 20.0;
  sc.noise_std.head<3>().setConstant(0.01);
  const ClosedLoopResult legacy = RunPidP(sc);
  sc.observation = Observation::NoisyState;
  EXPECT_EQ(RunPidP(sc).states, legacy.states);
  EXPECT_EQ(legacy.estimate.size(), 0);
}

TEST(Observation, ScenarioKeys) {
  const ControlScenario a = ControlScenarioFromYaml("observation: sensors+ekf\n", 6, "o.yaml");
  EXPECT_EQ(a.scenario.observation, Observation::SensorsEkf);
  const ControlScenario b = ControlScenarioFromYaml(
      "observation:\n  mode: sensors+ekf\n  sensors:\n    dvl: {rate_hz: 10, noise_std: 0.01}\n"
      "    position_fix: {enabled: true, rate_hz: 1, noise_std: [0.1, 0.1, 0.2]}\n"
      "  filter: {force_noise_intensity: [2, 2, 2, 0.1, 0.1, 0.1]}\n"
      "  initial_estimate: [0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n",
      6, "o.yaml");
  EXPECT_EQ(b.scenario.sensors.dvl.rate_hz, 10.0);
  EXPECT_EQ(b.scenario.sensors.dvl.noise_std, Vec3::Constant(0.01));
  EXPECT_TRUE(b.scenario.sensors.position_fix.enabled);
  EXPECT_EQ(b.scenario.sensors.position_fix.noise_std(2), 0.2);
  EXPECT_EQ(b.scenario.filter.force_noise_intensity(0), 2.0);
  ASSERT_TRUE(b.scenario.initial_estimate.has_value());
  EXPECT_EQ((*b.scenario.initial_estimate)(0), 0.5);
  const ControlScenario c =
      ControlScenarioFromYaml("noise: {std: [0.01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}\n", 6, "o.yaml");
  EXPECT_EQ(c.scenario.observation, Observation::NoisyState);
  auto message = [](const std::string& text) {
    try {
      ControlScenarioFromYaml(text, 6, "o.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("observation: noisy_state\n").find("noisy_state needs noise.std"), std::string::npos);
  EXPECT_NE(message("observation: telepathy\n").find("o.yaml:1"), std::string::npos);
  EXPECT_NE(
      message("observation:\n  mode: sensors+ekf\n  sensors:\n    dvl: {rate_hz: -1}\n").find("dvl.rate_hz"),
      std::string::npos);
  // A 3 Hz DVL does not land on the 100 Hz controller's samples.
  EXPECT_NE(message("observation:\n  mode: sensors+ekf\n  sensors:\n    dvl: {rate_hz: 3}\n").find("o.yaml:"),
            std::string::npos);
  EXPECT_NE(message("observation:\n  mode: state\n  filter: {}\n").find("sensors+ekf only"),
            std::string::npos);
  EXPECT_NE(message("observation: sensors+ekf\nnoise: {std: [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}\n")
                .find("give no noise.std"),
            std::string::npos);
}

}  // namespace
}  // namespace rovbench
