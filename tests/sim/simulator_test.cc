#include "rovbench/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

VecX Cmd(std::initializer_list<double> v) {
  VecX c(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) c(i++) = x;
  return c;
}

// A busy manoeuvre: every degree of freedom moves, roll and pitch oscillate at 7.4 and
// 4.1 rad/s, yaw rate stays positive.
Scenario SmoothManoeuvre() {
  Scenario sc;
  sc.duration_s = 20.0;
  sc.sample_time_s = 1.0;
  sc.initial_state << 0, 0, 0, 0.05, -0.03, 0.2, 0.3, 0.2, 0.15, 0.1, -0.1, 0.2;
  sc.inputs = InputSchedule::Constant(Cmd({10, 14, 8, 6, 9, 12}));
  return sc;
}

Vec12 FinalState(const Scenario& sc) { return Simulate(Bench(), sc).states.rightCols<1>(); }

TEST(Simulator, SamplesOnTheRequestedGridWithTheFinalTimeAppended) {
  Scenario sc = SmoothManoeuvre();
  sc.duration_s = 1.05;
  sc.sample_time_s = 0.1;
  const SimulationResult r = Simulate(Bench(), sc);
  ASSERT_EQ(r.samples(), 12);
  for (int k = 0; k < 11; ++k) EXPECT_DOUBLE_EQ(r.t(k), 0.1 * k);
  EXPECT_DOUBLE_EQ(r.t(11), 1.05);
  EXPECT_TRUE(test::Near(Vec12(r.states.col(0)), sc.initial_state, 0.0));
}

TEST(Simulator, Rk4ConvergesAtOrderFour) {
  Scenario sc = SmoothManoeuvre();
  sc.solver.kind = SolverKind::Rk4;
  sc.solver.rk4_step_s = 0.0025;
  const Vec12 ref = FinalState(sc);
  std::vector<double> err;
  // Steps small against the 0.85 s roll period (w h <= 0.6) so the error is in its asymptotic
  // regime; the reference's own error is (0.0025/0.02)^4 = 1/4096 of the finest.
  for (double h : {0.08, 0.04, 0.02}) {
    sc.solver.rk4_step_s = h;
    err.push_back((FinalState(sc) - ref).norm());
  }
  // Observed order log2(e(h) / e(h/2)) = 4 within 0.6: the sign changes of u and v make |nu| nu
  // only C1 at a few instants, which perturbs the error constant but not the order.
  for (int i = 0; i + 1 < 3; ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    EXPECT_GT(order, 3.6) << i;
    EXPECT_LT(order, 4.6) << i;
  }
}

TEST(Simulator, Dopri5ErrorFallsWithTheTolerance) {
  Scenario sc = SmoothManoeuvre();
  sc.solver.rtol = 1e-12;
  sc.solver.atol = 1e-14;
  const Vec12 ref = FinalState(sc);
  std::vector<double> err;
  for (double tol : {1e-3, 1e-5, 1e-7, 1e-9}) {
    sc.solver.rtol = tol;
    sc.solver.atol = tol * 1e-3;
    err.push_back((FinalState(sc) - ref).norm());
  }
  for (int i = 0; i + 1 < 4; ++i) {
    // A fifth-order method: 100x tighter tolerance, error down by at least 10x.
    EXPECT_LT(err[i + 1], err[i] / 10.0) << i;
  }
  EXPECT_LT(err.back(), 1e-7);
}

TEST(Simulator, Dopri5AndRk4Agree) {
  Scenario sc = SmoothManoeuvre();
  sc.solver.rtol = 1e-10;
  sc.solver.atol = 1e-12;
  const Vec12 a = FinalState(sc);
  sc.solver.kind = SolverKind::Rk4;
  sc.solver.rk4_step_s = 0.0025;  // RK4 error ~1e-10 here (see the order test)
  // Dopri5's global error at rtol 1e-10 after 20 s of roll oscillation is ~2e-8 (measured).
  EXPECT_TRUE(test::Near(FinalState(sc), a, 1e-7));
}

TEST(Simulator, RestartsAtInputStepsOffTheSampleGrid) {
  // A step at t = 3.37 s (between samples): the adaptive solver must not smear it. Reference:
  // RK4 with a step that lands on 3.37 exactly.
  Scenario sc = SmoothManoeuvre();
  sc.duration_s = 8.0;
  sc.inputs.times_s = {0.0, 3.37};
  sc.inputs.commands_V = {Cmd({10, 14, 8, 6, 9, 12}), Cmd({-20, 5, -8, 30, 0, -9})};
  sc.solver.rtol = 1e-9;
  sc.solver.atol = 1e-12;
  const SimulationResult r = Simulate(Bench(), sc);
  sc.solver.kind = SolverKind::Rk4;
  sc.solver.rk4_step_s = 0.001;
  const SimulationResult q = Simulate(Bench(), sc);
  EXPECT_TRUE(test::Near(Vec12(r.states.rightCols<1>()), Vec12(q.states.rightCols<1>()), 1e-7));
  // Commands are right-continuous at the sample times.
  EXPECT_DOUBLE_EQ(r.commands(0, 3), 10.0);
  EXPECT_DOUBLE_EQ(r.commands(0, 4), -20.0);
}

TEST(Simulator, LinearScheduleInterpolatesCommands) {
  InputSchedule s;
  s.times_s = {0.0, 10.0};
  s.commands_V = {Cmd({0, 0}), Cmd({10, -20})};
  s.interpolation = InputSchedule::Interpolation::Linear;
  EXPECT_TRUE(test::Near(s.At(2.5), Cmd({2.5, -5}), 1e-15));
  EXPECT_TRUE(test::Near(s.At(20.0), Cmd({10, -20}), 0.0));
  s.interpolation = InputSchedule::Interpolation::Previous;
  EXPECT_TRUE(test::Near(s.At(9.99), Cmd({0, 0}), 0.0));
}

