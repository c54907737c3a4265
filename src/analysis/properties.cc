#include "rovbench/analysis/properties.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"

// SLICOT and LAPACK are Fortran 77: every argument by reference, matrices column-major (Eigen's
// default, so MatX::data() can be passed with its row count as leading dimension), and gfortran
// appends one hidden length (size_t) per CHARACTER argument after the visible ones.
extern "C" {
void ab08nd_(const char* equil, const int* n, const int* m, const int* p, const double* a, const int* lda,
             const double* b, const int* ldb, const double* c, const int* ldc, const double* d,
             const int* ldd, int* nu, int* rank, int* dinfz, int* nkror, int* nkrol, int* infz, int* kronr,
             int* kronl, double* af, const int* ldaf, double* bf, const int* ldbf, const double* tol,
             int* iwork, double* dwork, const int* ldwork, int* info, std::size_t equil_len);
void tb01pd_(const char* job, const char* equil, const int* n, const int* m, const int* p, double* a,
             const int* lda, double* b, const int* ldb, double* c, const int* ldc, int* nr, const double* tol,
             int* iwork, double* dwork, const int* ldwork, int* info, std::size_t job_len,
             std::size_t equil_len);
void dggev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* b,
            const int* ldb, double* alphar, double* alphai, double* beta, double* vl, const int* ldvl,
            double* vr, const int* ldvr, double* work, const int* lwork, int* info, std::size_t jobvl_len,
            std::size_t jobvr_len);
}

namespace rovbench {
namespace {

using Complex = std::complex<double>;
using MatXc = Eigen::MatrixXcd;

constexpr double kEps = std::numeric_limits<double>::epsilon();

void RequireTolerance(double tol, const char* fn) {
  if (!std::isfinite(tol) || tol < 0.0)
    throw InputError(fmt::format("{}: tolerance {} is not finite and >= 0", fn, tol));
}

void RequireSquareFinite(const MatX& A, const char* fn) {
  if (A.rows() != A.cols())
    throw InputError(fmt::format("{}: A is {}x{}, not square", fn, A.rows(), A.cols()));
  if (!A.allFinite()) throw InputError(fmt::format("{}: A contains a non-finite entry", fn));
}

bool LessByRealThenImag(const Complex& a, const Complex& b) {
  return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
}

std::vector<Complex> SortedEigenvalues(const MatX& A, const char* fn) {
  if (A.rows() == 0) return {};
  const Eigen::EigenSolver<MatX> es(A, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success)
    throw RunError(fmt::format("{}: the eigenvalue iteration did not converge", fn));
  std::vector<Complex> ev(es.eigenvalues().data(), es.eigenvalues().data() + A.rows());
  std::sort(ev.begin(), ev.end(), LessByRealThenImag);
  return ev;
}

// Singular values above tol * sigma_max (a zero matrix has rank 0 whatever tol is).
int RelativeRank(const VecX& s, double tol) {
  if (s.size() == 0 || !(s(0) > 0.0)) return 0;
  int rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) rank += s(i) > tol * s(0) ? 1 : 0;
  return rank;
}

// Rank is invariant under scaling a block by a nonzero number, but the relative SVD tolerance is
// not: unit blocks stop a small B (thruster gains over inertias, ~1e-3) hiding behind lambda I - A.
template <typename M>
M UnitNorm(const M& block) {
  const double nrm = block.norm();
  return nrm > 0.0 ? M(block / nrm) : block;
}

std::string FormatComplex(const Complex& z) {
  if (z.imag() == 0.0) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g} {} {:.6g}i", z.real(), z.imag() < 0 ? '-' : '+', std::abs(z.imag()));
}

std::string Count(std::size_t k, const char* noun) {
  return fmt::format("{} {}{}", k, noun, k == 1 ? "" : "s");
}

}  // namespace

