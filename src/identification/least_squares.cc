#include "rovbench/identification/least_squares.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>
#include <string>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

// Pivots below this fraction of the largest (after unit-norm column scaling) count as zero.
constexpr double kRankTolerance = 1e-10;

void CheckFinite(const MatX& m, const char* what, const char* name) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        if (m.cols() == 1) {
          throw InputError(
              fmt::format("{}: {} has a non-finite entry ({}) at row {}", what, name, m(i, j), i));
        }
        throw InputError(fmt::format("{}: {} has a non-finite entry ({}) at row {}, column {}", what, name,
                                     m(i, j), i, j));
      }
    }
  }
}

void CheckLambda(double lambda, const char* what) {
  // Written as a negated range test so that NaN fails it too.
  if (!(lambda > 0.0 && lambda <= 1.0)) {
    throw InputError(fmt::format("{}: the forgetting factor lambda = {} must lie in (0, 1]", what, lambda));
  }
}

void CheckCovariance(const MatX& P, Eigen::Index p, const char* what) {
  if (P.rows() != p || P.cols() != p) {
    throw InputError(fmt::format("{}: P0 is {}x{}, expected {}x{}", what, P.rows(), P.cols(), p, p));
  }
  CheckFinite(P, what, "P0");
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, P.cwiseAbs().maxCoeff())) {
    throw InputError(fmt::format("{}: P0 is not symmetric", what));
  }
  Eigen::LLT<MatX> llt(P);
  if (llt.info() != Eigen::Success) throw InputError(fmt::format("{}: P0 is not positive definite", what));
}

// QR of A with its columns scaled to unit norm: the scaling makes the rank test independent of the
// columns' units (a thrust in N next to a velocity in m/s) and improves the conditioning.
struct ScaledQr {
  VecX scale;  // column j of A was multiplied by scale(j)
  Eigen::ColPivHouseholderQR<MatX> qr;
};

ScaledQr FactorScaled(const MatX& A) {
  ScaledQr s;
  s.scale.resize(A.cols());
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    const double n = A.col(j).norm();
    s.scale(j) = n > 0.0 ? 1.0 / n : 1.0;  // a zero column stays zero and the QR reports the rank
  }
  s.qr.setThreshold(kRankTolerance);
  s.qr.compute(A * s.scale.asDiagonal());
  return s;
}

void CheckRank(const ScaledQr& s, Eigen::Index rows, const char* what) {
  const Eigen::Index p = s.scale.size();
  if (s.qr.rank() < p) {
    throw InputError(fmt::format(
        "{}: the regressor matrix H ({} x {}) has rank {} < {} parameters: the columns are (nearly) "
        "linearly dependent, so the parameters are not identifiable from these data",
        what, rows, p, s.qr.rank(), p));
  }
}

}  // namespace

LeastSquaresFit LeastSquares(const MatX& H, const VecX& y) {
  constexpr const char* kWhat = "least squares";
  const Eigen::Index N = H.rows(), p = H.cols();
  if (p < 1 || N < 1) throw InputError(fmt::format("{}: H is empty ({} x {})", kWhat, N, p));
  if (y.size() != N) {
    throw InputError(fmt::format("{}: H has {} rows but y has {} entries", kWhat, N, y.size()));
  }
  CheckFinite(H, kWhat, "H");
  CheckFinite(y, kWhat, "y");
  if (N <= p) {
    throw InputError(
        fmt::format("{}: {} rows for {} parameters: at least {} are needed to estimate the residual variance",
                    kWhat, N, p, p + 1));
  }
  const ScaledQr s = FactorScaled(H);
  CheckRank(s, N, kWhat);

  LeastSquaresFit f;
  f.rows = static_cast<int>(N);
  f.params = static_cast<int>(p);
  f.theta = s.scale.asDiagonal() * s.qr.solve(y);
  f.residuals = y - H * f.theta;
  f.rss = f.residuals.squaredNorm();
  f.sigma2 = f.rss / static_cast<double>(N - p);

  // (H'H)^-1 = S Pi R^-1 R^-T Pi' S for H S Pi = Q R, without forming H'H.
  const MatX R = s.qr.matrixR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
  const MatX Rinv = R.template triangularView<Eigen::Upper>().solve(MatX::Identity(p, p));
  const MatX inner = s.qr.colsPermutation() * (Rinv * Rinv.transpose()) * s.qr.colsPermutation().transpose();
  f.covariance = f.sigma2 * (s.scale.asDiagonal() * inner * s.scale.asDiagonal());
  f.covariance = (0.5 * (f.covariance + f.covariance.transpose())).eval();  // eval: aliasing
  f.std_dev = f.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();

  const double sst = (y.array() - y.mean()).square().sum();
  const double sso = y.squaredNorm();
  f.r_squared = sst > 0.0 ? 1.0 - f.rss / sst : (f.rss == 0.0 ? 1.0 : 0.0);
  f.r_squared_origin = sso > 0.0 ? 1.0 - f.rss / sso : (f.rss == 0.0 ? 1.0 : 0.0);
  return f;
}

