// The controllers of Chapter 4 on the benchmark ROV, through the closed-loop harness.
#include "rovbench/control/controllers.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// The book's task (Sects. 4.2-4.4): from rest at the origin to x_d = y_d = 2 m.
ClosedLoopScenario BookTask(double current_north = 0.0, double duration = 300.0) {
  ClosedLoopScenario sc;
  sc.duration_s = duration;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  sc.environment.current_ned_m_s(0) = current_north;
  return sc;
}

ClosedLoopResult RunLoop(Controller& c, const ClosedLoopScenario& sc,
                         AllocationMethod alloc = AllocationMethod::PseudoInverse) {
  const Allocator a(Bench(), alloc);
  return RunClosedLoop(Bench(), c, a, sc);
}

TEST(Controllers, EveryDefaultControllerReachesTheBooksTarget) {
  for (const std::string& name : ControllerTypes()) {
    const auto c = MakeController(name, Bench());
    const ClosedLoopResult r = RunLoop(*c, BookTask());
    const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
    const Vec12 xf = r.states.rightCols<1>();
    // Within 2 cm of the target after 300 s, and settled (2 % band of the 2 m step) before the end.
    EXPECT_NEAR(xf(0), 2.0, 0.02) << name;
    EXPECT_NEAR(xf(1), 2.0, 0.02) << name;
    EXPECT_NEAR(xf(2), 0.0, 0.02) << name;
    EXPECT_LT(m.dof[0].settling_time_s, 300.0) << name;
    EXPECT_LT(m.dof[1].settling_time_s, 300.0) << name;
    EXPECT_LT(m.max_abs_roll, 0.1) << name;
    EXPECT_LT(m.max_abs_pitch, 0.1) << name;
  }
}

TEST(Controllers, TheBooksPidPGainsDestabiliseTheCascade) {
  // docs/model.md, erratum 10: the inner surge loop (time constant 95.4 / 5 = 19 s) is far slower
  // than the outer loop the integral gain sets; the vehicle spirals off and saturates.
  ControllerSpec book;
  book.preset = "book";
  const auto c = MakeController(book, Bench());
  const ClosedLoopResult r = RunLoop(*c, BookTask());
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  EXPECT_GT(m.position_error_final, 1.0);
  EXPECT_GT(m.time_saturated_s, 100.0);
  EXPECT_TRUE(std::isinf(m.dof[0].settling_time_s) || std::isinf(m.dof[1].settling_time_s));
}

TEST(Controllers, TheBooksPidPWithoutIntegralSettles) {
  // The same cascade with K_i = 0 settles (docs/model.md, erratum 10: at x = y = 2 m within ~50 s).
  PidPGains g = PidPGains::Book();
  g.outer_ki.setZero();
  PidPController c(Bench(), g);
  const ClosedLoopResult r = RunLoop(c, BookTask());
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  EXPECT_LT(m.position_error_final, 0.02);
  EXPECT_LT(m.dof[0].settling_time_s, 100.0);
}

TEST(Controllers, PdLyapunovFunctionNeverIncreases) {
  // Eq. 4.8: V_dot = -nu'(D + J'Kd J) nu <= 0 for a constant set-point. Sampling at 100 Hz with a
  // zero-order hold adds O(dt) per step; allow 1e-9 J against V(0) = 0.5 * 1.2 * 8 = 4.8 J.
  PdGravityController c(Bench(), PdGravityGains{});
  const ClosedLoopResult r = RunLoop(c, BookTask());
  double prev = c.Lyapunov(r.states.col(0), BookTask().reference.final_pose());
  EXPECT_NEAR(prev, 4.8, 1e-12);
  int rises = 0;
  for (int k = 1; k < r.samples(); ++k) {
    const double v = c.Lyapunov(r.states.col(k), BookTask().reference.final_pose());
    if (v > prev + 1e-9) ++rises;
    prev = v;
  }
  EXPECT_EQ(rises, 0);
  EXPECT_LT(prev, 1e-3);
}

