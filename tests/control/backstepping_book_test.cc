// The book's backstepping laws (Sect. 4.4, Eqs. 4.16-4.33) on the benchmark ROV: the printed formulas,
// the handling of their singularity at zero error, and the book's task through the closed-loop harness.
#include "rovbench/control/backstepping_book.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "rovbench/common/errors.h"
#include "rovbench/control/allocation.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// Table 3.11 in the book's notation (docs/model.md, derivative signs): added-mass derivatives are negative.
constexpr double kM = 75.0, kIy = 3.38, kIz = 1.73;
constexpr double kXudot = -20.392, kYvdot = -53.435, kZwdot = -126.144, kMqdot = -13.703, kNrdot = -5.263;

// A velocity error with every entry of magnitude in [0.05, 0.3] and random sign: well away from the
// regularisation (epsilon = 0.025) in every degree of freedom.
Vec6 RandomError() {
  Vec6 e;
  for (int i = 0; i < 6; ++i) e(i) = test::Uniform(0.05, 0.3) * (test::Uniform(-1, 1) < 0 ? -1.0 : 1.0);
  return e;
}

BacksteppingBookGains RandomK(BacksteppingBookPlane plane) {
  BacksteppingBookGains g;
  g.plane = plane;
  for (int i = 0; i < 6; ++i) g.k(i) = test::Uniform(0.0, 1.5);
  return g;
}

Vec6 Clamped(const Vec6& tau, const BacksteppingBookController& c) {
  return tau.cwiseMax(c.lower_bound()).cwiseMin(c.upper_bound());
}

// ------------------------------------------------------------------ the printed laws

TEST(BacksteppingBook, StationKeepingLawsAreEqs4_23And4_25To4_27) {
  for (int trial = 0; trial < 20; ++trial) {
    const BacksteppingBookGains g = RandomK(BacksteppingBookPlane::StationKeeping);
    const BacksteppingBookController c(Bench(), g);
    const Vec6 e = RandomError();
    const double u = e(0), v = e(1), w = e(2), r = e(5);
    const Vec6& K = g.k;
    Vec6 hand = Vec6::Zero();
    hand(0) = (kM - kXudot) * (1 + kYvdot * v * r) / (u * (kM - kXudot + 1 - 2 * K(0) + K(0) * K(0)));
    hand(1) = (kM - kYvdot) * (1 + kM * u * r) / (v * (kM - kYvdot + 1 - 2 * K(1) + K(1) * K(1)));
    hand(2) = (kM - kZwdot) / (w * (kM - kZwdot + 1 - 2 * K(2) + K(2) * K(2)));
    hand(5) = (kIz - kNrdot) * (1 + kXudot * u * v) / (r * (kIz - kNrdot + 1 - 2 * K(5) + K(5) * K(5)));
    EXPECT_TRUE(test::Near(c.Law(e), hand, 0.0, 1e-12)) << "trial " << trial;
    EXPECT_TRUE(test::Near(c.BoundedLaw(e), Clamped(hand, c), 0.0, 1e-12)) << "trial " << trial;
  }
}

TEST(BacksteppingBook, HorizontalPlaneLawsAreEqs4_28To4_30) {
  for (int trial = 0; trial < 20; ++trial) {
    const BacksteppingBookGains g = RandomK(BacksteppingBookPlane::Horizontal);
    const BacksteppingBookController c(Bench(), g);
    const Vec6 e = RandomError();
    const double u = e(0), v = e(1), r = e(5);
    const Vec6& K = g.k;
    Vec6 hand = Vec6::Zero();
    hand(0) = (kM - kXudot) * (1 + kYvdot * v * r) / (u * (kM - kXudot + 1 - 2 * K(0) + K(0) * K(0)));
    hand(1) = (kM - kYvdot) * (1 + kM * u * v) / (v * (kM - kYvdot + 1 - 2 * K(1) + K(1) * K(1)));
    hand(5) = (kIz - kNrdot) * (1 + kXudot * u * v) / (r * (kIz - kNrdot + 1 - 2 * K(5) + K(5) * K(5)));
    EXPECT_TRUE(test::Near(c.Law(e), hand, 0.0, 1e-12)) << "trial " << trial;
    EXPECT_TRUE(test::Near(c.BoundedLaw(e), Clamped(hand, c), 0.0, 1e-12)) << "trial " << trial;
  }
}