ModalAnalysis AnalyzeModes(const MatX& A, double tol) {
  RequireSquareFinite(A, "AnalyzeModes");
  RequireTolerance(tol, "AnalyzeModes");
  ModalAnalysis out;
  const Eigen::Index n = A.rows();
  if (n == 0) {
    out.stability = Stability::AsymptoticallyStable;
    out.verdict = "asymptotically stable: the model has no states";
    return out;
  }
  const std::vector<Complex> ev = SortedEigenvalues(A, "AnalyzeModes");
  double lam_max = 0.0;
  for (const Complex& z : ev) lam_max = std::max(lam_max, std::abs(z));
  const double axis = tol * std::max(1.0, lam_max);

  std::size_t n_right = 0;
  double max_re = -std::numeric_limits<double>::infinity();
  std::vector<Complex> on_axis;
  for (const Complex& z : ev) {
    Mode mode;
    mode.eigenvalue = z;
    mode.natural_frequency_rad_s = std::abs(z);
    // An eigenvalue within the axis tolerance of 0 is the zero eigenvalue as far as the data can
    // tell (the book model's undamped roll mode comes out as +1e-21): the lambda = 0 convention
    // applies, rather than a damping of -1 or a time constant of 1e21 s from the rounding's sign.
    const bool at_zero = mode.natural_frequency_rad_s <= axis;
    mode.damping_ratio = at_zero ? 1.0 : -z.real() / mode.natural_frequency_rad_s;
    mode.time_constant_s =
        !at_zero && z.real() < 0.0 ? -1.0 / z.real() : std::numeric_limits<double>::infinity();
    out.modes.push_back(mode);
    max_re = std::max(max_re, z.real());
    if (std::abs(z.real()) <= axis) {
      on_axis.push_back(z);
    } else if (z.real() > 0.0) {
      ++n_right;
    }
  }
  if (n_right > 0) {
    out.stability = Stability::Unstable;
    out.verdict = fmt::format("unstable: {} with Re > {:g} (largest real part {:.6g})",
                              Count(n_right, "eigenvalue"), axis, max_re);
    return out;
  }

  // A defective eigenvalue is computed as a cluster spread by about eps^(1/k) (k its algebraic
  // multiplicity), so the on-axis eigenvalues are grouped far more loosely than `tol` before the
  // geometric multiplicity n - rank(lambda I - A) is compared with the cluster size.
  const double radius = std::max(tol, 1e-6) * std::max(1.0, lam_max);
  const double null_threshold = 10.0 * radius * std::max(1.0, A.norm());
  std::vector<bool> used(on_axis.size(), false);
  for (std::size_t i = 0; i < on_axis.size(); ++i) {
    if (used[i]) continue;
    Complex sum = 0.0;
    int algebraic = 0;
    for (std::size_t j = i; j < on_axis.size(); ++j) {
      if (!used[j] && std::abs(on_axis[j] - on_axis[i]) <= radius) {
        used[j] = true;
        sum += on_axis[j];
        ++algebraic;
      }
    }
    const Complex lambda = sum / static_cast<double>(algebraic);
    const MatXc shifted = lambda * MatXc::Identity(n, n) - A.cast<Complex>();
    const VecX s = Eigen::JacobiSVD<MatXc>(shifted).singularValues();
    int geometric = 0;
    for (Eigen::Index k = 0; k < s.size(); ++k) geometric += s(k) <= null_threshold ? 1 : 0;
    if (geometric < algebraic) {
      out.stability = Stability::Unstable;
      out.verdict = fmt::format(
          "unstable: eigenvalue {} on the imaginary axis is not semisimple (algebraic multiplicity {}, "
          "geometric {})",
          FormatComplex(lambda), algebraic, geometric);
      return out;
    }
  }
  if (!on_axis.empty()) {
    out.stability = Stability::MarginallyStable;
    const bool all_at_zero =
        std::all_of(on_axis.begin(), on_axis.end(), [&](const Complex& z) { return std::abs(z) <= axis; });
    out.verdict =
        all_at_zero
            ? fmt::format("marginally stable: {} at 0 (|Re| <= {:g})", Count(on_axis.size(), "eigenvalue"),
                          axis)
            : fmt::format("marginally stable: {} on the imaginary axis (|Re| <= {:g}), all semisimple",
                          Count(on_axis.size(), "eigenvalue"), axis);
    return out;
  }
  out.stability = Stability::AsymptoticallyStable;
  out.verdict = fmt::format("asymptotically stable: all {} have Re < 0 (largest real part {:.6g})",
                            Count(ev.size(), "eigenvalue"), max_re);
  return out;
}

