// The plant and its integrators as the closed loop uses them: the right-hand side against the model's
// own equations, the zero-order hold of the commands, RK4 substeps, the choice of DOPRI5, and the
// seeding of the measurement noise.
#include "rovbench/sim/plant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/common/random.h"
#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::Near;

// Demands a wrench that changes at every sample, and records what it was shown.
class ScriptedController : public Controller {
 public:
  std::string name() const override { return "scripted"; }
  void Reset() override {
    times.clear();
    measured.clear();
  }
  Vec6 Update(double t, double /*dt*/, const Vec12& x, const Reference& /*ref*/) override {
    times.push_back(t);
    measured.push_back(x);
    const double k = static_cast<double>(times.size());
    return (Vec6() << 20.0 * std::sin(0.7 * k), 15.0 * std::cos(0.3 * k), 10.0, 0.0, 0.0, 2.0 * std::sin(k))
        .finished();
  }
  std::vector<double> times;
  std::vector<Vec12> measured;
};

class PlantTest : public ::testing::Test {
 protected:
  Model model_ = MakeModel(BenchmarkVehicle());
  Allocator allocator_{model_, AllocationMethod::PseudoInverse};
};

TEST_F(PlantTest, RightHandSideIsTheModelWithTheHeldWrench) {
  Environment env;
  env.current_ned_m_s << 0.1, -0.2, 0.05;
  env.disturbance.kind = Disturbance::Kind::Sinusoid;
  env.disturbance.frame = Disturbance::Frame::Earth;
  env.disturbance.amplitude << 5, 3, 1, 0, 0, 2;
  env.disturbance.frequency_rad_s = Vec6::Constant(0.5);
  Plant plant(model_, env);
  VecX u(6);
  u << 150, -20, 3, 4, -5, 6;  // the first beyond the +-100 V limit
  plant.HoldCommands(u);
  VecX expected_sat = u;
  expected_sat(0) = 100.0;
  EXPECT_EQ(plant.saturated_commands(), expected_sat);

  Vec12 x;
  x << 1, 2, 3, 0.1, -0.2, 0.3, 0.4, -0.1, 0.2, 0.05, -0.03, 0.02;
  const OdeState xs = plant.InitialState(x);
  OdeState dx(xs.size());
  plant(xs, dx, 2.5);
  const Vec6 tau =
      model_.thrust_map * expected_sat + DisturbanceBodyWrench(env.disturbance, 2.5, x.head<6>());
  const Vec12 expected = StateDerivative<double>(model_, x, tau, env.current_ned_m_s);
  // The same arithmetic in another order: 1e-12 relative.
  EXPECT_TRUE(Near(Eigen::Map<const Vec12>(dx.data()), expected, 1e-12, 1e-12));
  EXPECT_EQ(plant.evaluations(), 1);
}

TEST_F(PlantTest, EulerSingularityAndNonFiniteStatesStopTheRun) {
  Environment env;
  Plant plant(model_, env);
  Vec12 x = Vec12::Zero();
  x(4) = std::numbers::pi / 2 - 0.5 * kEulerMarginRad;
  OdeState xs = plant.InitialState(x), dx(xs.size());
  EXPECT_THROW(plant(xs, dx, 1.0), RunError);
  xs[7] = std::nan("");
  try {
    plant.CheckFinite(xs, 3.0);
    ADD_FAILURE() << "no RunError";
  } catch (const RunError& e) {
    EXPECT_TRUE(test::Contains(e.what(), "non-finite at t = 3 s (v = nan)")) << e.what();
  }
}

// Zero-order hold: the state at t_k+1 is the plant integrated from the state at t_k with the commands
// logged at t_k held over the period, and nothing else. Exact: the same steps in the same order.
TEST_F(PlantTest, ClosedLoopHoldsEachSampleCommandUntilTheNext) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 0.5;
  sc.control_period_s = 0.05;
  for (int substeps : {1, 3}) {
    sc.plant_substeps = substeps;
    ScriptedController c;
    const ClosedLoopResult r = RunClosedLoop(model_, c, allocator_, sc);
    ASSERT_EQ(r.samples(), 11);
    ASSERT_EQ(c.times.size(), 11u);
    Plant plant(model_, sc.environment);
    Rk4Integrator<> rk4;
    const double h = sc.control_period_s / substeps;
    for (int k = 0; k + 1 < r.samples(); ++k) {
      EXPECT_EQ(c.times[static_cast<std::size_t>(k)], r.t(k));
      OdeState x = plant.InitialState(r.states.col(k));
      plant.HoldCommands(r.commands.col(k));
      for (int s = 0; s < substeps; ++s) rk4.Step(plant, x, r.t(k) + s * h, h);
      EXPECT_EQ(Eigen::Map<const Vec12>(x.data()), Vec12(r.states.col(k + 1))) << "k = " << k;
    }
  }
}

