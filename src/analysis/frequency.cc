#include "rovbench/analysis/frequency.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
#include <vector>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

using Complex = std::complex<double>;

// Monic characteristic polynomial of A, highest power first, expanded from the eigenvalues as
// MATLAB's poly does: the eigenvalues are backward stable, whereas Faddeev-LeVerrier and other
// trace recursions lose all accuracy in the low-order coefficients for n around 10.
VecX CharacteristicPolynomial(const MatX& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(n + 1);
  c(0) = 1.0;
  if (n > 0) {
    const Eigen::EigenSolver<MatX> es(A, /*computeEigenvectors=*/false);
    if (es.info() != Eigen::Success)
      throw RunError("ToTransferFunction: the eigenvalue iteration did not converge");
    for (Eigen::Index k = 0; k < n; ++k) {
      const Complex lambda = es.eigenvalues()(k);
      for (Eigen::Index i = k + 1; i >= 1; --i) c(i) -= lambda * c(i - 1);
    }
  }
  // Complex eigenvalues come in exact conjugate pairs, so the imaginary parts are rounding only.
  return c.real();
}

}  // namespace

TransferFunction ToTransferFunction(const StateSpace& ss) {
  ValidateStateSpace(ss, "ToTransferFunction");
  const Eigen::Index m = ss.B.cols(), p = ss.C.rows();
  TransferFunction tf;
  tf.den = CharacteristicPolynomial(ss.A);
  tf.num.assign(static_cast<std::size_t>(p), std::vector<VecX>(static_cast<std::size_t>(m)));
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      // det(sI - A + b c) = det(sI - A) (1 + c (sI - A)^-1 b), so
      // num = poly(A - b c) - poly(A) + d poly(A) (MATLAB's ss2tf).
      const MatX closed = ss.A - ss.B.col(j) * ss.C.row(i);
      tf.num[i][j] = CharacteristicPolynomial(closed) + (ss.D(i, j) - 1.0) * tf.den;
    }
  }
  return tf;
}

VecX Logspace(double lo, double hi, int n) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    throw InputError(fmt::format("Logspace: decades {} and {} must be finite", lo, hi));
  }
  if (n < 0) throw InputError(fmt::format("Logspace: {} points requested", n));
  VecX w(n);
  if (n == 1) {
    w(0) = std::pow(10.0, hi);  // MATLAB's logspace(lo, hi, 1)
    return w;
  }
  for (int i = 0; i < n; ++i) w(i) = std::pow(10.0, lo + (hi - lo) * i / (n - 1));
  // lo + (hi - lo) can miss hi by an ulp; the ends are pinned as MATLAB's linspace pins them.
  if (n > 1) {
    w(0) = std::pow(10.0, lo);
    w(n - 1) = std::pow(10.0, hi);
  }
  return w;
}

void ValidateFrequencyGrid(const VecX& w_rad_s, const std::string& what) {
  if (w_rad_s.size() == 0) throw InputError(fmt::format("{}: the frequency grid is empty", what));
  for (Eigen::Index i = 0; i < w_rad_s.size(); ++i) {
    const double w = w_rad_s(i);
    if (!std::isfinite(w)) throw InputError(fmt::format("{}: frequency {} ({}) is not finite", what, i, w));
    if (w <= 0.0) throw InputError(fmt::format("{}: frequency {} ({} rad/s) is not positive", what, i, w));
    if (i > 0 && !(w > w_rad_s(i - 1))) {
      throw InputError(
          fmt::format("{}: the frequency grid is not strictly increasing at {} ({} after {} rad/s)", what, i,
                      w, w_rad_s(i - 1)));
    }
  }
}