std::vector<std::complex<double>> TransmissionZeros(const StateSpace& ss) {
  ValidateStateSpace(ss, "TransmissionZeros");
  const int n = ss.state_count(), m = ss.input_count(), p = ss.output_count();
  // With no inputs or no outputs there is no transfer matrix whose zeros could be meant (the
  // Rosenbrock pencil would report the uncontrollable or unobservable modes instead).
  if (n == 0 || m == 0 || p == 0) return {};

  const int lda = std::max(1, n), ldb = std::max(1, n), ldc = std::max(1, p), ldd = std::max(1, p);
  // LDAF = N + MAX(M,P) is what SLICOT 4.x required; the installed 5.0 and later ask only N + M.
  // The pencil is lambda BF - AF in 4.x and AF - lambda BF later: the same generalised eigenvalues.
  const int s = std::max(m, p);
  const int ldaf = std::max(1, n + s), ldbf = std::max(1, n + p);
  std::vector<double> af(static_cast<std::size_t>(ldaf) * (n + std::min(m, p)));
  std::vector<double> bf(static_cast<std::size_t>(ldbf) * (n + m));
  // The 4.x AB08ND scans INFZ downwards from N for DINFZ without a lower bound, reading INFZ(0)
  // when there are no infinite zeros; a nonzero sentinel in front keeps that read in bounds.
  std::vector<int> infz(static_cast<std::size_t>(n) + 2, 0);
  infz[0] = 1;
  std::vector<int> kronr(static_cast<std::size_t>(std::max(n, m)) + 1),
      kronl(static_cast<std::size_t>(std::max(n, p)) + 1);
  std::vector<int> iwork(static_cast<std::size_t>(s + n) + 1);
  // Balancing ('S') rescales the states of the compound matrix [B A; D C]: a diagonal similarity,
  // which leaves the zeros where they are, while AB08ND's rank decisions are made relative to the
  // norm of the whole compound matrix, so without it a B two or three orders smaller than A (as the
  // thruster columns are) is judged against A. Measured on test systems put in random orthogonal
  // times diagonal (1e-2..1e2) state coordinates: with 'S' a known zero came out to 2e-13, with 'N'
  // to 3e-10, and 'N' reported spurious zeros at tolerances where 'S' reported none.
  const char equil = 'S';
  // SLICOT's default rank tolerance, sqrt((N+P)(N+M)) eps, sits at the rounding level of the
  // reduction itself: in those coordinates it turned infinite zeros into spurious finite ones near
  // 1e14 in 5-7% of cases and lost a genuine zero in 0.2-0.4%; every tolerance from 1e-13 to 1e-9
  // got all of them right. A thousand times the default (about 1e-12 for these sizes) sits well
  // inside that band; only a D, B or C 1e-12 times smaller than the rest could be taken for zero.
  const double tol = 1000.0 * std::sqrt(static_cast<double>((n + p) * (n + m))) * kEps;
  int nu = 0, rank = 0, dinfz = 0, nkror = 0, nkrol = 0, info = 0;
  auto call = [&](double* dwork, int ldwork) {
    ab08nd_(&equil, &n, &m, &p, ss.A.data(), &lda, ss.B.data(), &ldb, ss.C.data(), &ldc, ss.D.data(), &ldd,
            &nu, &rank, &dinfz, &nkror, &nkrol, infz.data() + 1, kronr.data(), kronl.data(), af.data(), &ldaf,
            bf.data(), &ldbf, &tol, iwork.data(), dwork, &ldwork, &info, 1);
  };
  // Workspace query (SLICOT 5.0 and later; 4.x would reject LDWORK = -1), never below the documented
  // minimum's upper bound MAX(s,N) + MAX(3s-1,N+s).
  double optimal = 0.0;
  call(&optimal, -1);
  if (info != 0)
    throw RunError(fmt::format("TransmissionZeros: SLICOT AB08ND workspace query failed (INFO = {})", info));
  const int ldwork = std::max(static_cast<int>(optimal), std::max(s, n) + std::max(3 * s - 1, n + s));
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  call(dwork.data(), ldwork);
  if (info != 0) throw RunError(fmt::format("TransmissionZeros: SLICOT AB08ND failed (INFO = {})", info));
  if (nu == 0) return {};

  // Compact copies of the leading NU x NU parts for DGGEV.
  MatX pa(nu, nu), pb(nu, nu);
  for (int j = 0; j < nu; ++j) {
    for (int i = 0; i < nu; ++i) {
      pa(i, j) = af[static_cast<std::size_t>(j) * ldaf + i];
      pb(i, j) = bf[static_cast<std::size_t>(j) * ldbf + i];
    }
  }
  std::vector<double> alphar(nu), alphai(nu), beta(nu);
  const int one = 1, lwork = std::max(1, 8 * nu) + 64 * nu;
  std::vector<double> work(static_cast<std::size_t>(lwork));
  double dummy = 0.0;
  dggev_("N", "N", &nu, pa.data(), &nu, pb.data(), &nu, alphar.data(), alphai.data(), beta.data(), &dummy,
         &one, &dummy, &one, work.data(), &lwork, &info, 1, 1);
  if (info != 0) throw RunError(fmt::format("TransmissionZeros: LAPACK DGGEV failed (INFO = {})", info));
  std::vector<Complex> zeros;
  for (int i = 0; i < nu; ++i) {
    // BF is invertible by construction, so beta = 0 (an infinite eigenvalue) would only be
    // rounding; such values are not finite zeros.
    if (beta[i] == 0.0) continue;
    const Complex z(alphar[i] / beta[i], alphai[i] / beta[i]);
    if (std::isfinite(z.real()) && std::isfinite(z.imag())) zeros.push_back(z);
  }
  std::sort(zeros.begin(), zeros.end(), LessByRealThenImag);
  return zeros;
}