TEST(Controllers, BacksteppingLyapunovFunctionDecreases) {
  BacksteppingController c(Bench(), BacksteppingGains{});
  const ClosedLoopScenario sc = BookTask();
  const ClosedLoopResult r = RunLoop(c, sc);
  EXPECT_EQ(r.saturated_samples, 0);  // the proof assumes the demanded wrench is delivered
  double prev = c.Lyapunov(r.states.col(0), sc.reference.At(0.0));
  int rises = 0;
  for (int k = 1; k < r.samples(); ++k) {
    const double v = c.Lyapunov(r.states.col(k), sc.reference.At(0.0));
    // V_dot = -z1'K1 z1 - z2'(D + K2) z2 in continuous time; the 100 Hz hold perturbs it by
    // O(dt^2) relative per step.
    if (v > prev * (1 + 1e-6) + 1e-12) ++rises;
    prev = v;
  }
  EXPECT_EQ(rises, 0);
  EXPECT_LT(prev, 1e-6 * c.Lyapunov(r.states.col(0), sc.reference.At(0.0)));
}

TEST(Controllers, PidPIntegralActionRejectsACurrent) {
  const auto c = MakeController("pid-p", Bench());
  const ClosedLoopResult r = RunLoop(*c, BookTask(0.2));
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  EXPECT_LT(m.position_error_final, 0.02);
  EXPECT_LT(m.dof[0].settling_time_s, 300.0);
  EXPECT_LT(std::abs(m.dof[0].steady_state_error), 0.01);
}

TEST(Controllers, PdLeavesTheOffsetTheoryPredictsInACurrent) {
  // With no integral action PD balances the drag of the 0.2 m/s current with Kp e:
  // e = (3.221 * 0.2 + 105.3 * 0.2^2) / Kp. The book's rotational Kp = 1.2 N m/rad is below the
  // destabilising Munk stiffness (Z_wdot - X_udot) u_c^2 = 105.75 * 0.04 = 4.23 N m/rad that the
  // current adds in pitch once gravity is compensated, so the rotational gains are raised here
  // (docs/control.md shows the book's gains tumbling in this current).
  PdGravityGains g;
  g.kp << 1.2, 1.2, 1.2, 50, 50, 50;
  g.kd << 6, 6, 6, 20, 20, 20;
  PdGravityController c(Bench(), g);
  const ClosedLoopResult r = RunLoop(c, BookTask(0.2, 600.0));
  const double drag = 3.221 * 0.2 + 105.3 * 0.04;
  // Offset downstream: x = x_d + drag / Kp (the current flows north). Settled to 1 %.
  EXPECT_NEAR(r.states(0, r.samples() - 1), 2.0 + drag / 1.2, 0.01 * drag / 1.2);
  EXPECT_NEAR(r.states(1, r.samples() - 1), 2.0, 0.01);
}

TEST(Controllers, ThePdBookGainsTumbleInACurrent) {
  const auto c = MakeController("pd-gravity", Bench());
  const ClosedLoopResult r = RunLoop(*c, BookTask(0.2));
  EXPECT_GT(ComputeMetrics(r, 0.01).max_abs_pitch, 0.1);
}

TEST(Controllers, MetricsMatchTheLoggedTrajectory) {
  const auto c = MakeController("pid-p", Bench());
  const ClosedLoopResult r = RunLoop(*c, BookTask());
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  // Recompute by hand from the log: rectangle sums on the uniform 0.01 s grid differ from the
  // trapezoid by half an end sample, < 0.01 * 2 m.
  double iae = 0, ise = 0, effort = 0;
  for (int k = 0; k + 1 < r.samples(); ++k) {
    const double e = 2.0 - r.states(0, k);
    iae += std::abs(e) * 0.01;
    ise += e * e * 0.01;
    effort += r.commands.col(k).cwiseAbs().sum() * 0.01;
  }
  EXPECT_NEAR(m.dof[0].iae, iae, 0.011);
  EXPECT_NEAR(m.dof[0].ise, ise, 0.021);
  EXPECT_NEAR(m.effort_abs, effort, 1e-9 * effort);
  EXPECT_NEAR(m.dof[0].error_2norm, std::sqrt(m.dof[0].ise), 1e-12);
  double past = 0;
  for (int k = 0; k < r.samples(); ++k) past = std::max(past, r.states(0, k) - 2.0);
  EXPECT_NEAR(m.dof[0].overshoot_pct, 100 * past / 2.0, 1e-9);
  EXPECT_FALSE(m.dof[2].has_step);
}

