// Thruster faults in the plant and fault-aware allocation in the closed loop: each fault kind's
// effect on the thrust, the capability report, the check on the book's task in the 0.2 m/s
// current with thruster 5 lost mid-transient, and the scenario file's keys.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"
#include "rovbench/sim/plant.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Benchmark() {
  static const Model m = MakeModel(BenchmarkVehicle(), "benchmark");
  return m;
}

TEST(PlantFaults, EachKindActsOnTheThrust) {
  const Environment env;
  Plant plant(Benchmark(), env);
  const VecX u = (VecX(6) << 10, 20, 30, 40, 50, 60).finished();
  plant.HoldCommands(u);
  OdeState x = plant.InitialState(Vec12::Zero());
  plant.ApplyFault({.thruster = 0, .at_s = 0, .kind = ThrusterFault::Kind::Lost}, x);
  plant.ApplyFault({.thruster = 1, .at_s = 0, .kind = ThrusterFault::Kind::Stuck}, x);
  plant.ApplyFault({.thruster = 2, .at_s = 0, .kind = ThrusterFault::Kind::Degraded, .factor = 0.25}, x);
  EXPECT_FALSE(plant.ideal());
  plant.HoldCommands(VecX::Constant(6, -5.0));  // new commands: the stuck one keeps 20 N
  VecX f;
  plant.Thrust(x, &f);
  EXPECT_EQ(f, (VecX(6) << 0, 20, -1.25, -5, -5, -5).finished());
  // The wrench the rigid body sees is T f.
  OdeState dx(x.size());
  plant(x, dx, 0.0);
  const Vec12 expected = StateDerivative<double>(Benchmark(), Vec12::Zero(),
                                                 Vec6(Benchmark().vehicle.thruster_matrix * f), Vec3::Zero());
  EXPECT_TRUE(test::Near(Eigen::Map<const Vec12>(dx.data()), expected, 1e-15, 1e-15));
}

TEST(FaultAwareAllocation, LosingThrusterFiveLeavesRankFiveAndReportsTheLostDirection) {
  ThrusterHealth h = ThrusterHealth::Healthy(6);
  h.effectiveness(4) = 0.0;
  const Allocator a(Benchmark(), AllocationMethod::PseudoInverse, VecX(), h);
  const AllocationCapability& c = a.capability();
  EXPECT_EQ(c.rank, 5);
  // T5 is the only thruster besides T6 with surge; without it pure surge, sway and yaw are out of
  // reach (only combinations orthogonal to the lost direction remain); heave, roll, pitch stay.
  EXPECT_EQ(c.lost_dofs, (std::vector<int>{0, 1, 5}));
  ASSERT_EQ(c.uncontrollable.cols(), 1);
  // The lost direction is orthogonal to every remaining column.
  const Mat6X& t = Benchmark().thrust_map;
  for (int j = 0; j < 6; ++j) {
    if (j != 4) {
      EXPECT_NEAR(c.uncontrollable.col(0).dot(t.col(j)), 0.0, 1e-12) << j;
    }
  }
  // A demand inside the remaining range is met exactly with T5 commanded 0; the unreachable part
  // of any demand is its projection on the lost direction.
  const Vec6 inside = t.col(0) * 3.0 + t.col(5) * -2.0;
  const AllocationResult r = a.Allocate(inside);
  EXPECT_EQ(r.command_V(4), 0.0);
  EXPECT_TRUE(test::Near(r.delivered, inside, 1e-12));
  EXPECT_TRUE(r.unreachable.isZero(1e-12));
  // A pure surge demand is out of reach; with the default priorities the deficit falls on yaw (weight
  // 0.01): surge is delivered to 0.1 % while the yaw moment gives way.
  const Vec6 surge = (Vec6() << 10, 0, 0, 0, 0, 0).finished();
  const AllocationResult s = a.Allocate(surge);
  EXPECT_NEAR(s.delivered(0), 10.0, 0.01);
  EXPECT_GT(std::abs(s.unmet(5)), 1.0);
  EXPECT_TRUE(test::Near(s.unmet, s.unreachable, 1e-12));  // nothing saturated: all unmet is unreachable
  // The delivered wrench stays in the remaining range (orthogonal to the lost direction).
  EXPECT_NEAR(c.uncontrollable.col(0).dot(s.delivered), 0.0, 1e-12);
  // Equal priorities give the plain least-squares split: the residual is the projection on the
  // lost direction.
  const Allocator plain(Benchmark(), AllocationMethod::PseudoInverse, VecX(), h, Vec6::Ones());
  const Vec6 w = c.uncontrollable.col(0);
  EXPECT_TRUE(test::Near(plain.Allocate(surge).unreachable, Vec6(w * w.dot(surge)), 1e-12));
  EXPECT_NE(c.Describe().find("rank 5: pure surge, sway, yaw out of reach"), std::string::npos)
      << c.Describe();
}