TEST(BacksteppingBook, VerticalPlaneLawsAreEqs4_31To4_33) {
  for (int trial = 0; trial < 20; ++trial) {
    const BacksteppingBookGains g = RandomK(BacksteppingBookPlane::Vertical);
    const BacksteppingBookController c(Bench(), g);
    const Vec6 e = RandomError();
    const double u = e(0), w = e(2), q = e(4);
    const Vec6& K = g.k;
    Vec6 hand = Vec6::Zero();
    hand(0) = (kM - kXudot) * (1 + w * q * kM) / (u * (kM - kXudot + 1 - 2 * K(0) + K(0) * K(0)));
    hand(2) = (-kM + kZwdot) * (1 + u * q * kXudot) / (w * (-kM + kZwdot - 1 + 2 * K(2) - K(2) * K(2)));
    hand(4) = (kIy - kMqdot) * (1 + u * w * kZwdot) / (q * (kIy - kMqdot + 1 - 2 * K(4) + K(4) * K(4)));
    EXPECT_TRUE(test::Near(c.Law(e), hand, 0.0, 1e-12)) << "trial " << trial;
    EXPECT_TRUE(test::Near(c.BoundedLaw(e), Clamped(hand, c), 0.0, 1e-12)) << "trial " << trial;
  }
}

// ------------------------------------------------------------------ bounds and the singularity

TEST(BacksteppingBook, BoundsAreTheLargestPureWrenchTheThrustersDeliver) {
  // T is square and invertible on the benchmark: the pure wrench t e_i needs u = t T^-1 e_i, which
  // reaches +-100 V first on the thruster with the largest |T^-1(j, i)|.
  const BacksteppingBookController c(Bench(), BacksteppingBookGains::Book());
  const Mat6 t_inv = Mat6(Bench().thrust_map).inverse();
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  for (int i = 0; i < 6; ++i) {
    const double expected = 100.0 / t_inv.col(i).cwiseAbs().maxCoeff();
    EXPECT_NEAR(c.upper_bound()(i), expected, 1e-9 * expected) << i;
    EXPECT_NEAR(c.lower_bound()(i), -expected, 1e-9 * expected) << i;
    const AllocationResult at = alloc.Allocate(c.upper_bound()(i) * Vec6::Unit(i));
    EXPECT_NEAR(at.command_V.cwiseAbs().maxCoeff(), 100.0, 1e-9) << i;
    EXPECT_LT(at.unmet.norm(), 1e-9 * expected) << i;
    const AllocationResult past = alloc.Allocate(1.01 * c.lower_bound()(i) * Vec6::Unit(i));
    EXPECT_GT(past.unmet.norm(), 1e-3 * expected) << i;
  }
  // The figures docs/control.md quotes [N, N m].
  EXPECT_NEAR(c.upper_bound()(0), 141.257, 1e-3);
  EXPECT_NEAR(c.upper_bound()(1), 225.889, 1e-3);
  EXPECT_NEAR(c.upper_bound()(2), 217.997, 1e-3);
  EXPECT_NEAR(c.upper_bound()(5), 149.200, 1e-3);
}

