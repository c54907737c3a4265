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

// ---------------------------------------------------------------- PID-P anti-windup

namespace rovbench {
namespace {

const Model& Model6() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// At rest at the origin (J = I, nu = 0) and a set-point, the PID-P wrench is
// tau = Kv (Kp e + Ki int(e)) (controllers.h), so the integral term Ki int(e) is tau / Kv - Kp e.
Vec6 IntegralTerm(const PidPGains& g, const Vec6& tau, const Vec6& e) {
  return tau.cwiseQuotient(g.inner_kp) - g.outer_kp.cwiseProduct(e);
}

AllocationResult Unmet(const Vec6& unmet, const Vec6& unreachable = Vec6::Zero()) {
  AllocationResult a;
  a.unmet = unmet;
  a.unreachable = unreachable;
  return a;
}

TEST(PidPAntiWindup, TheIntegratorAccumulatesStopsWhileSaturatedAndResumes) {
  const PidPGains g = PidPGains::Tuned(Model6());
  PidPController c(Model6(), g);
  c.Reset();
  Reference ref;
  ref.eta << 0.1, -0.2, 0.05, 0.01, -0.02, 0.03;  // small: far from the clamp (Ki int(e) << 0.5)
  const Vec6 e = ref.eta;                         // the state is the origin
  const Vec12 x = Vec12::Zero();
  const double dt = 0.01;
  // Ki int(e) after j updates (the first with dt = 0, as the harness calls it) is Ki (j - 1) dt e.
  // The inference divides by Kv ~ 100-200 and subtracts: 1e-12 relative to Kp e.
  const double tol = 1e-12;
  Vec6 tau = c.Update(0.0, 0.0, x, ref);
  EXPECT_TRUE(test::Near(IntegralTerm(g, tau, e), Vec6::Zero(), tol));
  for (int j = 2; j <= 30; ++j) {
    c.OnAllocation(Unmet(Vec6::Zero()));
    tau = c.Update((j - 1) * dt, dt, x, ref);
    EXPECT_TRUE(test::Near(IntegralTerm(g, tau, e), Vec6(g.outer_ki.cwiseProduct(e) * ((j - 1) * dt)), tol))
        << j;
  }
  const Vec6 before = IntegralTerm(g, tau, e);
  ASSERT_GT(before.cwiseAbs().minCoeff(), 0.0);
  // The allocation reports a wrench the limits withheld: the integrator stops (conditional
  // integration), whatever the error, for as long as it is reported.
  for (int j = 0; j < 10; ++j) {
    c.OnAllocation(Unmet((Vec6() << 5, 0, 0, 0, 0, 0).finished()));
    tau = c.Update(1.0 + j * dt, dt, x, ref);
    EXPECT_EQ(IntegralTerm(g, tau, e), before) << j;
  }
  // Delivered in full again: it resumes from where it stopped, one dt e per update.
  c.OnAllocation(Unmet(Vec6::Zero()));
  tau = c.Update(2.0, dt, x, ref);
  EXPECT_TRUE(test::Near(IntegralTerm(g, tau, e), Vec6(before + g.outer_ki.cwiseProduct(e) * dt), tol));
  // Reset empties it.
  c.Reset();
  EXPECT_TRUE(test::Near(IntegralTerm(g, c.Update(0.0, 0.0, x, ref), e), Vec6::Zero(), tol));
}

TEST(PidPAntiWindup, TheIntegralTermIsClampedToTheLimitAndUnwindsAtOnce) {
  const PidPGains g = PidPGains::Tuned(Model6());
  ASSERT_EQ(g.integral_limit, 0.5);
  PidPController c(Model6(), g);
  Reference ref;
  ref.eta << 10, -10, 4, 0.5, -0.5, 1.0;
  const Vec6 e = ref.eta;
  const Vec12 x = Vec12::Zero();
  // 200 s of a large error, always delivered: unclamped, Ki int(e) would reach Ki 200 e (62 m/s in x).
  Vec6 tau;
  for (int j = 0; j <= 200; ++j) {
    c.OnAllocation(Unmet(Vec6::Zero()));
    tau = c.Update(j, j == 0 ? 0.0 : 1.0, x, ref);
  }
  const Vec6 limit = g.integral_limit * e.cwiseSign();
  EXPECT_TRUE(test::Near(IntegralTerm(g, tau, e), limit, 1e-12));
  // Clamped, not merely slowed: one update with the error reversed takes Ki e dt off the limit.
  const double dt = 0.5;
  c.OnAllocation(Unmet(Vec6::Zero()));
  ref.eta = -e;
  tau = c.Update(201.0, dt, x, ref);
  EXPECT_TRUE(test::Near(IntegralTerm(g, tau, -e), Vec6(limit - g.outer_ki.cwiseProduct(e) * dt), 1e-12));
  // The book's gains have no limit (integral_limit = inf): the same run winds up without bound.
  const PidPGains book = PidPGains::Book();
  ASSERT_TRUE(std::isinf(book.integral_limit));
  PidPController b(Model6(), book);
  ref.eta = e;
  for (int j = 0; j <= 200; ++j) {
    b.OnAllocation(Unmet(Vec6::Zero()));
    tau = b.Update(j, j == 0 ? 0.0 : 1.0, x, ref);
  }
  EXPECT_TRUE(
      test::Near(IntegralTerm(book, tau, e), Vec6(book.outer_ki.cwiseProduct(e) * 200.0), 1e-9, 1e-12));
}

TEST(PidPAntiWindup, AnUnreachableDirectionOnlyStopsTheGrowthAlongIt) {
  // A fault made surge unreachable (unmet = unreachable: nothing withheld by the limits): the
  // increment that would push further into surge is removed, the other degrees of freedom integrate,
  // and an increment that unwinds surge passes (controllers.h, ProjectOutWindup).
  const PidPGains g = PidPGains::Tuned(Model6());
  PidPController c(Model6(), g);
  Reference ref;
  ref.eta << 0.2, 0.1, -0.1, 0, 0, 0.05;
  const Vec12 x = Vec12::Zero();
  const Vec6 surge = (Vec6() << 1, 0, 0, 0, 0, 0).finished();
  c.Update(0.0, 0.0, x, ref);
  c.OnAllocation(Unmet(3.0 * surge, 3.0 * surge));
  Vec6 tau = c.Update(0.1, 0.1, x, ref);
  Vec6 expected = g.outer_ki.cwiseProduct(ref.eta) * 0.1;
  expected(0) = 0.0;  // at the origin J = I: the direction is surge alone
  EXPECT_TRUE(test::Near(IntegralTerm(g, tau, ref.eta), expected, 1e-12));
  // The error in surge reversed: that increment unwinds, so it passes.
  ref.eta(0) = -0.2;
  c.OnAllocation(Unmet(3.0 * surge, 3.0 * surge));
  tau = c.Update(0.2, 0.1, x, ref);
  expected += g.outer_ki.cwiseProduct(ref.eta) * 0.1;
  EXPECT_TRUE(test::Near(IntegralTerm(g, tau, ref.eta), expected, 1e-12));
}

// Re-implements the documented law next to the controller in a closed loop: conditional
// integration (stop while the previous allocation left a wrench unmet by the limits), the clamp
// |Ki int(e)| <= integral_limit, and tau = Kv (J^-1 (Kp e + Ki int(e) - Kd J nu) - nu) for a
// set-point, with J from the model's kinematics; counts how often each branch acted.
class PidPReplica : public Controller {
 public:
  PidPReplica(PidPController& c, const PidPGains& g) : c_(c), g_(g) {}
  std::string name() const override { return c_.name(); }
  void Reset() override {
    c_.Reset();
    integral_.setZero();
    hold_ = false;
  }
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override {
    const Vec6 tau = c_.Update(t, dt, x, ref);
    const Vec6 eta = x.head<6>(), nu = x.tail<6>();
    Vec6 e = ref.eta - eta;
    for (int i = 3; i < 6; ++i) e(i) = std::atan2(std::sin(e(i)), std::cos(e(i)));
    if (hold_) {
      ++held;
    } else {
      integral_ += dt * e;
      for (int i = 0; i < 6; ++i) {
        const double bound = g_.integral_limit / g_.outer_ki(i);
        if (std::abs(integral_(i)) > bound) {
          integral_(i) = std::copysign(bound, integral_(i));
          ++clamped;
        }
      }
    }
    const Mat6 J = KinematicsMatrix<double>(eta);
    const Vec6 eta_dot_c =
        g_.outer_kp.cwiseProduct(e) + g_.outer_ki.cwiseProduct(integral_) - g_.outer_kd.cwiseProduct(J * nu);
    const Vec6 expected = g_.inner_kp.cwiseProduct(Vec6(J.lu().solve(eta_dot_c)) - nu);
    worst = std::max(worst, (tau - expected).cwiseAbs().maxCoeff() / (1.0 + expected.cwiseAbs().maxCoeff()));
    return tau;
  }
  void OnAllocation(const AllocationResult& a) override {
    c_.OnAllocation(a);
    // A withheld wrench above 1 nN / nN m: the allocation's rounding on a delivered wrench is ~1e-13.
    hold_ = (a.unmet - a.unreachable).cwiseAbs().maxCoeff() > 1e-9;
  }
  long held = 0, clamped = 0;
  double worst = 0.0;