TEST(FaultAwareAllocation, StuckThrusterIsSubtractedAndDegradedScaled) {
  for (AllocationMethod m :
       {AllocationMethod::PseudoInverse, AllocationMethod::Weighted, AllocationMethod::Constrained}) {
    ThrusterHealth h = ThrusterHealth::Healthy(6);
    h.effectiveness(2) = 0.0;
    h.fixed_thrust_N(2) = 15.0;  // T3 stuck at 15 N
    h.effectiveness(5) = 0.5;    // T6 at half thrust
    const Allocator a(Benchmark(), m, VecX(), h);
    EXPECT_EQ(a.capability().rank, 5);
    const Vec6 tau = (Vec6() << 5, -3, 20, 0, 0, 1).finished();
    const AllocationResult r = a.Allocate(tau);
    EXPECT_EQ(r.command_V(2), 0.0) << AllocationName(m);
    // What the plant delivers with those health figures is what the allocator reports.
    VecX thrust = r.command_V;
    thrust(2) = 15.0;
    thrust(5) *= 0.5;
    EXPECT_TRUE(test::Near(Vec6(Benchmark().vehicle.thruster_matrix * thrust), r.delivered, 1e-12))
        << AllocationName(m);
    // The unmet wrench is the unreachable one (no limit is near): the allocation is least squares.
    EXPECT_TRUE(test::Near(r.unmet, r.unreachable, 1e-9)) << AllocationName(m);
  }
}

// The check: the book's task in the 0.2 m/s north-east current, thruster 5 lost at 20 s.
ClosedLoopScenario FaultTask(bool aware) {
  ControlScenario file =
      LoadControlScenario(std::string(ROVBENCH_SOURCE_DIR) + "/scenarios/current_disturbance.yaml", 6);
  ClosedLoopScenario s = file.scenario;
  s.faults = {{.thruster = 4, .at_s = 20.0, .kind = ThrusterFault::Kind::Lost}};
  s.fault_aware = aware;
  s.detection_delay_s = 0.5;
  return s;
}

double PositionErrorAfter(const ClosedLoopResult& r, double t0, double dt) {
  double sum = 0.0;
  for (int k = 0; k < r.samples(); ++k) {
    if (r.t(k) < t0) continue;
    sum += (r.states.col(k).head<2>() - r.reference.col(k).head<2>()).norm() * dt;
  }
  return sum;
}