RankResult ControllabilityRank(const MatX& A, const MatX& B, double tol) {
  RequireSquareFinite(A, "ControllabilityRank");
  RequireTolerance(tol, "ControllabilityRank");
  if (B.rows() != A.rows()) {
    throw InputError(fmt::format("ControllabilityRank: B has {} rows, A has {}", B.rows(), A.rows()));
  }
  if (!B.allFinite()) throw InputError("ControllabilityRank: B contains a non-finite entry");
  const Eigen::Index n = A.rows(), m = B.cols();
  RankResult out;
  out.full = static_cast<int>(n);
  out.tolerance = tol;
  if (n == 0 || m == 0) {
    out.singular_values = VecX::Zero(0);
    return out;
  }
  MatX ctrb(n, n * m);
  MatX block = B;
  for (Eigen::Index k = 0; k < n; ++k) {
    // Normalising the running block gives the same unit blocks as normalising A^k B would, and
    // keeps A^k from overflowing or underflowing for large n.
    block = UnitNorm(block);
    ctrb.middleCols(k * m, m) = block;
    block = A * block;
  }
  out.singular_values = Eigen::JacobiSVD<MatX>(ctrb).singularValues();
  out.rank = RelativeRank(out.singular_values, tol);
  return out;
}

RankResult ObservabilityRank(const MatX& A, const MatX& C, double tol) {
  RequireSquareFinite(A, "ObservabilityRank");
  if (C.cols() != A.rows()) {
    throw InputError(fmt::format("ObservabilityRank: C has {} columns, A has {} rows", C.cols(), A.rows()));
  }
  // [C; CA; ...] is the transpose of the controllability matrix of (A', C'): same singular values.
  return ControllabilityRank(A.transpose(), C.transpose(), tol);
}

std::vector<PbhResult> PbhTest(const MatX& A, const MatX& B, const MatX& C, double tol) {
  RequireSquareFinite(A, "PbhTest");
  RequireTolerance(tol, "PbhTest");
  const Eigen::Index n = A.rows();
  if (B.rows() != n) throw InputError(fmt::format("PbhTest: B has {} rows, A has {}", B.rows(), n));
  if (C.cols() != n) throw InputError(fmt::format("PbhTest: C has {} columns, A has {} rows", C.cols(), n));
  if (!B.allFinite() || !C.allFinite()) throw InputError("PbhTest: B or C contains a non-finite entry");
  const std::vector<Complex> ev = SortedEigenvalues(A, "PbhTest");
  double lam_max = 0.0;
  for (const Complex& z : ev) lam_max = std::max(lam_max, std::abs(z));
  const double merge = tol * std::max(1.0, lam_max);

  std::vector<Complex> distinct;
  std::vector<int> members;
  for (const Complex& z : ev) {
    bool merged = false;
    for (std::size_t k = 0; k < distinct.size() && !merged; ++k) {
      if (std::abs(z - distinct[k] / static_cast<double>(members[k])) <= merge) {
        distinct[k] += z;
        ++members[k];
        merged = true;
      }
    }
    if (!merged) {
      distinct.push_back(z);
      members.push_back(1);
    }
  }

  const MatXc bc = UnitNorm(MatXc(B.cast<Complex>())), cc = UnitNorm(MatXc(C.cast<Complex>()));
  std::vector<PbhResult> out;
  for (std::size_t k = 0; k < distinct.size(); ++k) {
    PbhResult r;
    r.eigenvalue = distinct[k] / static_cast<double>(members[k]);
    const MatXc shifted = UnitNorm(MatXc(r.eigenvalue * MatXc::Identity(n, n) - A.cast<Complex>()));
    MatXc ctrl(n, n + B.cols()), obsv(n + C.rows(), n);
    ctrl << shifted, bc;
    obsv << shifted, cc;
    r.controllability_rank = RelativeRank(Eigen::JacobiSVD<MatXc>(ctrl).singularValues(), tol);
    r.observability_rank = RelativeRank(Eigen::JacobiSVD<MatXc>(obsv).singularValues(), tol);
    r.controllable = r.controllability_rank == n;
    r.observable = r.observability_rank == n;
    out.push_back(r);
  }
  return out;
}

