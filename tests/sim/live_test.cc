// The live simulation behind `rovbench live`: the same plant as the closed-loop harness, sticks that
// push the way they say, a dead-man, and commands that cannot carry a non-finite number.
#include "rovbench/sim/live.h"

#include <gtest/gtest.h>

#include <limits>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::Contains;
using test::ErrorOf;
using test::Near;

Vec6 Axis(int i, double value = 1.0) {
  Vec6 a = Vec6::Zero();
  a(i) = value;
  return a;
}

// Holds the axes, re-sent every 0.1 s as the page does, for `seconds`.
void Hold(LiveSimulation& sim, const Vec6& axes, double seconds) {
  for (double t = 0.0; t < seconds - 1e-9; t += 0.1) {
    sim.SetAxes(axes);
    sim.Advance(0.1);
  }
}

class LiveTest : public ::testing::Test {
 protected:
  Model model_ = MakeModel(BenchmarkVehicle());
};

TEST_F(LiveTest, EachStickMovesTheVehicleTheWayItSays) {
  // Surge forward goes north at psi = 0, sway right goes east, heave + goes down, yaw + turns
  // right; 3 s is long enough to move well clear of zero and short enough that the vehicle has not
  // turned off the axis (the cross-coupled motion stays below a third of the commanded one).
  struct Case {
    int axis;
    int moved;  // state index that must grow
  } cases[] = {{0, 0}, {1, 1}, {2, 2}, {5, 5}};
  for (const Case& c : cases) {
    LiveSimulation sim(model_, nullptr, {});
    Hold(sim, Axis(c.axis), 3.0);
    const Vec12& x = sim.state();
    EXPECT_GT(x(c.moved), 0.05) << "axis " << c.axis;
    EXPECT_GT(x(6 + c.axis), 0.0) << "axis " << c.axis;
    for (int i = 0; i < 3; ++i) {
      if (i != c.moved) {
        EXPECT_LT(std::abs(x(i)), std::abs(x(c.moved)) / 3.0) << "axis " << c.axis << " pos " << i;
      }
    }
  }
}

TEST_F(LiveTest, FullAxisPutsAThrusterOnItsLimit) {
  LiveSimulation sim(model_, nullptr, {});
  for (int i : {0, 1, 2, 5}) {
    EXPECT_GT(sim.full_axis_wrench()(i), 1.0) << i;
    sim.SetAxes(Axis(i));
    sim.Advance(0.01);
    // Largest command = the 100 V limit to round-off: full stick is all the thrusters can give.
    EXPECT_NEAR(sim.command().cwiseAbs().maxCoeff(), 100.0, 1e-9) << i;
    sim.Reset();
  }
}

TEST_F(LiveTest, ManyShortAdvancesMakeTheSameRunAsOneLong) {
  LiveSimulation a(model_, nullptr, {}), b(model_, nullptr, {});
  a.SetAxes(Axis(0, 0.7));
  b.SetAxes(Axis(0, 0.7));
  a.Advance(0.4);
  for (int i = 0; i < 57; ++i) b.Advance(0.4 / 57.0);  // uneven slices of the same 0.4 s
  b.Advance(1e-12);
  EXPECT_EQ(a.time(), b.time());
  EXPECT_TRUE(Near(a.state(), b.state(), 0.0));
}

TEST_F(LiveTest, TheDeadManStopsAStickThatIsNotResent) {
  LiveOptions opts;
  opts.deadman_s = 0.5;
  LiveSimulation sim(model_, nullptr, opts);
  sim.SetAxes(Axis(0));
  sim.Advance(0.4);
  EXPECT_GT(sim.command().cwiseAbs().maxCoeff(), 0.0);
  sim.Advance(0.2);
  EXPECT_TRUE(sim.axes().isZero(0.0));
  EXPECT_TRUE(sim.command().isZero(0.0));
  sim.SetThrusters(VecX::Constant(6, 20.0));
  sim.Advance(0.6);
  EXPECT_TRUE(sim.command().isZero(0.0));
}

TEST_F(LiveTest, DirectCommandsAreClippedAndNonFiniteOnesRefused) {
  LiveSimulation sim(model_, nullptr, {});
  VecX u(6);
  u << 150, -150, 10, 0, 0, 0;
  sim.SetThrusters(u);
  sim.Advance(0.01);
  EXPECT_DOUBLE_EQ(sim.command()(0), 100.0);
  EXPECT_DOUBLE_EQ(sim.command()(1), -100.0);
  EXPECT_DOUBLE_EQ(sim.thrust()(2), 10.0);
  u(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Contains(ErrorOf([&] { sim.SetThrusters(u); }), "command 4 is not finite"));
  EXPECT_TRUE(Contains(ErrorOf([&] { sim.SetThrusters(VecX::Zero(4)); }), "4 commands for 6 thrusters"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { sim.SetAxes(Axis(2, std::numeric_limits<double>::infinity())); }), "entry 3"));
  EXPECT_TRUE(Contains(ErrorOf([&] { sim.SetAxes(Axis(0, 1.5)); }), "[-1, 1]"));
  EXPECT_TRUE(Contains(ErrorOf([&] { sim.SetSetpoint(Vec6::Zero()); }), "no controller"));
  EXPECT_DOUBLE_EQ(sim.command()(0), 100.0);  // the refused commands changed nothing
}

