// Linear model predictive control: one constrained finite-horizon problem on a discrete linear
// model, condensed to a dense QP and solved by ALGLIB's minqp (docs/control.md, "MPC").
//
//   minimise  sum_{k=1..N} (x_k - x_ref)' Q (x_k - x_ref)   (x_N weighted by P instead of Q)
//           + sum_{k=0..N-1} (u_k - u_ref)' R (u_k - u_ref) + (u_k - u_{k-1})' S (u_k - u_{k-1})
//   subject to x_{k+1} = A x_k + B u_k + a   (a: a known constant term, e.g. an estimated disturbance)
//              u_min <= u_k <= u_max,  |u_k - u_{k-1}| <= du_max (optional),  u_{-1} = the last command,
//              u_k = u_{Nc-1} for k >= Nc (control horizon Nc <= N).
//
// P defaults to the solution of the discrete algebraic Riccati equation for (A, B, Q, R), the
// unconstrained infinite-horizon cost-to-go, so that a short horizon still sees the slow modes.
// Sizes: nx states, nu inputs; the decision vector is the Nc moves (nu Nc).
#pragma once

#include <memory>
#include <string>

#include <Eigen/Cholesky>

#include "rovbench/model/types.h"

namespace rovbench {

struct MpcProblem {
  MatX A, B;                ///< discrete model, nx x nx and nx x nu
  MatX Q, R, S;             ///< weights: nx x nx (>= 0), nu x nu (> 0), nu x nu (>= 0; empty = 0)
  MatX P;                   ///< terminal weight nx x nx; empty = the DARE solution for (A, B, Q, R)
  int horizon = 20;         ///< N, prediction steps
  int control_horizon = 0;  ///< Nc moves (0 = N)
  VecX u_min, u_max;        ///< input bounds (nu); +-inf entries allowed
  VecX du_max;              ///< rate bounds per step (nu, > 0); empty = none
};

/// ALGLIB minqp variants. QuickQP handles bounds only (used when there are no rate limits); BLEIC
/// handles general linear constraints; DENSE-IPM is the interior-point alternative (no warm start).
enum class MpcSolver { Auto, QuickQp, Bleic, DenseIpm };
const char* MpcSolverName(MpcSolver s);

/// The outcome of one solve. `status` is "unconstrained" (the unconstrained optimum met every
/// constraint, no QP was needed), "optimal", or a failure: "infeasible", "solver failure (code N)".
struct MpcSolution {
  bool ok = false;
  std::string status;
  int termination = 0;  ///< ALGLIB's termination type (0 when no QP ran)
  VecX moves;           ///< nu * Nc, the planned moves u_0..u_{Nc-1} (on failure: empty)
  double cost = 0.0;    ///< the objective at `moves` (constant terms dropped)
};

/// The stabilising solution of the discrete algebraic Riccati equation with two figures of its
/// accuracy, for the reports of the designs that use it.
struct DareSolution {
  MatX P;  ///< nx x nx, symmetric positive semi-definite (exactly symmetric)
  /// ||A'PA - A'PB (R + B'PB)^-1 B'PA + Q - P||_F / max(1, ||P||_F): the relative residual of the
  /// equation at P, computed here in double precision (a backward-stable solve gives ~1e-15).
  double residual = 0.0;
  /// SLICOT's RCOND: an estimate of the reciprocal 1-norm condition number of the nx x nx linear
  /// system U1' P = U2' from which P is computed (1: perfectly conditioned; SB02OD refuses < eps).
  double rcond = 0.0;
};

class LinearMpc {
 public:
  /// Precomputes the condensed QP (Hessian, its Cholesky factor, gradient maps). InputError for
  /// inconsistent sizes, a non-positive-definite R, N < 1, Nc outside 1..N, u_min > u_max or a
  /// non-finite entry.
  explicit LinearMpc(const MpcProblem& problem, MpcSolver solver = MpcSolver::Auto);
  ~LinearMpc();
  LinearMpc(const LinearMpc&) = delete;
  LinearMpc& operator=(const LinearMpc&) = delete;

  /// Solves from state x0 with the last applied input u_prev, toward (x_ref, u_ref), with the
  /// constant model term `a` (nx; empty = 0). Warm-starts from the previous solution. Never throws
  /// for a solver failure: the solution says so and the caller applies its fallback.
  MpcSolution Solve(const VecX& x0, const VecX& u_prev, const VecX& x_ref, const VecX& u_ref,
                    const VecX& a = VecX());

  /// The minimiser ignoring every inequality constraint (-H^-1 g): for tests and the fast path.
  VecX UnconstrainedMoves(const VecX& x0, const VecX& u_prev, const VecX& x_ref, const VecX& u_ref,
                          const VecX& a = VecX()) const;

  /// Forgets the warm start and builds the solver's state anew, so that the next Solve gives what the
  /// first Solve of a new LinearMpc with the bounds now in force would give, bit for bit.
  void Reset();

  /// Changes the input bounds from the next solve on (a derated or failed thruster). InputError for
  /// wrong sizes or lo > hi. With rate limits, a bound that the last input cannot reach in one step
  /// makes the next problem infeasible: the caller's fallback handles it.
  void SetInputBounds(const VecX& u_min, const VecX& u_max);

  const MpcProblem& problem() const { return p_; }
  const MatX& terminal_weight() const { return p_.P; }
  /// The DARE solution behind the terminal weight, with its residual and RCOND; when the problem
  /// gave P itself, no DARE was solved: P is empty and residual and rcond are NaN.
  const DareSolution& terminal_dare() const { return dare_; }
  int nx() const { return static_cast<int>(p_.A.rows()); }
  int nu() const { return static_cast<int>(p_.B.cols()); }
  int moves() const { return nc_; }
  MpcSolver solver() const { return solver_; }

 private:
  VecX Gradient(const VecX& x0, const VecX& u_prev, const VecX& x_ref, const VecX& u_ref,
                const VecX& a) const;
  double Cost(const VecX& U, const VecX& g) const { return 0.5 * U.dot(H_ * U) + g.dot(U); }
  bool Feasible(const VecX& U, const VecX& u_prev) const;

  MpcProblem p_;
  DareSolution dare_;
  MpcSolver solver_;
  int nc_ = 0;
  MatX H_;                         // nu Nc square: 2 (G'Qb G + E'Rb E + E'D'Sb D E)
  Eigen::LLT<MatX> llt_;           // of H_
  MatX Fx_, Fa_, Fr_, Fur_, Fup_;  // g = Fx x0 + Fa a + Fr x_ref + Fur u_ref + Fup u_prev
  VecX lo_, hi_;                   // bounds on the decision vector
  VecX warm_;                      // last solution
  struct Alglib;                   // the ALGLIB state, kept between solves
  std::unique_ptr<Alglib> qp_;
};

/// The stabilising solution P of the discrete algebraic Riccati equation
///   P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q
/// (A nx x nx, B nx x nu, Q nx x nx symmetric >= 0, R nu x nu symmetric > 0) by SLICOT's SB02OD:
/// the stable deflating subspace of the extended symplectic pencil, by QZ with reordering (Van Dooren
/// 1981). InputError for inconsistent sizes; RunError naming SB02OD's INFO and its meaning when it
/// fails (INFO 5 or 6: no stabilising solution, i.e. (A, B) not stabilisable or (A, Q) with an
/// unobservable mode on the unit circle).
DareSolution SolveDare(const MatX& A, const MatX& B, const MatX& Q, const MatX& R);

}  // namespace rovbench
