// Model predictive control: the condensed QP against independent solutions, constraints, solver
// failure and its fallback, and the two controllers on the benchmark ROV.
#include "rovbench/control/mpc.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/control/mpc_controllers.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// A random stable-ish discrete system (spectral radius ~0.95) with 4 states and 2 inputs.
MpcProblem RandomProblem(int N, double bound) {
  MpcProblem p;
  MatX A = test::RandomMatrix(4, 4);
  A *= 0.95 / A.eigenvalues().cwiseAbs().maxCoeff();
  p.A = A;
  p.B = test::RandomMatrix(4, 2);
  p.Q = MatX::Identity(4, 4);
  p.R = 0.1 * MatX::Identity(2, 2);
  p.horizon = N;
  p.u_min = VecX::Constant(2, -bound);
  p.u_max = VecX::Constant(2, bound);
  return p;
}

TEST(Mpc, UnconstrainedFirstMoveIsTheFiniteHorizonLqSolution) {
  // Backward Riccati recursion with terminal weight P: u_0 = -K_0 x_0, an independent oracle for
  // the condensed QP when no constraint is active (bounds far away).
  for (int trial = 0; trial < 5; ++trial) {
    MpcProblem p = RandomProblem(15, 1e6);
    LinearMpc mpc(p);
    const MatX& P = mpc.terminal_weight();
    MatX Pk = P, K0;
    for (int k = p.horizon - 1; k >= 0; --k) {
      const MatX K = (p.R + p.B.transpose() * Pk * p.B).lu().solve(p.B.transpose() * Pk * p.A);
      Pk = p.Q + p.A.transpose() * Pk * (p.A - p.B * K);
      K0 = K;
    }
    const VecX x0 = test::RandomMatrix(4, 1);
    const MpcSolution s = mpc.Solve(x0, VecX::Zero(2), VecX::Zero(4), VecX::Zero(2));
    ASSERT_TRUE(s.ok) << s.status;
    EXPECT_EQ(s.status, "unconstrained");
    // Both are exact solutions of the same linear problem: rounding of a 30-variable solve.
    EXPECT_TRUE(test::Near(Eigen::Vector2d(s.moves.head(2)), Eigen::Vector2d(-K0 * x0), 1e-9, 1e-8))
        << "trial " << trial;
  }
}

// The relative residual ||A'PA - A'PB (R + B'PB)^-1 B'PA + Q - P||_F / max(1, ||P||_F), formed here
// independently of SolveDare's own figure.
double RiccatiResidual(const MatX& A, const MatX& B, const MatX& Q, const MatX& R, const MatX& P) {
  const MatX rhs = A.transpose() * P * A -
                   A.transpose() * P * B * (R + B.transpose() * P * B).inverse() * B.transpose() * P * A + Q;
  return (rhs - P).norm() / std::max(1.0, P.norm());
}

TEST(Mpc, TheDareSolutionSatisfiesTheRiccatiEquation) {
  MpcProblem p = RandomProblem(5, 1.0);
  const DareSolution d = SolveDare(p.A, p.B, p.Q, p.R);
  const MatX rhs = p.A.transpose() * d.P * p.A -
                   p.A.transpose() * d.P * p.B * (p.R + p.B.transpose() * d.P * p.B).inverse() *
                       p.B.transpose() * d.P * p.A +
                   p.Q;
  EXPECT_TRUE(test::Near(d.P, rhs, 1e-9, 1e-9));
  // Its own residual agrees with this one's: both are rounding-level (~1e-16), so 1e-13 absolute.
  EXPECT_NEAR(d.residual, RiccatiResidual(p.A, p.B, p.Q, p.R, d.P), 1e-13);
  EXPECT_GT(d.rcond, 0.0);
  EXPECT_LE(d.rcond, 1.0);
}