TEST(BacksteppingBook, TheDefaultRelayFitsTheThrustersInAllDofsAtOnce) {
  const BacksteppingBookController c(Bench(), BacksteppingBookGains::Book());
  const double eps_min = c.MinimumUnsaturatedEpsilon();
  EXPECT_NEAR(eps_min, 0.01853, 1e-5);
  EXPECT_GT(c.gains().epsilon, eps_min);
  // At eps_min the worst sign combination of the four relays puts one thruster exactly on its limit.
  BacksteppingBookGains g;
  g.epsilon = eps_min;
  const BacksteppingBookController edge(Bench(), g);
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  double worst = 0.0;
  for (int signs = 0; signs < 16; ++signs) {
    Vec6 e = Vec6::Zero();
    const int dofs[4] = {0, 1, 2, 5};
    for (int b = 0; b < 4; ++b) e(dofs[b]) = (signs >> b & 1) ? 1e-9 : -1e-9;
    worst = std::max(worst, alloc.Allocate(edge.BoundedLaw(e)).command_V.cwiseAbs().maxCoeff());
  }
  EXPECT_NEAR(worst, 100.0, 1e-6);
}

TEST(BacksteppingBook, ZeroErrorGivesZeroOutput) {
  // sign(0) = 0: the midpoint of the one-sided limits +-bound of a law that is odd in the error.
  for (auto plane : {BacksteppingBookPlane::StationKeeping, BacksteppingBookPlane::Horizontal,
                     BacksteppingBookPlane::Vertical}) {
    BacksteppingBookGains g;
    g.plane = plane;
    const BacksteppingBookController c(Bench(), g);
    EXPECT_TRUE(c.BoundedLaw(Vec6::Zero()).isZero(0.0)) << BacksteppingBookPlaneName(plane);
    EXPECT_TRUE(c.Law(Vec6::Zero()).isZero(0.0)) << BacksteppingBookPlaneName(plane);
    // At rest on the set-point nothing is demanded.
    BacksteppingBookController mutable_c(Bench(), g);
    EXPECT_TRUE(mutable_c.Update(0.0, 0.0, Vec12::Zero(), Reference{}).isZero(0.0));
  }
}

TEST(BacksteppingBook, TinyErrorsGiveAFiniteRelayWithinTheBoundWithTheErrorsSign) {
  const double tiny[] = {5e-324, 1e-300, 1e-12, 1e-6, 0.02};
  for (double eps : {0.025, 1e-3}) {
    BacksteppingBookGains g;
    g.epsilon = eps;
    const BacksteppingBookController c(Bench(), g);
    for (int i : {0, 1, 2, 5}) {
      const double coefficient = Bench().M(i, i) / (Bench().M(i, i) + 0.25);  // K = 0.5
      for (double mag : tiny) {
        for (double sign : {1.0, -1.0}) {
          const Vec6 tau = c.BoundedLaw(sign * mag * Vec6::Unit(i));
          ASSERT_TRUE(tau.allFinite());
          // coefficient / max(|e|, epsilon), or the bound where that is smaller (epsilon = 1e-3:
          // up to 1000 N against bounds of 141-226 N).
          const double expected = std::min(coefficient / std::max(mag, eps), c.upper_bound()(i));
          EXPECT_NEAR(tau(i), sign * expected, 1e-12 * expected) << i << " " << mag;
          EXPECT_LE(std::abs(tau(i)), c.upper_bound()(i));
          EXPECT_TRUE((tau - tau(i) * Vec6::Unit(i)).isZero(0.0));
        }
      }
    }
    // All four errors tiny at once: the brackets (1 + 75 u~ r~ ...) stay ~1, so every output has
    // its own error's sign.
    for (int trial = 0; trial < 50; ++trial) {
      Vec6 e;
      for (int i = 0; i < 6; ++i) e(i) = test::Uniform(-1e-3, 1e-3);
      const Vec6 tau = c.BoundedLaw(e);
      for (int i : {0, 1, 2, 5}) EXPECT_EQ(std::signbit(tau(i)), std::signbit(e(i))) << i;
    }
  }
}