TEST(Simulator, SaturatesCommandsBeforeTheThrusters) {
  Scenario sc = SmoothManoeuvre();
  sc.inputs = InputSchedule::Constant(Cmd({150, 0, 0, 0, -400, 0}));
  const SimulationResult a = Simulate(Bench(), sc);
  sc.inputs = InputSchedule::Constant(Cmd({100, 0, 0, 0, -100, 0}));
  const SimulationResult b = Simulate(Bench(), sc);
  EXPECT_TRUE(test::Near(a.states, b.states, 0.0));
  EXPECT_DOUBLE_EQ(a.commands(0, 0), 100.0);
  EXPECT_DOUBLE_EQ(a.commands(4, 0), -100.0);
}

TEST(Simulator, BodyDisturbanceActsLikeTheSameThrusterWrench) {
  Scenario sc = SmoothManoeuvre();
  const VecX u = Cmd({10, 14, 8, 6, 9, 12});
  const Vec6 tau = Bench().thrust_map * u;
  const SimulationResult a = Simulate(Bench(), sc);
  sc.inputs = InputSchedule::Constant(VecX::Zero(6));
  sc.environment.disturbance.kind = Disturbance::Kind::Constant;
  sc.environment.disturbance.constant = tau;
  const SimulationResult b = Simulate(Bench(), sc);
  EXPECT_TRUE(test::Near(a.states, b.states, 1e-12));
}

TEST(Simulator, EarthFrameDisturbanceIsRotatedIntoTheBody) {
  Disturbance d;
  d.kind = Disturbance::Kind::Constant;
  d.frame = Disturbance::Frame::Earth;
  d.constant << 10, 0, 0, 0, 0, 2;
  Vec6 eta = Vec6::Zero();
  eta(5) = std::numbers::pi / 2;  // heading east: north is to port (-y body)
  const Vec6 b = DisturbanceBodyWrench(d, 0.0, eta);
  Vec6 want;
  want << 0, -10, 0, 0, 0, 2;
  EXPECT_TRUE(test::Near(b, want, 1e-14));
}

TEST(Simulator, SinusoidAndTableDisturbances) {
  Disturbance d;
  d.kind = Disturbance::Kind::Sinusoid;
  d.offset(0) = 1.0;
  d.amplitude(0) = 2.0;
  d.frequency_rad_s(0) = 0.5;
  d.phase_rad(0) = 0.25;
  EXPECT_DOUBLE_EQ(d.At(3.0)(0), 1.0 + 2.0 * std::sin(1.5 + 0.25));
  d.kind = Disturbance::Kind::Table;
  d.times_s = {0.0, 4.0};
  d.values = {Vec6::Zero(), Vec6::Constant(8.0)};
  EXPECT_DOUBLE_EQ(d.At(1.0)(3), 2.0);
}

TEST(Simulator, NonFiniteStateIsAReportedRunFailure) {
  Vehicle v = BenchmarkVehicle();
  v.thruster_gain = 1e306;  // finite, but the state overflows within a few steps
  const Model m = MakeModel(v);
  Scenario sc = SmoothManoeuvre();
  sc.inputs = InputSchedule::Constant(Cmd({100, 100, 100, 100, 100, 100}));
  try {
    Simulate(m, sc);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t = "), std::string::npos) << e.what();
  }
}

TEST(Simulator, EulerSingularityStopsTheRunWithTimeAndAngle) {
  Vehicle v = BenchmarkVehicle();
  v.r_b_m.setZero();  // no restoring moment: the pitch rate carries theta through 90 deg
  const Model m = MakeModel(v);
  Scenario sc;
  sc.duration_s = 10.0;
  sc.initial_state(10) = 1.0;  // q = 1 rad/s
  sc.inputs = InputSchedule::Constant(VecX::Zero(6));
  for (SolverKind k : {SolverKind::Dopri5, SolverKind::Rk4}) {
    sc.solver.kind = k;
    try {
      Simulate(m, sc);
      FAIL() << "no error";
    } catch (const RunError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("singular"), std::string::npos) << msg;
      EXPECT_NE(msg.find("theta"), std::string::npos) << msg;
      EXPECT_NE(msg.find("t = 1.5"), std::string::npos) << msg;  // theta = q t reaches 1.56 at ~1.56 s
    }
  }
}

TEST(Simulator, ValidationNamesTheBadField) {
  Scenario sc = SmoothManoeuvre();
  sc.sample_time_s = -1;
  EXPECT_THROW(ValidateScenario(sc, 6, "s.yaml"), InputError);
  sc = SmoothManoeuvre();
  sc.inputs = InputSchedule::Constant(Cmd({1, 2, 3}));
  try {
    ValidateScenario(sc, 6, "s.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the vehicle has 6"), std::string::npos) << e.what();
  }
  sc = SmoothManoeuvre();
  sc.inputs.times_s = {0.0, 2.0, 1.0};
  sc.inputs.commands_V = {Cmd({0, 0, 0, 0, 0, 0}), Cmd({0, 0, 0, 0, 0, 0}), Cmd({0, 0, 0, 0, 0, 0})};
  EXPECT_THROW(ValidateScenario(sc, 6, "s.yaml"), InputError);
  EXPECT_NO_THROW(ValidateScenario(SmoothManoeuvre(), 6, "s.yaml"));
}

}  // namespace
}  // namespace rovbench