std::vector<MatXc> FrequencyResponse(const StateSpace& ss, const VecX& w_rad_s) {
  ValidateStateSpace(ss, "FrequencyResponse");
  if (ss.sample_time_s > 0.0) {
    throw InputError(
        fmt::format("FrequencyResponse: the model is discrete-time (Ts = {} s); G(jw) needs a "
                    "continuous-time model",
                    ss.sample_time_s));
  }
  if (!w_rad_s.allFinite()) throw InputError("FrequencyResponse: a frequency is not finite");
  const Eigen::Index n = ss.A.rows();
  const MatXc A = ss.A.cast<Complex>(), B = ss.B.cast<Complex>(), C = ss.C.cast<Complex>();
  const MatXc D = ss.D.cast<Complex>();
  // A pencil singular to working precision gives a response that is rounding noise, not a number
  // worth plotting: refuse below a few ulps per dimension of reciprocal condition.
  const double rcond_min =
      10.0 * static_cast<double>(std::max<Eigen::Index>(n, 1)) * std::numeric_limits<double>::epsilon();
  std::vector<MatXc> out;
  out.reserve(static_cast<std::size_t>(w_rad_s.size()));
  for (Eigen::Index k = 0; k < w_rad_s.size(); ++k) {
    const double w = w_rad_s(k);
    if (n == 0) {
      out.push_back(D);
      continue;
    }
    const MatXc shifted = Complex(0.0, w) * MatXc::Identity(n, n) - A;
    const Eigen::PartialPivLU<MatXc> lu(shifted);
    const double rcond = lu.rcond();
    MatXc g;
    if (rcond >= rcond_min) g = C * lu.solve(B) + D;
    if (!(rcond >= rcond_min) || !g.allFinite()) {
      throw RunError(
          fmt::format("FrequencyResponse: jwI - A is singular at w = {} rad/s (an eigenvalue of A at "
                      "j{}; reciprocal condition number {:.3g})",
                      w, w, rcond));
    }
    out.push_back(std::move(g));
  }
  return out;
}

SigmaResult SingularValuesOverFrequency(const StateSpace& ss, const VecX& w_rad_s) {
  const std::vector<MatXc> g = FrequencyResponse(ss, w_rad_s);
  const Eigen::Index k = std::min(ss.B.cols(), ss.C.rows()), nw = w_rad_s.size();
  SigmaResult out;
  out.w_rad_s = w_rad_s;
  out.singular_values.resize(k, nw);
  out.condition_number.resize(nw);
  for (Eigen::Index i = 0; i < nw; ++i) {
    if (k == 0) {
      out.condition_number(i) = 0.0;  // MATLAB's cond([])
      continue;
    }
    // JacobiSVD returns the singular values in decreasing order.
    const VecX s = Eigen::JacobiSVD<MatXc>(g[static_cast<std::size_t>(i)]).singularValues();
    out.singular_values.col(i) = s;
    out.condition_number(i) = s(k - 1) == 0.0 ? std::numeric_limits<double>::infinity() : s(0) / s(k - 1);
  }
  return out;
}

StateSpace DiscretizeZoh(const StateSpace& ss, double Ts) {
  ValidateStateSpace(ss, "DiscretizeZoh");
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw InputError(fmt::format("DiscretizeZoh: sample time {} s is not finite and positive", Ts));
  }
  if (ss.sample_time_s > 0.0) {
    throw InputError(
        fmt::format("DiscretizeZoh: the model is already discrete-time (Ts = {} s)", ss.sample_time_s));
  }
  const Eigen::Index n = ss.A.rows(), m = ss.B.cols();
  // The input is constant over a period, so [x; u] obeys d/dt [x; u] = [A B; 0 0] [x; u]: one
  // matrix exponential gives Ad = e^{A Ts} and Bd = int_0^Ts e^{A t} dt B together, also for
  // singular A where the A^-1 (Ad - I) B formula fails.
  MatX aug = MatX::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = ss.A * Ts;
  aug.topRightCorner(n, m) = ss.B * Ts;
  const MatX e = aug.exp();
  if (!e.allFinite()) {
    throw RunError(fmt::format("DiscretizeZoh: e^(A Ts) overflows for Ts = {} s", Ts));
  }
  StateSpace out = ss;
  out.A = e.topLeftCorner(n, n);
  out.B = e.topRightCorner(n, m);
  out.sample_time_s = Ts;
  return out;
}

}  // namespace rovbench