TEST(Mpc, TheDareSolutionOfDecoupledScalarSystemsIsTheClosedForm) {
  // Diagonal A, B, Q, R split into scalar equations b^2 p^2 + (r (1 - a^2) - q b^2) p - q r = 0,
  // whose positive root is the stabilising solution: an exact value independent of any solver. One
  // open-loop unstable mode (a = 1.2), one integrator (a = 1), one stable (a = 0.5).
  const Eigen::Vector3d a(1.2, 1.0, 0.5), b(0.5, 0.1, 2.0), q(2.0, 1.0, 0.1), r(0.3, 1e-2, 4.0);
  const DareSolution d =
      SolveDare(MatX(a.asDiagonal()), MatX(b.asDiagonal()), MatX(q.asDiagonal()), MatX(r.asDiagonal()));
  for (int i = 0; i < 3; ++i) {
    const double lin = r(i) * (1.0 - a(i) * a(i)) - q(i) * b(i) * b(i);
    // The root in the form without cancellation (lin may be negative or positive).
    const double disc = std::sqrt(lin * lin + 4.0 * b(i) * b(i) * q(i) * r(i));
    const double p = lin < 0.0 ? (-lin + disc) / (2.0 * b(i) * b(i)) : 2.0 * q(i) * r(i) / (lin + disc);
    // A backward-stable solve of a well-conditioned equation: a few ulps, so 1e-13 relative.
    EXPECT_NEAR(d.P(i, i), p, 1e-13 * p) << "mode " << i;
  }
  EXPECT_TRUE(
      test::Near(MatX(d.P - MatX(d.P.diagonal().asDiagonal())), MatX::Zero(3, 3), 1e-13 * d.P.norm()));
}

TEST(Mpc, TheBenchmarkMpcTerminalCostIsTheStabilisingDareSolution) {
  // The central MPC's design on the benchmark ROV: 12 states (6 of them integrators), 6 thrusters.
  MpcController c(Bench(), MpcGains{});
  const MpcProblem& p = c.mpc().problem();
  const DareSolution& d = c.mpc().terminal_dare();
  ASSERT_EQ(d.P.rows(), 12);
  EXPECT_EQ(d.P, c.mpc().terminal_weight());
  // Residual: a backward-stable solve leaves O(eps) times the condition of the equation; measured
  // 3e-15 here, bounded at 1e-12 (the doubling it replaced stopped at a 1e-12 relative change).
  const double residual = RiccatiResidual(p.A, p.B, p.Q, p.R, d.P);
  EXPECT_LT(residual, 1e-12);
  EXPECT_NEAR(d.residual, residual, 1e-13);
  EXPECT_EQ(c.design().dare_residual, d.residual);
  EXPECT_EQ(c.design().dare_rcond, d.rcond);
  EXPECT_GT(d.rcond, 1e-8);  // far from the eps at which SB02OD refuses
  EXPECT_LE(d.rcond, 1.0);
  EXPECT_EQ(d.P, MatX(d.P.transpose()));  // exactly symmetric
  // P >= Q > 0: P - Q = A'(P^-1 + B R^-1 B')^-1 A is positive semi-definite, so P is positive
  // definite with every eigenvalue at least Q's smallest (4 here). Rounding: 1e-12 of |P|.
  const Eigen::SelfAdjointEigenSolver<MatX> eig_pq(d.P - p.Q);
  EXPECT_GE(eig_pq.eigenvalues().minCoeff(), -1e-12 * d.P.norm());
  EXPECT_EQ(d.P.llt().info(), Eigen::Success);
  // The LQ gain K = (R + B'PB)^-1 B'PA stabilises the discrete model: spectral radius of A - BK < 1.
  const MatX K = (p.R + p.B.transpose() * d.P * p.B).llt().solve(p.B.transpose() * d.P * p.A);
  const double rho = (p.A - p.B * K).eigenvalues().cwiseAbs().maxCoeff();
  EXPECT_LT(rho, 1.0);
  // Open loop it is not asymptotically stable (the six pose integrators), so that is the gain's doing.
  EXPECT_GE(p.A.eigenvalues().cwiseAbs().maxCoeff(), 1.0 - 1e-9);
  // The decentralised scheme reports the worst of its six 2-state designs.
  DecentralisedMpcController dc(Bench(), MpcGains{});
  EXPECT_LT(dc.design().dare_residual, 1e-12);
  EXPECT_GT(dc.design().dare_rcond, 1e-8);
  EXPECT_NE(dc.Diagnostics().find("DARE residual"), std::string::npos) << dc.Diagnostics();
}

