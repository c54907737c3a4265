// The book's claim of Sect. 4.6, checked on the shipped scenario: under a current, the decentralised
// MPC's two-norm of the position error against the other controllers (docs/control.md reports it).
#include <gtest/gtest.h>

#include <map>

#include "rovbench/control/factory.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"

namespace rovbench {
namespace {

TEST(BookClaim, DecentralisedMpcUnderACurrent) {
  static const Model model = MakeModel(BenchmarkVehicle());
  const ControlScenario file =
      LoadControlScenario(std::string(ROVBENCH_SOURCE_DIR) + "/scenarios/current_disturbance.yaml", 6);
  ASSERT_GE(file.controllers.size(), 5u);
  const Allocator alloc(model, file.allocation);
  std::map<std::string, ClosedLoopMetrics> m;
  for (const ControllerSpec& spec : file.controllers) {
    const auto c = MakeController(spec, model);
    m[ControllerLabel(spec)] = ComputeMetrics(RunClosedLoop(model, *c, alloc, file.scenario), 0.01);
  }
  const double mpc = m.at("mpc").position_error_2norm;
  // What the runs show (measured: mpc 3.94, mpc-central 3.33, pid-p 3.86, fuzzy 5.38, the book's
  // PID-P gains 66.7 m s^0.5): the decentralised MPC beats the fuzzy controller and the book's PI-P
  // gains clearly, ties with the tuned PID-P cascade (within 5 %), and the centralised MPC beats all.
  EXPECT_LT(mpc, 0.8 * m.at("fuzzy").position_error_2norm);
  EXPECT_LT(mpc, 0.1 * m.at("pid-p-book").position_error_2norm);
  EXPECT_NEAR(mpc / m.at("pid-p").position_error_2norm, 1.0, 0.05);
  for (const auto& [label, metrics] : m) {
    if (label != "mpc-central") {
      EXPECT_LE(m.at("mpc-central").position_error_2norm, metrics.position_error_2norm) << label;
    }
  }
  // Where the MPC does win against PID-P: the integral of the error and the settling time.
  EXPECT_LT(m.at("mpc").position_iae, 0.7 * m.at("pid-p").position_iae);
  EXPECT_LT(m.at("mpc").dof[0].settling_time_s, 0.5 * m.at("pid-p").dof[0].settling_time_s);
  EXPECT_LT(m.at("mpc").position_error_final, 1e-3);  // offset-free in the current
}

}  // namespace
}  // namespace rovbench
