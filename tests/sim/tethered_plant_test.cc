// The tether inside the plant (sim/plant.h with sim/tether.h): the wrench it puts on the vehicle,
// the stiff step the integrators take, the closed loop on scenarios/tether.yaml, and the
// scenario's tether keys and reach check.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/plant.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Benchmark() {
  static const Model m = MakeModel(BenchmarkVehicle(), "benchmark");
  return m;
}

TetherParameters Umbilical() {
  TetherParameters t;
  t.length_m = 30.0;
  t.diameter_m = 0.02;
  t.wet_weight_N_m = 0.1;
  t.axial_stiffness_N = 3.0e5;
  t.damping_N_s = 75.0;
  t.anchor_ned_m = Vec3(-15.0, 0.0, -10.0);
  t.attachment_body_m = Vec3(0.0, 0.0, -0.2);
  return t;
}

TEST(TetheredPlant, TheTensionEntersAsAWrenchAtTheAttachmentPoint) {
  Environment env;
  env.tether = Umbilical();
  Plant plant(Benchmark(), env);
  ASSERT_NE(plant.tether(), nullptr);
  EXPECT_EQ(plant.layout().tether, 6 * 20);
  EXPECT_EQ(plant.ExtensionStateNames().front(), "tether1_x");
  EXPECT_EQ(plant.ExtensionStateNames().back(), "tether20_vz");
  // A taut start: the attachment point 30.3 m from the anchor puts the nodes on the straight line
  // (1 % strain, about 3000 N); compare the
  // plant's rigid-body derivative with the model's under the wrench [R' F; r_a x R' F].
  Vec12 x0 = Vec12::Zero();
  x0(5) = 0.3;  // a heading, so that the rotation matters
  const Mat3 R = RotationBodyToNed<double>(Vec3(x0.segment<3>(3)));
  const Vec3 anchor = Umbilical().anchor_ned_m;
  const Vec3 dir = Vec3(1.0, 0.2, 0.3).normalized();
  x0.head<3>() = anchor + 30.3 * dir - R * Umbilical().attachment_body_m;
  OdeState xs = plant.InitialState(x0), dx(xs.size());
  plant(xs, dx, 0.0);
  const Vec3 f = plant.TetherForce(xs, 0.0);
  // Taut and straight: the pull is along the cable towards the anchor, about EA * 1 % = 3000 N.
  EXPECT_NEAR(f.norm(), 3000.0, 30.0);
  EXPECT_GT(-f.normalized().dot(dir), 0.999);
  Vec6 tau = Vec6::Zero();
  const Vec3 fb = R.transpose() * f;
  tau.head<3>() = fb;
  tau.tail<3>() = Umbilical().attachment_body_m.cross(fb);
  const Vec12 expected = StateDerivative<double>(Benchmark(), x0, tau, Vec3::Zero());
  EXPECT_TRUE(test::Near(Eigen::Map<const Vec12>(dx.data()), expected, 1e-9, 1e-12));
  // The stable step bounds the integrators: 0.95 of it is below the 0.01 s control period.
  EXPECT_LT(plant.StableStep(), 0.01);
  EXPECT_GT(plant.StableStep(), 1e-3);
}

TEST(TetheredPlant, PidPStillReachesTheBookTargetOnTheUmbilical) {
  ControlScenario file = LoadControlScenario(std::string(ROVBENCH_SOURCE_DIR) + "/scenarios/tether.yaml", 6);
  file.scenario.duration_s = 120.0;
  ControllerSpec spec;
  spec.type = "pid-p";
  const auto c = MakeController(spec, Benchmark());
  const Allocator alloc(Benchmark(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(Benchmark(), *c, alloc, file.scenario);
  // The cable's drag and weight are small against the thrusters (a few newtons): the integral
  // action holds the target within 0.1 m at 120 s; the cable's nodes stay finite and below the
  // anchor's depth minus the length (they hang, they do not fly off).
  const Vec12 xf = r.states.rightCols<1>();
  EXPECT_LT(std::hypot(xf(0) - 2.0, xf(1) - 2.0), 0.1);
  EXPECT_LT(std::abs(xf(2)), 0.1);
  ASSERT_EQ(r.extension.rows(), 120);
  EXPECT_TRUE(r.extension.allFinite());
  for (int k = 0; k < 20; ++k) EXPECT_LT(r.extension(6 * k + 2, r.samples() - 1), 25.0);
}

TEST(TetheredPlant, ScenarioKeysAndTheReachCheck) {
  const std::string base =
      "tether:\n  length_m: 30\n  diameter_m: 0.02\n  wet_weight_N_m: 0.1\n  axial_stiffness_N: 3.0e5\n"
      "  anchor_ned_m: [-15, 0, -10]\n";
  const ControlScenario s = ControlScenarioFromYaml(base + "  nodes: 8\n", 6, "t.yaml");
  ASSERT_TRUE(s.scenario.environment.tether.has_value());
  EXPECT_EQ(s.scenario.environment.tether->nodes, 8);
  EXPECT_EQ(*s.scenario.environment.tether->wet_weight_N_m, 0.1);
  auto message = [](const std::string& text) {
    try {
      ControlScenarioFromYaml(text, 6, "t.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(base + "  nodes: 1\n").find("t.yaml:7: tether.nodes: must be an integer from 2"),
            std::string::npos)
      << message(base + "  nodes: 1\n");
  EXPECT_NE(message(base + "  axial_stiffness_N: -1\n").find("key given twice"), std::string::npos);
  const std::string shorter =
      "tether:\n  length_m: 10\n  diameter_m: 0.02\n  wet_weight_N_m: 0.1\n"
      "  axial_stiffness_N: 3.0e5\n  anchor_ned_m: [-15, 0, -10]\n";
  EXPECT_NE(message(shorter).find("t.yaml:2: tether.length_m: 10 m is shorter than the 18.0278 m"),
            std::string::npos)
      << message(shorter);
  EXPECT_NE(message("tether:\n  length_m: 30\n  diameter_m: 0.02\n  axial_stiffness_N: 3.0e5\n")
                .find("exactly one of"),
            std::string::npos);
}

}  // namespace
}  // namespace rovbench