TEST(BacksteppingBook, NonFiniteOrHugeErrorsNeverGiveANonFiniteOutput) {
  const BacksteppingBookController c(Bench(), BacksteppingBookGains::Book());
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (double a : {inf, -inf, nan, 1e200, -1e300, std::numeric_limits<double>::max()}) {
    for (double b : {0.0, 1e-9, inf, nan, 1e200}) {
      Vec6 e = Vec6::Constant(b);
      for (int i : {0, 1, 2, 5}) {
        e(i) = a;
        const Vec6 tau = c.BoundedLaw(e);
        EXPECT_TRUE(tau.allFinite()) << a << " " << b << " " << i;
        EXPECT_TRUE((tau.cwiseAbs().array() <= c.upper_bound().array()).all());
      }
    }
  }
  // An error of +-inf in its own degree of freedom gives 0: the law's force ~ 1 / error.
  EXPECT_EQ(c.BoundedLaw(Vec6::Constant(inf))(2), 0.0);
}

TEST(BacksteppingBook, InvalidGainsAreInputErrors) {
  BacksteppingBookGains g;
  g.epsilon = 0.0;
  EXPECT_THROW(BacksteppingBookController(Bench(), g), InputError);
  g = BacksteppingBookGains{};
  g.lambda(0) = -1.0;
  EXPECT_THROW(BacksteppingBookController(Bench(), g), InputError);
  g = BacksteppingBookGains{};
  g.k(5) = std::nan("");
  EXPECT_THROW(BacksteppingBookController(Bench(), g), InputError);
}

// ------------------------------------------------------------------ the planes

TEST(BacksteppingBook, EachPlaneControlsOnlyItsDegreesOfFreedom) {
  struct Case {
    BacksteppingBookPlane plane;
    std::array<bool, 6> dofs;
  };
  const Case cases[] = {{BacksteppingBookPlane::StationKeeping, {true, true, true, false, false, true}},
                        {BacksteppingBookPlane::Horizontal, {true, true, false, false, false, true}},
                        {BacksteppingBookPlane::Vertical, {true, false, true, false, true, false}}};
  for (const Case& cs : cases) {
    BacksteppingBookGains g;
    g.plane = cs.plane;
    g.lambda << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
    BacksteppingBookController c(Bench(), g);
    EXPECT_EQ(c.controlled(), cs.dofs);
    for (int trial = 0; trial < 20; ++trial) {
      const Vec12 x = test::RandomState();
      Reference ref;
      ref.eta = test::RandomState().head<6>();
      ref.eta_dot = test::RandomState().tail<6>();
      // The outer loop by hand: mask, J^-1, mask.
      Vec6 eta_dot_d = Vec6::Zero();
      const Vec6 e = PoseError(ref.eta, x.head<6>());
      for (int i = 0; i < 6; ++i) {
        if (cs.dofs[static_cast<std::size_t>(i)]) eta_dot_d(i) = ref.eta_dot(i) + g.lambda(i) * e(i);
      }
      Vec6 nu_d = KinematicsMatrix<double>(Vec6(x.head<6>())).inverse() * eta_dot_d;
      for (int i = 0; i < 6; ++i) {
        if (!cs.dofs[static_cast<std::size_t>(i)]) nu_d(i) = 0.0;
      }
      EXPECT_TRUE(test::Near(c.DesiredVelocity(x, ref), nu_d, 1e-12, 1e-9));
      const Vec6 tau = c.Update(0.0, 0.01, x, ref);
      EXPECT_TRUE(tau.allFinite());
      for (int i = 0; i < 6; ++i) {
        if (cs.dofs[static_cast<std::size_t>(i)]) {
          EXPECT_NE(tau(i), 0.0) << BacksteppingBookPlaneName(cs.plane) << " " << i;
        } else {
          EXPECT_EQ(tau(i), 0.0) << BacksteppingBookPlaneName(cs.plane) << " " << i;
        }
      }
    }
  }
}

// ------------------------------------------------------------------ closed loop

ClosedLoopScenario Task(double x_d, double y_d, double z_d, double period = 0.01) {
  ClosedLoopScenario sc;
  sc.duration_s = 300.0;
  sc.control_period_s = period;
  Vec6 eta_d = Vec6::Zero();
  eta_d << x_d, y_d, z_d, 0, 0, 0;
  sc.reference = ReferenceTrajectory::Setpoint(eta_d);
  return sc;
}