double ConditionNumber(const MatX& A) {
  if (!A.allFinite()) throw InputError("ConditionNumber: the matrix contains a non-finite entry");
  if (A.size() == 0) return 0.0;  // MATLAB's cond([])
  const VecX s = Eigen::JacobiSVD<MatX>(A).singularValues();
  const double smin = s(s.size() - 1);
  return smin == 0.0 ? std::numeric_limits<double>::infinity() : s(0) / smin;
}

StateSpace MinimalRealization(const StateSpace& ss, double tol) {
  ValidateStateSpace(ss, "MinimalRealization");
  RequireTolerance(tol, "MinimalRealization");
  const int n = ss.state_count(), m = ss.input_count(), p = ss.output_count();
  const int s = std::max(m, p);
  // TB01PD works on the dual as well, so B needs MAX(M,P) columns and C MAX(M,P) rows of room.
  const int lda = std::max(1, n), ldb = std::max(1, n), ldc = std::max({1, m, p});
  std::vector<double> a(static_cast<std::size_t>(lda) * std::max(1, n), 0.0);
  std::vector<double> b(static_cast<std::size_t>(ldb) * std::max(1, s), 0.0);
  std::vector<double> c(static_cast<std::size_t>(ldc) * std::max(1, n), 0.0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) a[static_cast<std::size_t>(j) * lda + i] = ss.A(i, j);
    for (int i = 0; i < p; ++i) c[static_cast<std::size_t>(j) * ldc + i] = ss.C(i, j);
  }
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < n; ++i) b[static_cast<std::size_t>(j) * ldb + i] = ss.B(i, j);
  }
  std::vector<int> iwork(static_cast<std::size_t>(n + s) + 1);
  const int ldwork = std::max(1, n + std::max(n, 3 * s)) + 64 * (n + s);
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  int nr = 0, info = 0;
  // TB01UD's own default (tol <= 0) is n^2 eps, and the first staircase leaves rounding of about
  // that size in the blocks the second one must rank as zero: with it, a rotated diag(-1,-2,-3)
  // with one uncontrollable and one unobservable mode kept more than the 1 minimal state in 564 of
  // 5000 random rotations. sqrt(eps) (MATLAB's minreal) never failed there.
  const double used_tol = tol > 0.0 ? tol : std::sqrt(kEps);
  // No balancing: without it every transformation is orthogonal, so (Ar, Br, Cr) is the input's
  // controllable and observable part in orthonormal coordinates, as well conditioned as the input;
  // TB01ID's powers-of-ten scaling would leave a non-orthogonal, unrecorded change of coordinates.
  tb01pd_("M", "N", &n, &m, &p, a.data(), &lda, b.data(), &ldb, c.data(), &ldc, &nr, &used_tol, iwork.data(),
          dwork.data(), &ldwork, &info, 1, 1);
  if (info != 0) throw RunError(fmt::format("MinimalRealization: SLICOT TB01PD failed (INFO = {})", info));

  StateSpace out;
  out.A.resize(nr, nr);
  out.B.resize(nr, m);
  out.C.resize(p, nr);
  for (int j = 0; j < nr; ++j) {
    for (int i = 0; i < nr; ++i) out.A(i, j) = a[static_cast<std::size_t>(j) * lda + i];
    for (int i = 0; i < p; ++i) out.C(i, j) = c[static_cast<std::size_t>(j) * ldc + i];
  }
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < nr; ++i) out.B(i, j) = b[static_cast<std::size_t>(j) * ldb + i];
  }
  out.D = ss.D;
  for (int i = 0; i < nr; ++i) out.states.push_back("x" + std::to_string(i + 1));
  out.inputs = ss.inputs;
  out.outputs = ss.outputs;
  out.sample_time_s = ss.sample_time_s;
  return out;
}

const char* StabilityName(Stability s) {
  switch (s) {
    case Stability::AsymptoticallyStable:
      return "asymptotically stable";
    case Stability::MarginallyStable:
      return "marginally stable";
    case Stability::Unstable:
      return "unstable";
  }
  return "unknown";
}

}  // namespace rovbench