TEST(Mpc, ABadlyScaledRiccatiEquationIsSolvedAndInvariantUnderInputUnits) {
  // The yaw loop of the decentralised MPC with Perron-Frobenius scaling: a near-integrator, its input
  // in tiny units (B ~ 5e5, R ~ 2e11). SB02OD alone put a pencil eigenvalue on the wrong side of the
  // unit circle here (INFO = 5); SolveDare whitens the inputs first. P does not depend on the input
  // units: u = c w gives B c and c^2 R, the same equation.
  MatX A(2, 2), B(2, 1), Q = Eigen::Vector2d(4.0, 10.0).asDiagonal();
  A << 0.99999999998544808, 0.099999999998544808, 0.0, 0.99999999998544808;
  B << 24379.125961410784, 487582.51922821562;
  const MatX R = MatX::Constant(1, 1, 225495935788.08435);
  const DareSolution d = SolveDare(A, B, Q, R);
  EXPECT_LT(RiccatiResidual(A, B, Q, R, d.P), 1e-12);  // measured ~1e-15, as for the others
  const double c = 1e-5;
  const DareSolution dc = SolveDare(A, c * B, Q, c * c * R);
  // Two backward-stable solves of one well-conditioned equation (RCOND ~0.2): 1e-12 relative.
  EXPECT_TRUE(test::Near(dc.P, d.P, 1e-12 * d.P.norm()));
  const MatX K = (R + B.transpose() * d.P * B).llt().solve(B.transpose() * d.P * A);
  EXPECT_LT((A - B * K).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  // Every preset of the decentralised MPC designs its six loops.
  for (const std::string& preset : ControllerPresets("mpc")) {
    ControllerSpec spec;
    spec.type = "mpc";
    spec.preset = preset;
    EXPECT_NO_THROW(MakeController(spec, Bench())) << preset;
  }
}

TEST(Mpc, ARiccatiEquationWithoutAStabilisingSolutionIsARunErrorNamingSb02od) {
  // The mode at 1.5 is unstable and no input reaches it: no feedback stabilises the pair.
  const MatX A = Eigen::Vector2d(1.5, 0.5).asDiagonal();
  const MatX B = (MatX(2, 1) << 0.0, 1.0).finished();
  try {
    SolveDare(A, B, MatX::Identity(2, 2), MatX::Identity(1, 1));
    ADD_FAILURE() << "no RunError";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("SLICOT SB02OD failed (INFO = "), std::string::npos) << e.what();
  }
  EXPECT_THROW(SolveDare(A, B, MatX::Identity(3, 3), MatX::Identity(1, 1)), InputError);
}

TEST(Mpc, ConstrainedSolutionsRespectTheLimitsAndAgreeAcrossSolvers) {
  // Bounds of 0.2 against a unit initial state: the unconstrained plan violates them, so the QP runs.
  for (int trial = 0; trial < 5; ++trial) {
    MpcProblem p = RandomProblem(10, 0.2);
    p.control_horizon = 4;
    const VecX x0 = 3.0 * test::RandomMatrix(4, 1);
    VecX first[3];
    int i = 0;
    for (const MpcSolver solver : {MpcSolver::QuickQp, MpcSolver::Bleic, MpcSolver::DenseIpm}) {
      LinearMpc mpc(p, solver);
      ASSERT_GT(
          (mpc.UnconstrainedMoves(x0, VecX::Zero(2), VecX::Zero(4), VecX::Zero(2)).cwiseAbs().array() > 0.2)
              .count(),
          0);
      const MpcSolution s = mpc.Solve(x0, VecX::Zero(2), VecX::Zero(4), VecX::Zero(2));
      ASSERT_TRUE(s.ok) << MpcSolverName(solver) << ": " << s.status;
      EXPECT_EQ(s.status, "optimal");
      EXPECT_LE(s.moves.cwiseAbs().maxCoeff(), 0.2) << MpcSolverName(solver);  // exact: clipped
      first[i++] = s.moves;
    }
    // The QP is strictly convex, so its minimiser is unique: the solvers agree to their tolerances.
    EXPECT_TRUE(test::Near(first[1], first[0], 1e-5)) << "bleic vs quickqp, trial " << trial;
    EXPECT_TRUE(test::Near(first[2], first[0], 1e-4)) << "dense-ipm vs quickqp, trial " << trial;
  }
}