ClosedLoopResult RunBook(const Model& model, const BacksteppingBookGains& g, const ClosedLoopScenario& sc) {
  BacksteppingBookController c(model, g);
  const Allocator a(model, AllocationMethod::PseudoInverse);
  return RunClosedLoop(model, c, a, sc);
}

// Largest |eta_d - eta| of one degree of freedom over the samples from t0 on.
double MaxError(const ClosedLoopResult& r, int dof, double t0 = 0.0) {
  double m = 0.0;
  for (int k = 0; k < r.samples(); ++k) {
    if (r.t(k) >= t0) {
      m = std::max(m, std::abs(PoseError(Vec6(r.reference.col(k)), Vec6(r.states.col(k).head<6>()))(dof)));
    }
  }
  return m;
}

TEST(BacksteppingBook, TheBooksTaskSettlesInARelayWithoutSaturating) {
  // Sect. 4.4.4: x_d = y_d = 2 m from rest, 300 s, 100 Hz, T^+ allocation, default gains.
  const ClosedLoopResult r = RunBook(Bench(), BacksteppingBookGains::Book(), Task(2, 2, 0));
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  // Once the inner law holds nu on nu_d the position error decays as exp(-Lambda t): the 2 % band
  // at ln(50) / 0.1 = 39 s. Measured 40.7 s (x) and 41.2 s (y), overshoot 0 % and 0.5 %.
  EXPECT_GT(m.dof[0].settling_time_s, 35.0);
  EXPECT_LT(m.dof[0].settling_time_s, 50.0);
  EXPECT_GT(m.dof[1].settling_time_s, 35.0);
  EXPECT_LT(m.dof[1].settling_time_s, 50.0);
  EXPECT_LT(m.dof[0].overshoot_pct, 3.0);
  EXPECT_LT(m.dof[1].overshoot_pct, 3.0);
  // Small surge and sway errors, as the book says: the relay's chatter makes x and y wander by about
  // 1-2 cm in the last 100 s (measured at most 1.8 cm and 1.1 cm; final 2.9 mm and 3.8 mm).
  EXPECT_LT(MaxError(r, 0, 200.0), 0.03);
  EXPECT_LT(MaxError(r, 1, 200.0), 0.03);
  // Heave: W = B, so nothing needs a steady heave force and depth stays within 0.22 mm over the whole
  // run (not the book's "larger steady-state error in heave"; see NetBuoyancy... below). Yaw within
  // 0.016 rad.
  EXPECT_LT(MaxError(r, 2), 1e-3);
  EXPECT_LT(MaxError(r, 5), 0.03);
  // Roll and pitch stay small (book: self-stabilising): measured 5e-4 rad; the pure per-DOF wrenches
  // never saturate, so nothing but the small couplings excites them.
  EXPECT_LT(m.max_abs_roll, 5e-3);
  EXPECT_LT(m.max_abs_pitch, 5e-3);
  EXPECT_LT(m.time_saturated_s, 1.0);  // measured 0
  // The chatter: in steady state every sample's demand is the relay +-coefficient / epsilon
  // (0.9974 / 0.025 = 39.9 N in surge), flipping sign at about the sample rate (measured 98 flips/s).
  int flips = 0, count = 0;
  double mean_abs = 0.0;
  for (int k = 20000; k < r.samples(); ++k) {
    if (r.tau_demand(0, k) * r.tau_demand(0, k - 1) < 0.0) ++flips;
    mean_abs += std::abs(r.tau_demand(0, k));
    ++count;
  }
  EXPECT_GT(flips / 100.0, 40.0);
  EXPECT_NEAR(mean_abs / count, 0.9974 / 0.025, 0.02 * 39.9);
}