TEST(FaultAwareClosedLoop, PidPHoldsTheTargetWithThrusterFiveLost) {
  const Model& model = Benchmark();
  const Allocator alloc(model, AllocationMethod::PseudoInverse);
  ControllerSpec spec;
  spec.type = "pid-p";
  const auto c1 = MakeController(spec, model);
  const auto c2 = MakeController(spec, model);
  const ClosedLoopScenario aware_sc = FaultTask(true), blind_sc = FaultTask(false);
  const ClosedLoopResult aware = RunClosedLoop(model, *c1, alloc, aware_sc);
  const ClosedLoopResult blind = RunClosedLoop(model, *c2, alloc, blind_sc);
  const Vec12 xf = aware.states.rightCols<1>();
  // The figures: within 0.1 m of (2, 2) at the end, roll and pitch under 0.1 rad throughout.
  EXPECT_LT(std::hypot(xf(0) - 2.0, xf(1) - 2.0), 0.1);
  EXPECT_LT(aware.states.row(3).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_LT(aware.states.row(4).cwiseAbs().maxCoeff(), 0.1);
  // T5 is commanded 0 V once the allocator knows (20.5 s); the thrust log shows it gave nothing from 20 s.
  for (int k = 0; k < aware.samples(); ++k) {
    if (aware.t(k) >= 20.5 - 1e-9) {
      ASSERT_EQ(aware.commands(4, k), 0.0) << aware.t(k);
    }
    if (aware.t(k) >= 20.0 - 1e-9) {
      ASSERT_EQ(aware.thrust(4, k), 0.0) << aware.t(k);
    }
  }
  ASSERT_EQ(aware.events.size(), 2u);
  EXPECT_NE(aware.events[1].find("rank 5"), std::string::npos);
  // Without fault awareness the same run is measurably worse where it matters for a vehicle near
  // structures: its largest position error after the fault is at least 1.3 times the aware run's
  // (measured 0.325 m against 0.198 m), and it winds up the dead thruster: T5 is still commanded
  // over 10 V at the end (its integrators keep pushing a thruster that gives nothing) while the
  // aware allocator commands 0 V. Its integrated position error after the fault is about 12 % lower
  // (the wound-up integrators happen to hold the heading); docs/thrusters.md gives all figures.
  auto peak_after = [](const ClosedLoopResult& r, double t0) {
    double peak = 0.0;
    for (int k = 0; k < r.samples(); ++k) {
      if (r.t(k) >= t0)
        peak = std::max(peak, (r.states.col(k).head<2>() - r.reference.col(k).head<2>()).norm());
    }
    return peak;
  };
  EXPECT_GT(peak_after(blind, 20.0), 1.3 * peak_after(aware, 20.0));
  EXPECT_GT(std::abs(blind.commands(4, blind.samples() - 1)), 10.0);
  EXPECT_EQ(aware.commands(4, aware.samples() - 1), 0.0);
  RecordProperty("integrated_error_aware_m_s",
                 std::to_string(PositionErrorAfter(aware, 20.0, aware_sc.control_period_s)));
  RecordProperty("integrated_error_blind_m_s",
                 std::to_string(PositionErrorAfter(blind, 20.0, blind_sc.control_period_s)));
}

TEST(FaultScenario, KeysAreReadAndBadOnesNamed) {
  const ControlScenario s = ControlScenarioFromYaml(
      "faults:\n  - {thruster: 5, at_s: 20, kind: lost}\n  - {thruster: 2, at_s: 30, kind: degraded, factor: "
      "0.5}\n"
      "allocation: {method: constrained, fault_aware: true, detection_delay_s: 0.5}\n",
      6, "f.yaml");
  ASSERT_EQ(s.scenario.faults.size(), 2u);
  EXPECT_EQ(s.scenario.faults[0].thruster, 4);
  EXPECT_EQ(s.scenario.faults[1].kind, ThrusterFault::Kind::Degraded);
  EXPECT_EQ(s.scenario.faults[1].factor, 0.5);
  EXPECT_TRUE(s.scenario.fault_aware);
  EXPECT_EQ(s.scenario.detection_delay_s, 0.5);
  auto message = [](const std::string& text) {
    try {
      ControlScenarioFromYaml(text, 6, "f.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("faults:\n  - {thruster: 7, at_s: 1, kind: lost}\n").find("f.yaml:2"), std::string::npos);
  EXPECT_NE(message("faults:\n  - {thruster: 7, at_s: 1, kind: lost}\n").find("from 1 to 6"),
            std::string::npos);
  EXPECT_NE(message("faults:\n  - {thruster: 1, at_s: -1, kind: lost}\n").find("at_s: must be >= 0"),
            std::string::npos);
  EXPECT_NE(message("faults:\n  - {thruster: 1, at_s: 1, kind: degraded, factor: 2}\n")
                .find("factor: must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(message("faults:\n  - {thruster: 1, at_s: 1, kind: broken}\n").find("kind"), std::string::npos);
  EXPECT_NE(message("allocation: {detection_delay_s: 1}\n").find("fault_aware: true only"),
            std::string::npos);
  EXPECT_NE(message("faults:\n  - {thruster: 1, at_s: 1, kind: lost, at_s: 2}\n").find("at_s"),
            std::string::npos);
}

}  // namespace
}  // namespace rovbench