TEST(Mpc, RateLimitsHoldOnEveryMove) {
  MpcProblem p = RandomProblem(10, 1.0);
  p.control_horizon = 5;
  p.du_max = VecX::Constant(2, 0.05);
  LinearMpc mpc(p);
  EXPECT_EQ(mpc.solver(), MpcSolver::Bleic);
  const VecX u_prev = VecX::Constant(2, 0.3);
  const MpcSolution s = mpc.Solve(5.0 * test::RandomMatrix(4, 1), u_prev, VecX::Zero(4), VecX::Zero(2));
  ASSERT_TRUE(s.ok) << s.status;
  VecX prev = u_prev;
  for (int k = 0; k < 5; ++k) {
    EXPECT_LE((s.moves.segment(2 * k, 2) - prev).cwiseAbs().maxCoeff(), 0.05 + 1e-9) << "move " << k;
    prev = s.moves.segment(2 * k, 2);
  }
}

TEST(Mpc, AnInfeasibleProblemIsReportedNotThrown) {
  MpcProblem p = RandomProblem(10, 1.0);
  p.du_max = VecX::Constant(2, 0.1);
  LinearMpc mpc(p);
  // The last input at 0.9 cannot reach the new box [-0.3, 0.3] within one rate-limited step.
  mpc.SetInputBounds(VecX::Constant(2, -0.3), VecX::Constant(2, 0.3));
  const MpcSolution s =
      mpc.Solve(test::RandomMatrix(4, 1), VecX::Constant(2, 0.9), VecX::Zero(4), VecX::Zero(2));
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.status, "infeasible");
  EXPECT_EQ(s.moves.size(), 0);
}

TEST(Mpc, BadProblemsAreInputErrors) {
  MpcProblem p = RandomProblem(10, 1.0);
  p.R = -p.R;
  EXPECT_THROW(LinearMpc{p}, InputError);
  p = RandomProblem(10, 1.0);
  p.control_horizon = 11;
  EXPECT_THROW(LinearMpc{p}, InputError);
  p = RandomProblem(10, 1.0);
  p.u_min(0) = 2.0;
  EXPECT_THROW(LinearMpc{p}, InputError);
  p = RandomProblem(10, 1.0);
  p.du_max = VecX::Constant(2, 0.1);
  EXPECT_THROW(LinearMpc(p, MpcSolver::QuickQp), InputError);
}

// ---------------------------------------------------------------- controllers on the benchmark ROV

ClosedLoopScenario BookTask(double current_north = 0.0, double duration = 120.0) {
  ClosedLoopScenario sc;
  sc.duration_s = duration;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  sc.environment.current_ned_m_s(0) = current_north;
  return sc;
}

// Checks every command the wrapped controller decides, before the harness allocates it.
class WithinLimits : public Controller {
 public:
  WithinLimits(Controller& c, const VecX* command) : c_(c), command_(command) {}
  std::string name() const override { return c_.name(); }
  void Reset() override { c_.Reset(); }
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override {
    const Vec6 tau = c_.Update(t, dt, x, ref);
    const VecX& u = *command_;
    worst = std::max(worst, (u - Bench().vehicle.command_max_V).maxCoeff());
    worst = std::max(worst, (Bench().vehicle.command_min_V - u).maxCoeff());
    peak = std::max(peak, u.cwiseAbs().maxCoeff());
    return tau;
  }
  double worst = -1e300, peak = 0.0;

 private:
  Controller& c_;
  const VecX* command_;
};