TEST(BacksteppingBook, NetBuoyancyLeavesTheSampledRelaysHeaveOffset) {
  // A steady heave force F (here 20 N net buoyancy) does not settle where the continuous law would
  // balance it (w~ = c / F = 0.05 m/s, z offset c / (F Lambda) = 0.5 m): there the force falls as the
  // error grows, a saddle. The loop stays in the relay instead. Sampled with period Ts, the relay's
  // velocity error steps by (F -+ A) Ts / M and fills an interval of length 2 A Ts / M whose mean is
  // F Ts / M (M = m - Z_wdot = 201.144 kg), so the depth settles at F Ts / (M Lambda) above the target:
  // 9.94 mm at 100 Hz, 19.9 mm at 50 Hz (measured 9.47 mm and 18.2 mm).
  Vehicle v = BenchmarkVehicle();
  v.buoyancy_N += 20.0;
  const Model model = MakeModel(v);
  for (double period : {0.01, 0.02}) {
    const ClosedLoopResult r = RunBook(model, BacksteppingBookGains::Book(), Task(2, 2, 0, period));
    const ClosedLoopMetrics m = ComputeMetrics(r, period);
    const double predicted = 20.0 * period / (201.144 * 0.1);
    EXPECT_NEAR(m.dof[2].steady_state_error, predicted, 0.15 * predicted) << period;
    EXPECT_LT(m.position_error_final, 0.05) << period;
  }
}

TEST(BacksteppingBook, WithATinyEpsilonOnlyTheThrustersBoundTheLaw) {
  // epsilon = 1e-3: the relay runs at the per-DOF bounds (141-226 N), four DOFs at once exceed what
  // the thrusters can give together, the clipped wrench is no longer pure and pumps the undamped roll
  // and pitch (docs/model.md, erratum 11). Measured: saturated 298.5 s of 300, roll 0.19 rad, pitch
  // 0.34 rad, while x, y, z still settle (final errors 0.3, 1.5, 0.7 mm).
  BacksteppingBookGains g;
  g.epsilon = 1e-3;
  const ClosedLoopResult r = RunBook(Bench(), g, Task(2, 2, 0));
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  EXPECT_GT(m.time_saturated_s, 250.0);
  EXPECT_GT(m.max_abs_pitch, 0.1);
  EXPECT_LT(m.position_error_final, 0.02);
  EXPECT_LT(m.dof[0].settling_time_s, 50.0);
}

TEST(BacksteppingBook, PlaneVariantsReachTheirTargetsAndLeaveTheRestAlone) {
  // Horizontal plane, the book's task: heave, roll and pitch get no demand at all.
  BacksteppingBookGains h;
  h.plane = BacksteppingBookPlane::Horizontal;
  const ClosedLoopResult rh = RunBook(Bench(), h, Task(2, 2, 0));
  EXPECT_TRUE(rh.tau_demand.row(2).isZero(0.0));
  EXPECT_TRUE(rh.tau_demand.row(3).isZero(0.0));
  EXPECT_TRUE(rh.tau_demand.row(4).isZero(0.0));
  EXPECT_LT(ComputeMetrics(rh, 0.01).position_error_final, 0.03);  // measured 5.5 mm
  // Vertical plane, x_d = 2 m, z_d = 1 m: sway, roll and yaw get none. Pitch is controlled, but its
  // law's bracket (1 + u~ w~ Z_wdot) is negative while u~ w~ > 1 / 126 (m/s)^2 at the start, so the
  // law pushes pitch the wrong way for a moment: measured peak 0.063 rad at t = 0.67 s.
  BacksteppingBookGains vg;
  vg.plane = BacksteppingBookPlane::Vertical;
  const ClosedLoopResult rv = RunBook(Bench(), vg, Task(2, 0, 1));
  EXPECT_TRUE(rv.tau_demand.row(1).isZero(0.0));
  EXPECT_TRUE(rv.tau_demand.row(3).isZero(0.0));
  EXPECT_TRUE(rv.tau_demand.row(5).isZero(0.0));
  const ClosedLoopMetrics mv = ComputeMetrics(rv, 0.01);
  EXPECT_LT(mv.position_error_final, 0.03);  // measured 6.6 mm
  EXPECT_LT(mv.max_abs_pitch, 0.1);
  EXPECT_LT(mv.dof[2].settling_time_s, 50.0);
}

}  // namespace
}  // namespace rovbench