VecX ExponentiallyWeightedLeastSquares(const MatX& H, const VecX& y, double lambda, const VecX& theta0,
                                       const MatX& P0) {
  constexpr const char* kWhat = "exponentially weighted least squares";
  const Eigen::Index N = H.rows(), p = H.cols();
  if (p < 1) throw InputError(fmt::format("{}: H has no columns", kWhat));
  if (y.size() != N) {
    throw InputError(fmt::format("{}: H has {} rows but y has {} entries", kWhat, N, y.size()));
  }
  CheckLambda(lambda, kWhat);
  if (theta0.size() != p) {
    throw InputError(fmt::format("{}: theta0 has {} entries, expected {}", kWhat, theta0.size(), p));
  }
  CheckFinite(H, kWhat, "H");
  CheckFinite(y, kWhat, "y");
  CheckFinite(theta0, kWhat, "theta0");
  CheckCovariance(P0, p, kWhat);

  // Stack the weighted data rows over the prior written as a data block: with P0 = L L',
  // (theta - theta0)' P0^-1 (theta - theta0) = ||L^-1 theta - L^-1 theta0||^2.
  const MatX L = Eigen::LLT<MatX>(P0).matrixL();
  const MatX Linv = L.template triangularView<Eigen::Lower>().solve(MatX::Identity(p, p));
  MatX A(N + p, p);
  VecX b(N + p);
  for (Eigen::Index i = 0; i < N; ++i) {
    const double w = std::pow(lambda, 0.5 * static_cast<double>(N - 1 - i));
    A.row(i) = w * H.row(i);
    b(i) = w * y(i);
  }
  const double w0 = std::pow(lambda, 0.5 * static_cast<double>(N));
  A.bottomRows(p) = w0 * Linv;
  b.tail(p) = w0 * (Linv * theta0);
  const ScaledQr s = FactorScaled(A);
  CheckRank(s, N, kWhat);
  return s.scale.asDiagonal() * s.qr.solve(b);
}

RecursiveLeastSquares::RecursiveLeastSquares(int params, const RlsOptions& options)
    : lambda_(options.lambda), keep_history_(options.keep_history) {
  constexpr const char* kWhat = "recursive least squares";
  if (params < 1) throw InputError(fmt::format("{}: {} parameters (at least 1)", kWhat, params));
  CheckLambda(options.lambda, kWhat);
  if (options.theta0.size() == 0) {
    theta0_ = VecX::Zero(params);
  } else if (options.theta0.size() != params) {
    throw InputError(
        fmt::format("{}: theta0 has {} entries, expected {}", kWhat, options.theta0.size(), params));
  } else {
    CheckFinite(options.theta0, kWhat, "theta0");
    theta0_ = options.theta0;
  }
  if (options.P0.size() == 0) {
    if (!(options.p0_scale > 0.0 && std::isfinite(options.p0_scale))) {
      throw InputError(fmt::format("{}: p0_scale = {} must be positive and finite", kWhat, options.p0_scale));
    }
    P0_ = options.p0_scale * MatX::Identity(params, params);
  } else {
    CheckCovariance(options.P0, params, kWhat);
    P0_ = options.P0;
  }
  Reset();
}

void RecursiveLeastSquares::Reset() {
  theta_ = theta0_;
  P_ = P0_;
  updates_ = 0;
  theta_history_.clear();
  error_history_.clear();
}

double RecursiveLeastSquares::Update(const VecX& h, double y) {
  constexpr const char* kWhat = "recursive least squares";
  if (h.size() != theta_.size()) {
    throw InputError(
        fmt::format("{}: the regressor has {} entries, expected {}", kWhat, h.size(), theta_.size()));
  }
  CheckFinite(h, kWhat, "the regressor h");
  if (!std::isfinite(y)) throw InputError(fmt::format("{}: the measurement y = {} is not finite", kWhat, y));

  const double eps = y - h.dot(theta_);      // (3.21)
  const VecX Ph = P_ * h;                    // P(t-1) h(t) = (h' P(t-1))' since P is symmetric
  const double denom = lambda_ + h.dot(Ph);  // > 0 while P is positive semidefinite
  const VecX K = Ph / denom;                 // (3.22)
  theta_ += K * eps;                         // (3.20)
  // (3.23) in Joseph form, P = ((I - K h') P (I - K h')' + lambda K K') / lambda, algebraically
  // the same. The printed form subtracts two nearly equal matrices; with a small lambda the
  // rounding makes P indefinite within a few steps, and the 1/lambda then blows it up (lambda = 0.001
  // overflowed within 10 steps on random regressors). A sum of two positive semidefinite terms
  // cannot become indefinite.
  const MatX A = MatX::Identity(theta_.size(), theta_.size()) - K * h.transpose();
  P_ = (A * P_ * A.transpose() + lambda_ * K * K.transpose()) / lambda_;
  P_ = (0.5 * (P_ + P_.transpose())).eval();  // eval: the transpose aliases the destination
  ++updates_;
  if (!P_.allFinite() || !theta_.allFinite()) {
    throw RunError(fmt::format(
        "{}: P or theta stopped being finite at update {} (lambda = {}: P grows as lambda^-t along "
        "directions the regressors do not excite; use a larger forgetting factor or richer excitation)",
        kWhat, updates_, lambda_));
  }
  if (keep_history_) {
    theta_history_.push_back(theta_);
    error_history_.push_back(eps);
  }
  return eps;
}

VecX RecursiveLeastSquares::UpdateAll(const MatX& H, const VecX& y) {
  if (H.rows() != y.size()) {
    throw InputError(
        fmt::format("recursive least squares: H has {} rows but y has {} entries", H.rows(), y.size()));
  }
  VecX eps(H.rows());
  for (Eigen::Index i = 0; i < H.rows(); ++i) eps(i) = Update(H.row(i).transpose(), y(i));
  return eps;
}

}  // namespace rovbench
