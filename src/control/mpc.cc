#include "rovbench/control/mpc.h"

#include <fmt/format.h>
#include <libalglib/optimization.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "rovbench/common/errors.h"

// SLICOT is Fortran 77: every argument by reference, matrices column-major (Eigen's default, so
// MatX::data() can be passed with its row count as leading dimension), and gfortran appends one hidden
// length (size_t) per CHARACTER argument after the visible ones (as in src/analysis/properties.cc).
extern "C" {
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl,
             const char* sort, const int* n, const int* m, const int* p, double* a, const int* lda, double* b,
             const int* ldb, double* q, const int* ldq, double* r, const int* ldr, const double* l,
             const int* ldl, double* rcond, double* x, const int* ldx, double* alfar, double* alfai,
             double* beta, double* s, const int* lds, double* t, const int* ldt, double* u, const int* ldu,
             const double* tol, int* iwork, double* dwork, const int* ldwork, int* bwork, int* info,
             std::size_t dico_len, std::size_t jobb_len, std::size_t fact_len, std::size_t uplo_len,
             std::size_t jobl_len, std::size_t sort_len);
}

namespace rovbench {

const char* MpcSolverName(MpcSolver s) {
  switch (s) {
    case MpcSolver::Auto:
      return "auto";
    case MpcSolver::QuickQp:
      return "quickqp";
    case MpcSolver::Bleic:
      return "bleic";
    case MpcSolver::DenseIpm:
      return "dense-ipm";
  }
  return "?";
}

namespace {

// Why SB02OD gave no solution, by its INFO (SLICOT's documentation of the routine).
const char* Sb02odReason(int info) {
  switch (info) {
    case 1:
      return "the extended matrix pencil is singular, possibly by rounding";
    case 2:
      return "the QZ algorithm failed";
    case 3:
      return "reordering the generalised eigenvalues failed";
    case 4:
      return "after reordering, rounding moved eigenvalues across the unit circle";
    case 5:
      return "the stable deflating subspace does not have dimension nx: no stabilising solution "
             "(is (A, B) stabilisable, and has (A, Q) no unobservable mode on the unit circle?)";
    case 6:
      return "the subspace basis U1 is singular (RCOND < eps): no stabilising solution "
             "(is (A, B) stabilisable, and has (A, Q) no unobservable mode on the unit circle?)";
    default:
      return "an argument was rejected";
  }
}

}  // namespace

DareSolution SolveDare(const MatX& A, const MatX& B, const MatX& Q, const MatX& R) {
  const Eigen::Index nx = A.rows(), nu = B.cols();
  if (nx < 1 || A.cols() != nx || B.rows() != nx || nu < 1 || Q.rows() != nx || Q.cols() != nx ||
      R.rows() != nu || R.cols() != nu) {
    throw InputError(
        fmt::format("SolveDare: A must be n x n, B n x m, Q n x n and R m x m (got A {}x{}, "
                    "B {}x{}, Q {}x{}, R {}x{})",
                    A.rows(), A.cols(), B.rows(), B.cols(), Q.rows(), Q.cols(), R.rows(), R.cols()));
  }
  const int n = static_cast<int>(nx), m = static_cast<int>(nu), p = 0, one = 1;
  const int nn = 2 * n, nnm = 2 * n + m;
  // The inputs whitened, u = L^-T w with R = L L': B L^-T and I give the same P (the equation sees B
  // only through B (R + B'PB)^-1 B'). SB02OD scales Q and R by one common factor, so a problem whose
  // inputs are in tiny units (R ~ 1e11, B ~ 1e5: the decentralised MPC's scaled loops) would keep its
  // imbalance, and the symplectic pencil's eigenvalues near the unit circle could land on the wrong
  // side (INFO = 5 on the perron-frobenius preset's yaw loop without it).
  const Eigen::LLT<MatX> r_llt(R);
  if (r_llt.info() != Eigen::Success) throw InputError("SolveDare: R must be symmetric positive definite");
  MatX b = r_llt.matrixU().solve<Eigen::OnTheRight>(B);  // B L^-T = B U^-1 with U = L'
  // Copies: SB02OD scales Q and R in place (and restores them), and the arguments are const here.
  MatX a = A, q = Q, r = MatX::Identity(nu, nu), x(nx, nx), s(nnm, nnm), t(nnm, nn), u(nn, nn);
  const double l = 0.0, tol = 0.0;  // L = 0 (JOBL = 'Z'); TOL <= 0: SLICOT's default, eps
  std::vector<double> alfar(nn), alfai(nn), beta(nn);
  std::vector<int> iwork(static_cast<std::size_t>(std::max({1, m, nn})));
  std::vector<int> bwork(static_cast<std::size_t>(nn));  // LOGICAL: gfortran's default kind is 4 bytes
  // The documented minimum, and room for LAPACK's blocked QZ (SLICOT 5.0's SB02OD has no LDWORK = -1
  // query); the matrices are tiny, so the extra space costs nothing.
  const int ldwork = std::max({7 * (nn + 1) + 16, 16 * n, nnm, 3 * m}) + 64 * nnm;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  double rcond = 0.0;
  int info = 0;
  // DICO 'D' discrete, JOBB 'B' (B and R given), FACT 'N' (Q and R themselves), UPLO 'U', JOBL 'Z',
  // SORT 'S' (stable eigenvalues first: the stabilising solution).
  sb02od_("D", "B", "N", "U", "Z", "S", &n, &m, &p, a.data(), &n, b.data(), &n, q.data(), &n, r.data(), &m,
          &l, &one, &rcond, x.data(), &n, alfar.data(), alfai.data(), beta.data(), s.data(), &nnm, t.data(),
          &nnm, u.data(), &nn, &tol, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1,
          1);
  if (info != 0) {
    throw RunError(
        fmt::format("MPC: the Riccati equation has no solution: SLICOT SB02OD failed (INFO = {}: {})", info,
                    Sb02odReason(info)));
  }
  DareSolution out;
  out.P = 0.5 * (x + x.transpose());  // X = U2 U1^-1 is symmetric in exact arithmetic only
  out.rcond = rcond;
  const MatX PA = out.P * A, PB = out.P * B;
  const MatX gain = (R + B.transpose() * PB).ldlt().solve(PB.transpose() * A);  // (R + B'PB)^-1 B'PA
  const MatX residual = A.transpose() * PA - A.transpose() * PB * gain + Q - out.P;
  out.residual = residual.norm() / std::max(1.0, out.P.norm());
  if (!out.P.allFinite() || !std::isfinite(out.residual)) {
    throw RunError("MPC: the Riccati equation has no solution: SLICOT SB02OD returned a non-finite P");
  }
  return out;
}

struct LinearMpc::Alglib {
  alglib::minqpstate state;
  alglib::minqpreport report;
  alglib::real_1d_array x, g, lo, hi, al, au, start;
  alglib::real_2d_array C;
  bool has_rate = false;
};

namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw InputError("MPC: " + what);
}