TEST_F(LiveTest, WithAControllerItIsTheClosedLoopHarness) {
  // The same controller, set-point and period as RunClosedLoop: the same run, to round-off of the
  // time sums (t += h here, t = k h there), over 20 s.
  ControllerSpec spec;
  spec.type = "pid-p";
  LiveOptions opts;
  opts.initial_setpoint = (Vec6() << 2, 2, 0, 0, 0, 0).finished();
  LiveSimulation live(model_, MakeController(spec, model_), opts);
  EXPECT_FALSE(live.manual());
  EXPECT_EQ(live.controller_name(), "pid-p");
  live.Advance(20.0);

  ClosedLoopScenario sc;
  sc.duration_s = 20.0 + 0.005;
  sc.reference = ReferenceTrajectory::Setpoint(*opts.initial_setpoint);
  const auto controller = MakeController(spec, model_);
  const Allocator allocator(model_, AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(model_, *controller, allocator, sc);
  ASSERT_NEAR(r.t(r.samples() - 1), 20.0, 1e-9);
  EXPECT_NEAR(live.time(), 20.0, 1e-9);
  EXPECT_TRUE(Near(live.state(), Vec12(r.states.rightCols<1>()), 1e-9, 1e-9));
}

TEST_F(LiveTest, TheSticksFlyTheSetPointAlongItsHeading) {
  LiveOptions opts;
  opts.initial_setpoint = (Vec6() << 0, 0, 0, 0, 0, std::numbers::pi / 2).finished();  // facing east
  LiveSimulation sim(model_, MakeController("pid-p", model_), opts);
  Hold(sim, Axis(0), 2.0);  // 2 s at 0.5 m/s forward: 1 m east
  const Vec6 sp = *sim.setpoint();
  EXPECT_NEAR(sp(0), 0.0, 1e-9);
  EXPECT_NEAR(sp(1), 1.0, 1e-9);
  Hold(sim, Axis(5), 1.0);  // 1 s at 0.5 rad/s
  EXPECT_NEAR(sim.setpoint()->coeff(5), std::numbers::pi / 2 + 0.5, 1e-9);
  sim.SetSetpoint((Vec6() << 1, -1, 0.5, 0, 0, 0).finished());
  sim.Advance(90.0);  // the tuned PID-P settles in about 40 s
  EXPECT_TRUE(Near(Vec3(sim.state().head<3>()), Vec3(1, -1, 0.5), 0.05));
  EXPECT_TRUE(Contains(ErrorOf([&] { sim.SetThrusters(VecX::Zero(6)); }), "a controller is in charge"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { sim.SetSetpoint(Vec6::Constant(std::numeric_limits<double>::quiet_NaN())); }),
               "non-finite"));
}

class ZeroController : public Controller {
 public:
  std::string name() const override { return "zero"; }
  void Reset() override {}
  Vec6 Update(double, double, const Vec12&, const Reference&) override { return Vec6::Zero(); }
};

class NanController : public Controller {
 public:
  std::string name() const override { return "nan"; }
  void Reset() override {}
  Vec6 Update(double t, double, const Vec12&, const Reference&) override {
    return Vec6::Constant(t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : 0.0);
  }
};

TEST_F(LiveTest, ANonFiniteWrenchStopsTheRunWhereItWasAndResetStartsAgain) {
  LiveSimulation sim(model_, std::make_unique<NanController>(), {});
  sim.Advance(0.5);
  const double t = sim.time();
  const Vec12 x = sim.state();
  try {
    sim.Advance(1.0);
    FAIL() << "no RunError";
  } catch (const RunError& e) {
    EXPECT_TRUE(Contains(e.what(), "controller 'nan' returned a non-finite wrench"));
  }
  EXPECT_GE(sim.time(), t);
  EXPECT_TRUE(sim.state().allFinite());
  EXPECT_TRUE(sim.command().allFinite());
  // "Where it was": the state the run holds is the one a zero-wrench run (what NanController asks for
  // up to 0.5 s) reaches at the same time, bit for bit, and it moved on from the state at 0.5 s
  // only by the samples it completed.
  LiveSimulation zero(model_, std::make_unique<ZeroController>(), {});
  zero.Advance(t);
  EXPECT_TRUE(Near(zero.state(), x, 0.0));
  zero.Advance(sim.time() - t);
  EXPECT_EQ(zero.time(), sim.time());
  EXPECT_TRUE(Near(sim.state(), zero.state(), 0.0));
  sim.Reset();
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_TRUE(sim.state().isZero(0.0));
}

TEST_F(LiveTest, RefusesBadOptions) {
  LiveOptions opts;
  opts.control_period_s = 0.0;
  EXPECT_TRUE(Contains(ErrorOf([&] { LiveSimulation(model_, nullptr, opts); }), "control period"));
  opts = {};
  opts.initial_state(3) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(Contains(ErrorOf([&] { LiveSimulation(model_, nullptr, opts); }), "initial state"));
}

}  // namespace
}  // namespace rovbench