class NanController : public Controller {
 public:
  std::string name() const override { return "nan"; }
  void Reset() override {}
  Vec6 Update(double t, double, const Vec12&, const Reference&) override {
    return t > 1.0 ? Vec6::Constant(std::nan("")) : Vec6::Zero();
  }
};

TEST(Controllers, ANonFiniteCommandNeverReachesTheThrusters) {
  NanController c;
  try {
    RunLoop(c, BookTask());
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("'nan' returned a non-finite wrench"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("t = 1.01"), std::string::npos) << e.what();
  }
}

TEST(Controllers, UnknownNamesAndBadTargetsAreInputErrors) {
  EXPECT_THROW(MakeController("lqr", Bench()), InputError);
  Vec6 bad = Vec6::Zero();
  bad(0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ReferenceTrajectory::Setpoint(bad), InputError);
  ClosedLoopScenario sc = BookTask();
  sc.initial_state(3) = std::numeric_limits<double>::quiet_NaN();
  const auto c = MakeController("pid-p", Bench());
  EXPECT_THROW(RunLoop(*c, sc), InputError);
}

TEST(Controllers, MeasurementNoiseIsSeededAndDeterministic) {
  ClosedLoopScenario sc = BookTask(0.0, 20.0);
  sc.noise_std.head<3>().setConstant(0.01);
  const auto c = MakeController("pid-p", Bench());
  const ClosedLoopResult a = RunLoop(*c, sc), b = RunLoop(*c, sc);
  EXPECT_TRUE(test::Near(a.states, b.states, 0.0));
  sc.noise_seed = 2;
  const ClosedLoopResult d = RunLoop(*c, sc);
  EXPECT_GT((a.states - d.states).norm(), 0.0);
}

}  // namespace
}  // namespace rovbench

namespace rovbench {
namespace {

TEST(Controllers, PidPUpdateEqualsTheCascadeWrittenWithJAndItsInverse) {
  // The update shares one set of sines and cosines between J and J^-1 (for speed); it must equal
  // the cascade written with the model's J(eta) (Eq. 1.25) and a numerical inverse.
  PidPGains g = PidPGains::Tuned(MakeModel(BenchmarkVehicle()));
  g.outer_kd.setConstant(0.3);  // exercise the derivative path too
  static const Model model = MakeModel(BenchmarkVehicle());
  for (int trial = 0; trial < 50; ++trial) {
    PidPController c(model, g);
    const Vec12 x = test::RandomState();
    Reference ref;
    for (int i = 0; i < 6; ++i) {
      ref.eta(i) = x(i) + test::Uniform(-0.5, 0.5);
      ref.eta_dot(i) = test::Uniform(-0.1, 0.1);
    }
    const Vec6 tau = c.Update(0.0, 0.0, x, ref);  // dt = 0: no integral yet
    const Mat6 J = KinematicsMatrix<double>(Vec6(x.head<6>()));
    const Vec6 e = PoseError(ref.eta, x.head<6>());
    const Vec6 eta_dot_c =
        ref.eta_dot + g.outer_kp.cwiseProduct(e) - g.outer_kd.cwiseProduct(J * x.tail<6>() - ref.eta_dot);
    const Vec6 expected = g.inner_kp.cwiseProduct(Vec6(J.inverse() * eta_dot_c) - x.tail<6>());
    // Rounding of J^-1 at |theta| <= 1.2 rad (cond(J) <= ~10): 1e-12 relative to the wrench.
    EXPECT_TRUE(test::Near(tau, expected, 1e-12 * expected.norm() + 1e-12)) << "trial " << trial;
  }
}

}  // namespace
}  // namespace rovbench