alglib::real_1d_array ToAlglib(const VecX& v) {
  alglib::real_1d_array a;
  a.setcontent(static_cast<alglib::ae_int_t>(v.size()), v.data());
  return a;
}

}  // namespace

LinearMpc::LinearMpc(const MpcProblem& problem, MpcSolver solver) : p_(problem), solver_(solver) {
  const Eigen::Index nx = p_.A.rows(), nu = p_.B.cols();
  const int N = p_.horizon;
  Require(nx > 0 && p_.A.cols() == nx && p_.B.rows() == nx && nu > 0, "A must be nx x nx and B nx x nu");
  Require(N >= 1 && N <= 1000, fmt::format("the horizon must be 1..1000, got {}", N));
  nc_ = p_.control_horizon == 0 ? N : p_.control_horizon;
  Require(nc_ >= 1 && nc_ <= N, fmt::format("the control horizon must be 1..{}, got {}", N, nc_));
  Require(p_.Q.rows() == nx && p_.Q.cols() == nx, "Q must be nx x nx");
  Require(p_.R.rows() == nu && p_.R.cols() == nu, "R must be nu x nu");
  if (p_.S.size() == 0) p_.S = MatX::Zero(nu, nu);
  Require(p_.S.rows() == nu && p_.S.cols() == nu, "S must be nu x nu");
  Require(p_.A.allFinite() && p_.B.allFinite() && p_.Q.allFinite() && p_.R.allFinite() && p_.S.allFinite(),
          "the model and weights must be finite");
  Require(p_.R.llt().info() == Eigen::Success, "R must be symmetric positive definite");
  Require(p_.u_min.size() == nu && p_.u_max.size() == nu, "u_min and u_max need nu entries");
  for (Eigen::Index i = 0; i < nu; ++i) {
    Require(!std::isnan(p_.u_min(i)) && !std::isnan(p_.u_max(i)) && p_.u_min(i) <= p_.u_max(i),
            fmt::format("input {}: u_min must be <= u_max", i + 1));
  }
  if (p_.du_max.size() > 0) {
    Require(p_.du_max.size() == nu && (p_.du_max.array() > 0.0).all(), "du_max needs nu positive entries");
  }
  if (p_.P.size() == 0) {
    dare_ = SolveDare(p_.A, p_.B, p_.Q, p_.R);
    p_.P = dare_.P;
  } else {
    dare_.residual = dare_.rcond = std::numeric_limits<double>::quiet_NaN();
  }
  Require(p_.P.rows() == nx && p_.P.cols() == nx && p_.P.allFinite(), "P must be nx x nx and finite");
  if (solver_ == MpcSolver::Auto) solver_ = p_.du_max.size() > 0 ? MpcSolver::Bleic : MpcSolver::QuickQp;
  Require(!(solver_ == MpcSolver::QuickQp && p_.du_max.size() > 0),
          "QuickQP handles bounds only; rate limits need bleic or dense-ipm");

  // Condensed prediction over X = [x_1; ...; x_N]: X = Phi x0 + Gam E U + Psi a.
  const Eigen::Index nU = nu * nc_;
  MatX Phi(nx * N, nx), Psi(nx * N, nx), Gam = MatX::Zero(nx * N, nu * N);
  MatX Ak = MatX::Identity(nx, nx), sum = MatX::Zero(nx, nx);
  std::vector<MatX> AkB;  // A^k B
  for (int k = 0; k < N; ++k) {
    sum += Ak;
    AkB.push_back(Ak * p_.B);
    Ak = p_.A * Ak;
    Phi.block(k * nx, 0, nx, nx) = Ak;
    Psi.block(k * nx, 0, nx, nx) = sum;
  }
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j <= k; ++j) Gam.block(k * nx, j * nu, nx, nu) = AkB[static_cast<std::size_t>(k - j)];
  }
  MatX E = MatX::Zero(nu * N, nU);  // move blocking: u_k = u_{min(k, Nc-1)}
  for (int k = 0; k < N; ++k) E.block(k * nu, std::min(k, nc_ - 1) * nu, nu, nu).setIdentity();
  MatX D = MatX::Identity(nu * N, nu * N);  // Delta u_k = u_k - u_{k-1}
  for (int k = 1; k < N; ++k) D.block(k * nu, (k - 1) * nu, nu, nu) = -MatX::Identity(nu, nu);
  MatX Qb = MatX::Zero(nx * N, nx * N), Rb = MatX::Zero(nu * N, nu * N), Sb = Rb;
  for (int k = 0; k < N; ++k) {
    Qb.block(k * nx, k * nx, nx, nx) = k + 1 == N ? p_.P : p_.Q;
    Rb.block(k * nu, k * nu, nu, nu) = p_.R;
    Sb.block(k * nu, k * nu, nu, nu) = p_.S;
  }
  const MatX G = Gam * E, DE = D * E;
  const MatX GQ = G.transpose() * Qb;
  H_ = 2.0 * (GQ * G + E.transpose() * Rb * E + DE.transpose() * Sb * DE);
  H_ = 0.5 * (H_ + H_.transpose());
  llt_.compute(H_);
  Require(llt_.info() == Eigen::Success, "the condensed Hessian is not positive definite");
  MatX Ir(nx * N, nx), Iu(nu * N, nu), Z = MatX::Zero(nu * N, nu);
  for (int k = 0; k < N; ++k) {
    Ir.block(k * nx, 0, nx, nx).setIdentity();
    Iu.block(k * nu, 0, nu, nu).setIdentity();
  }
  Z.topRows(nu).setIdentity();
  Fx_ = 2.0 * GQ * Phi;
  Fa_ = 2.0 * GQ * Psi;
  Fr_ = -2.0 * GQ * Ir;
  Fur_ = -2.0 * E.transpose() * Rb * Iu;
  Fup_ = -2.0 * DE.transpose() * Sb * Z;

  lo_.resize(nU);
  hi_.resize(nU);
  for (int k = 0; k < nc_; ++k) {
    lo_.segment(k * nu, nu) = p_.u_min;
    hi_.segment(k * nu, nu) = p_.u_max;
  }
  Reset();
}