 private:
  PidPController& c_;
  PidPGains g_;
  Vec6 integral_ = Vec6::Zero();
  bool hold_ = false;
};

TEST(PidPAntiWindup, InASaturatingRunTheControllerFollowsTheDocumentedLaw) {
  // A 6 m step in x and y and a 1 rad turn: the velocity demand saturates the thrusters early (the
  // integrator must hold) and the large errors afterwards reach the integral clamp.
  PidPGains g = PidPGains::Tuned(Model6());
  g.outer_kd.setConstant(0.2);  // exercise the derivative path as well
  PidPController c(Model6(), g);
  PidPReplica replica(c, g);
  ClosedLoopScenario sc;
  sc.duration_s = 120.0;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 6, -6, 1, 0, 0, 1.0).finished());
  const Allocator alloc(Model6(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(Model6(), replica, alloc, sc);
  EXPECT_GT(r.saturated_samples, 0);
  // Measured: 311 samples held, 259 clampings, a worst relative difference of 6e-15.
  EXPECT_GT(replica.held, 0) << "the run never saturated: the hold was not exercised";
  EXPECT_GT(replica.clamped, 0) << "the integral never reached its limit: the clamp was not exercised";
  // The same law evaluated twice, J^-1 by LU here and in closed form there (|theta| small):
  // rounding, 1e-11 relative to the wrench.
  EXPECT_LT(replica.worst, 1e-11);
  // And it still arrives: within 2 cm of the target.
  EXPECT_LT((r.states.col(r.samples() - 1).head<3>() - Eigen::Vector3d(6, -6, 1)).norm(), 0.02);
}

}  // namespace
}  // namespace rovbench