TEST(MpcControllers, BothReachTheBooksTargetWithinTheLimits) {
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  MpcController central(Bench(), MpcGains{});
  DecentralisedMpcController decentral(Bench(), MpcGains{});
  struct Case {
    Controller* c;
    const VecX* u;
    const MpcStats* stats;
    int problems_per_solve;  // QPs per MPC sample: one, or one per loop of the decentralised scheme
  };
  const ClosedLoopScenario task = BookTask();
  // The harness samples at t_k = k Ts, k = 0 .. duration / Ts; the MPC solves at its first sample and
  // then at every sample at least its period after the last solve: with a period of 10 harness
  // periods, at k = 0, 10, 20, ..., so 1 + (samples - 1) / 10 times (1201 over 120 s). A rate other
  // than 10 Hz (or a solve at every harness sample) gives another count.
  const MpcGains defaults;
  const long samples = std::lround(task.duration_s / task.control_period_s) + 1;
  const long stride = std::lround(defaults.sample_time_s / task.control_period_s);
  ASSERT_NEAR(stride * task.control_period_s, defaults.sample_time_s, 1e-12);  // a whole multiple
  ASSERT_EQ((samples - 1) % stride, 0);
  const long mpc_samples = 1 + (samples - 1) / stride;
  for (const Case& k : {Case{&central, &central.last_command(), &central.stats(), 1},
                        Case{&decentral, &decentral.last_command(), &decentral.stats(), 6}}) {
    WithinLimits checked(*k.c, k.u);
    const ClosedLoopResult r = RunClosedLoop(Bench(), checked, alloc, task);
    ASSERT_EQ(r.samples(), samples);
    const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
    EXPECT_LE(checked.worst, 0.0) << k.c->name() << ": a command outside the limits";
    EXPECT_GT(checked.peak, 50.0) << k.c->name();  // the limits were approached, not idle
    EXPECT_LT(m.position_error_final, 0.01) << k.c->name();
    EXPECT_LT(m.dof[0].settling_time_s, 15.0) << k.c->name();  // measured 6.7-7.8 s
    EXPECT_LT(m.max_abs_roll, 0.1) << k.c->name();
    EXPECT_LT(m.max_abs_pitch, 0.1) << k.c->name();
    EXPECT_EQ(k.stats->failures, 0) << k.c->name();
    EXPECT_EQ(k.stats->solves, k.problems_per_solve * mpc_samples) << k.c->name();
    EXPECT_LE(k.stats->unconstrained, k.stats->solves) << k.c->name();
    // The command is held between MPC samples: the logged demand changes only at k = 0, 10, 20, ...
    long changes_off_grid = 0;
    for (int j = 1; j < r.samples(); ++j) {
      if (j % stride != 0 && r.tau_demand.col(j) != r.tau_demand.col(j - 1)) ++changes_off_grid;
    }
    EXPECT_EQ(changes_off_grid, 0) << k.c->name();
  }
}

TEST(MpcControllers, OffsetFreeUnderAConstantCurrent) {
  // 0.2 m/s from the north: a constant drag the disturbance estimate learns (final error < 1 mm,
  // measured ~1e-9 m); without it (kappa = 0) the same MPC stands off downstream.
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  for (const std::string type : {"mpc", "mpc-central"}) {
    const auto c = MakeController(type, Bench());
    const ClosedLoopMetrics m = ComputeMetrics(RunClosedLoop(Bench(), *c, alloc, BookTask(0.2, 200.0)), 0.01);
    EXPECT_LT(m.position_error_final, 1e-3) << type;
    ControllerSpec spec;
    spec.type = type;
    spec.gains = {{"disturbance_gain", VecX::Zero(1)}};
    const auto plain = MakeController(spec, Bench());
    const ClosedLoopMetrics mp =
        ComputeMetrics(RunClosedLoop(Bench(), *plain, alloc, BookTask(0.2, 200.0)), 0.01);
    // Measured 0.039-0.040 m: the drag of the current over the MPC's stiffness; 20x the bound above.
    EXPECT_GT(mp.position_error_final, 0.02) << type << " without the disturbance estimate";
  }
}

TEST(MpcControllers, DesignScalingMakesThePlantMoreDiagonallyDominant) {
  // Sect. 4.6.1 at 0.38 rad/s, for the plant the loops drive and for the book's thruster plant.
  for (const MpcDecentralisedInput input :
       {MpcDecentralisedInput::Wrench, MpcDecentralisedInput::Thrusters}) {
    MpcGains g;
    g.decentralised_input = input;
    const DecentralisedMpcController c(Bench(), g);
    const Scaling& s = c.scaling();
    EXPECT_EQ(s.w_rad_s, 0.38);
    EXPECT_LT(s.measure_after, s.measure_before);
    EXPECT_LE(std::max(s.row_dominance_after, s.col_dominance_after),
              std::max(s.row_dominance_before, s.col_dominance_before));
  }
}