void LinearMpc::Reset() {
  const Eigen::Index nu = p_.B.cols(), nU = nu * nc_;
  warm_ = VecX::Zero(nU).cwiseMax(lo_).cwiseMin(hi_);
  // A new ALGLIB state rather than the old one reused: BLEIC keeps its inner optimiser between calls
  // and restarts it instead of building it, so the first solve after a reset would rely on that
  // restart being exact to match the first solve of a new LinearMpc (it was, in the tests: the
  // warm start above is what differed).
  qp_ = std::make_unique<Alglib>();
  Alglib& q = *qp_;
  alglib::minqpcreate(nU, q.state);
  alglib::real_2d_array h;
  h.setlength(nU, nU);
  for (Eigen::Index i = 0; i < nU; ++i) {
    for (Eigen::Index j = 0; j < nU; ++j) h(i, j) = H_(i, j);
  }
  alglib::minqpsetquadraticterm(q.state, h, true);
  alglib::minqpsetscaleautodiag(q.state);
  switch (solver_) {
    case MpcSolver::QuickQp:
      alglib::minqpsetalgoquickqp(q.state, 0.0, 0.0, 1e-9, 0, true);
      break;
    case MpcSolver::Bleic:
      alglib::minqpsetalgobleic(q.state, 0.0, 0.0, 1e-9, 0);
      break;
    case MpcSolver::DenseIpm:
      alglib::minqpsetalgodenseipm(q.state, 1e-9);
      break;
    case MpcSolver::Auto:
      break;
  }
  q.has_rate = p_.du_max.size() > 0 && nc_ > 1;
  if (q.has_rate) {  // -du <= u_k - u_{k-1} <= du for k = 1..Nc-1; k = 0 enters the bounds
    const Eigen::Index rows = nu * (nc_ - 1);
    q.C.setlength(rows, nU);
    q.al.setlength(rows);
    q.au.setlength(rows);
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (Eigen::Index c = 0; c < nU; ++c) q.C(r, c) = 0.0;
      q.C(r, r + nu) = 1.0;
      q.C(r, r) = -1.0;
      q.al(r) = -p_.du_max(r % nu);
      q.au(r) = p_.du_max(r % nu);
    }
    alglib::minqpsetlc2dense(q.state, q.C, q.al, q.au, rows);
  }
}