// RK4 is fourth order: halving the step divides the error by about 16. 5 s of the book's task with
// the tuned PID-P; the reference is 64 substeps. The ratio bound (10) leaves room for the
// higher-order terms at the coarse steps.
TEST_F(PlantTest, SubstepsConvergeAtFourthOrder) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 5.0;
  sc.control_period_s = 0.1;
  auto final_state = [&](int substeps) {
    sc.plant_substeps = substeps;
    auto c = MakeController("pid-p", model_);
    const ClosedLoopResult r = RunClosedLoop(model_, *c, allocator_, sc);
    return Vec12(r.states.col(r.samples() - 1));
  };
  const Vec12 ref = final_state(64);
  const double e1 = (final_state(1) - ref).norm(), e2 = (final_state(2) - ref).norm();
  EXPECT_GT(e1, 0.0);
  EXPECT_GT(e1 / e2, 10.0) << e1 << " " << e2;
}

// DOPRI5 between samples and RK4 with fine substeps integrate the same held-input ODE: they agree to
// the tolerance asked of DOPRI5 (rtol 1e-9 over 10 s: 1e-6 m allows the error's growth over 100
// restarts).
TEST_F(PlantTest, Dopri5AndRk4AgreeOnTheSameLoop) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 10.0;
  sc.control_period_s = 0.1;
  sc.plant_substeps = 50;
  auto c = MakeController("pid-p", model_);
  const ClosedLoopResult rk = RunClosedLoop(model_, *c, allocator_, sc);
  sc.plant_solver.kind = SolverKind::Dopri5;
  sc.plant_solver.rtol = 1e-9;
  sc.plant_solver.atol = 1e-12;
  const ClosedLoopResult dp = RunClosedLoop(model_, *c, allocator_, sc);
  EXPECT_TRUE(Near(dp.states, rk.states, 1e-6));
  EXPECT_GT((rk.states.col(rk.samples() - 1).head<2>()).norm(), 0.5);  // it did move
  sc.plant_solver.rtol = 0.0;
  EXPECT_THROW(RunClosedLoop(model_, *c, allocator_, sc), InputError);
}

// The controller sees x_true + sigma .* n with n drawn by NormalGenerator(seed), 12 draws per sample
// in state order; the logged states are the true ones.
TEST_F(PlantTest, MeasurementNoiseIsTheSeededGenerator) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 0.3;
  sc.noise_std = Vec12::Constant(0.01);
  sc.noise_std(5) = 0.0;
  sc.noise_seed = 99;
  ScriptedController c;
  const ClosedLoopResult r = RunClosedLoop(model_, c, allocator_, sc);
  NormalGenerator g(99);
  for (int k = 0; k < r.samples(); ++k) {
    Vec12 expected = r.states.col(k);
    for (int i = 0; i < 12; ++i) expected(i) += sc.noise_std(i) * g();
    EXPECT_EQ(c.measured[static_cast<std::size_t>(k)], expected) << "k = " << k;
  }
  // The same seed gives the same run, another seed another one.
  ScriptedController c2, c3;
  EXPECT_EQ(RunClosedLoop(model_, c2, allocator_, sc).states, r.states);
  sc.noise_seed = 100;
  RunClosedLoop(model_, c3, allocator_, sc);
  EXPECT_NE(c3.measured[1], c.measured[1]);
}

TEST_F(PlantTest, ValidationNamesTheField) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.plant_substeps = kMaxPlantSubsteps + 1;
  EXPECT_TRUE(test::Contains(test::ErrorOf([&] { ValidateClosedLoopScenario(sc, "f.yaml"); }),
                             "f.yaml: plant_substeps"));
  sc = BookTaskScenario();
  sc.environment.disturbance.kind = Disturbance::Kind::Constant;
  sc.environment.disturbance.constant(2) = std::nan("");
  EXPECT_TRUE(test::Contains(test::ErrorOf([&] { ValidateClosedLoopScenario(sc, "f.yaml"); }),
                             "f.yaml: disturbance"));
}

}  // namespace
}  // namespace rovbench