TEST(MpcControllers, ThrusterPairingLosesTheVehicle) {
  // The book's plant (thruster commands to velocities) paired one thruster per degree of freedom:
  // even scaled, the off-diagonal thrust (T5 and T6 both surge, sway, pitch and yaw) is too strong
  // for loops that each see only their own thruster; the run saturates and does not settle.
  ControllerSpec spec;
  spec.type = "mpc";
  spec.preset = "thruster-pairing";
  const auto c = MakeController(spec, Bench());
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(Bench(), *c, alloc, BookTask(0.0, 60.0));
  const ClosedLoopMetrics m = ComputeMetrics(r, 0.01);
  // Each of what docs/control.md says of this run, asserted on its own:
  // the commands sit on the limits for the whole run (60 of 60 s: every sample),
  EXPECT_EQ(r.saturated_samples, r.samples());
  // the vehicle does not settle: the sway never enters the 2 % band to stay, and at the end the
  // position is still outside the 2 % band (0.04 m) of the 2 m step (measured 0.097 m),
  EXPECT_TRUE(std::isinf(m.dof[1].settling_time_s)) << m.dof[1].settling_time_s;
  EXPECT_GT(m.position_error_final, 0.04);
  // and the fighting loops pitch it beyond the 0.1 rad every working controller keeps below
  // (measured 0.30 rad).
  EXPECT_GT(m.max_abs_pitch, 0.1);
}

TEST(MpcControllers, ADeratedThrusterMakesTheProblemInfeasibleAndTheFallbackApplies) {
  // With a 5 V-per-step rate limit, derating every thruster to +-20 V while commands sit near the
  // old limits leaves no feasible first move: the solve fails, the fallback (the last plan
  // shifted, clipped to the new limits) is applied and counted, and later solves recover.
  MpcGains g;
  g.du_max_V = 5.0;
  MpcController c(Bench(), g);
  const Reference ref = [] {
    Reference r;
    r.eta << 2, 2, 0, 0, 0, 0;
    return r;
  }();
  Vec12 x = Vec12::Zero();
  for (int k = 0; k < 20; ++k) c.Update(0.1 * k, 0.1, x, ref);  // ramps toward the limits
  ASSERT_GT(c.last_command().cwiseAbs().maxCoeff(), 40.0);
  EXPECT_EQ(c.stats().failures, 0);
  const VecX lo = VecX::Constant(6, -20.0), hi = VecX::Constant(6, 20.0);
  c.SetCommandLimits(lo, hi);
  c.Update(2.0, 0.1, x, ref);
  EXPECT_EQ(c.stats().failures, 1);
  EXPECT_EQ(c.stats().last_failure, "infeasible");
  EXPECT_LE(c.last_command().cwiseAbs().maxCoeff(), 20.0);  // the fallback respects the new limits
  c.Update(2.1, 0.1, x, ref);
  EXPECT_EQ(c.stats().failures, 1);  // from within the new box the next problem is feasible
  EXPECT_THROW(c.SetCommandLimits(VecX::Constant(6, -200.0), hi), InputError);
}

TEST(MpcControllers, BadGainsAreInputErrors) {
  MpcGains g;
  g.control_horizon = 30;  // > horizon
  EXPECT_THROW(MpcController(Bench(), g), InputError);
  g = MpcGains{};
  g.disturbance_gain = 2.0;
  EXPECT_THROW(DecentralisedMpcController(Bench(), g), InputError);
  ControllerSpec spec;
  spec.type = "mpc";
  spec.gains = {{"horizon", VecX::Constant(1, 2.5)}};
  EXPECT_THROW(MakeController(spec, Bench()), InputError);
  // The decentralised scheme pairs six degrees of freedom with six inputs: five thrusters cannot.
  Vehicle five = BenchmarkVehicle();
  five.thruster_matrix = five.thruster_matrix.leftCols(5).eval();
  five.command_min_V = five.command_min_V.head(5).eval();
  five.command_max_V = five.command_max_V.head(5).eval();
  const Model m5 = MakeModel(five);
  EXPECT_THROW(DecentralisedMpcController(m5, MpcGains{}), InputError);
}

}  // namespace
}  // namespace rovbench