LinearMpc::~LinearMpc() = default;

void LinearMpc::SetInputBounds(const VecX& u_min, const VecX& u_max) {
  const Eigen::Index nu = p_.B.cols();
  Require(u_min.size() == nu && u_max.size() == nu, "u_min and u_max need nu entries");
  for (Eigen::Index i = 0; i < nu; ++i) {
    Require(!std::isnan(u_min(i)) && !std::isnan(u_max(i)) && u_min(i) <= u_max(i),
            fmt::format("input {}: u_min must be <= u_max", i + 1));
  }
  p_.u_min = u_min;
  p_.u_max = u_max;
  for (int k = 0; k < nc_; ++k) {
    lo_.segment(k * nu, nu) = u_min;
    hi_.segment(k * nu, nu) = u_max;
  }
}

VecX LinearMpc::Gradient(const VecX& x0, const VecX& u_prev, const VecX& x_ref, const VecX& u_ref,
                         const VecX& a) const {
  VecX g = Fx_ * x0 + Fr_ * x_ref + Fur_ * u_ref + Fup_ * u_prev;
  if (a.size() > 0) g += Fa_ * a;
  return g;
}

VecX LinearMpc::UnconstrainedMoves(const VecX& x0, const VecX& u_prev, const VecX& x_ref, const VecX& u_ref,
                                   const VecX& a) const {
  return -llt_.solve(Gradient(x0, u_prev, x_ref, u_ref, a));
}

bool LinearMpc::Feasible(const VecX& U, const VecX& u_prev) const {
  const Eigen::Index nu = p_.B.cols();
  constexpr double kTol = 1e-9;
  if (((U - lo_).array() < -kTol).any() || ((hi_ - U).array() < -kTol).any()) return false;
  if (p_.du_max.size() == 0) return true;
  VecX prev = u_prev;
  for (int k = 0; k < nc_; ++k) {
    const VecX uk = U.segment(k * nu, nu);
    if (((uk - prev).cwiseAbs() - p_.du_max).maxCoeff() > kTol) return false;
    prev = uk;
  }
  return true;
}

MpcSolution LinearMpc::Solve(const VecX& x0, const VecX& u_prev, const VecX& x_ref, const VecX& u_ref,
                             const VecX& a) {
  const Eigen::Index nx = p_.A.rows(), nu = p_.B.cols(), nU = nu * nc_;
  if (x0.size() != nx || x_ref.size() != nx || u_prev.size() != nu || u_ref.size() != nu ||
      (a.size() != 0 && a.size() != nx)) {
    throw RunError(
        fmt::format("MPC: wrong vector sizes (x0 {}, x_ref {}, u_prev {}, u_ref {}, a {}; nx {}, nu {})",
                    x0.size(), x_ref.size(), u_prev.size(), u_ref.size(), a.size(), nx, nu));
  }
  MpcSolution sol;
  if (!x0.allFinite() || !u_prev.allFinite() || !x_ref.allFinite() || !u_ref.allFinite() ||
      (a.size() > 0 && !a.allFinite())) {
    sol.status = "non-finite input to the solver";
    return sol;
  }
  const VecX g = Gradient(x0, u_prev, x_ref, u_ref, a);
  // Within the constraints the unconstrained optimum is the QP's solution: one Cholesky solve.
  VecX U = -llt_.solve(g);
  if (U.allFinite() && Feasible(U, u_prev)) {
    sol.ok = true;
    sol.status = "unconstrained";
    sol.moves = U;
    sol.cost = Cost(U, g);
    warm_ = U;
    return sol;
  }
  Alglib& q = *qp_;
  VecX lo = lo_, hi = hi_;
  if (p_.du_max.size() > 0) {  // the first move's rate limit is a bound
    lo.head(nu) = lo.head(nu).cwiseMax(u_prev - p_.du_max);
    hi.head(nu) = hi.head(nu).cwiseMin(u_prev + p_.du_max);
  }
  if (((hi - lo).array() < 0.0).any()) {
    // No first move satisfies both the bounds and the rate limit: infeasible before any
    // iteration (ALGLIB would report the same, -3, after work).
    sol.status = "infeasible";
    sol.termination = -3;
    return sol;
  }
  // Warm start: the previous plan shifted by one move, inside the bounds.
  VecX start(nU);
  for (int k = 0; k < nc_; ++k) start.segment(k * nu, nu) = warm_.segment(std::min(k + 1, nc_ - 1) * nu, nu);
  start = start.cwiseMax(lo).cwiseMin(hi);
  try {
    q.g = ToAlglib(g);
    q.lo = ToAlglib(lo);
    q.hi = ToAlglib(hi);
    q.start = ToAlglib(start);
    alglib::minqpsetlinearterm(q.state, q.g);
    alglib::minqpsetbc(q.state, q.lo, q.hi);
    alglib::minqpsetstartingpoint(q.state, q.start);
    alglib::minqpoptimize(q.state);
    alglib::minqpresults(q.state, q.x, q.report);
  } catch (const alglib::ap_error& e) {
    sol.status = fmt::format("solver failure (ALGLIB: {})", e.msg);
    return sol;
  }
  sol.termination = static_cast<int>(q.report.terminationtype);
  if (sol.termination <= 0) {
    sol.status = sol.termination == -3 || sol.termination == -2
                     ? "infeasible"
                     : fmt::format("solver failure (code {})", sol.termination);
    return sol;
  }
  for (Eigen::Index i = 0; i < nU; ++i) U(i) = q.x(i);
  // Bounds hold to rounding in ALGLIB's active-set methods; clip so that "never outside the limits"
  // is exact, and refuse a result that is not finite or not (nearly) feasible.
  U = U.cwiseMax(lo).cwiseMin(hi);
  if (!U.allFinite() || !Feasible(U, u_prev)) {
    sol.status = fmt::format("solver failure (infeasible result, code {})", sol.termination);
    return sol;
  }
  sol.ok = true;
  sol.status = "optimal";
  sol.moves = U;
  sol.cost = Cost(U, g);
  warm_ = U;
  return sol;
}

}  // namespace rovbench
