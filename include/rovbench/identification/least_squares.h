// Linear-in-the-parameters estimation for the identification of Sect. 3.6.4 (docs/identification.md).
//
// Every model here is a linear regression y_i = h_i' theta + e_i: N samples, p parameters, the
// regressor matrix H (N x p) holds the rows h_i' (Eq. 3.18: H = [Z_i, -w_i] for the heave test,
// y = w_dot, theta = [alpha, beta]). Units are those of the caller's data: theta_j carries
// [unit of y] / [unit of column j].
//
//   LeastSquares                       batch solution, Eq. 3.19, with its covariance and R^2
//   ExponentiallyWeightedLeastSquares  the batch problem that RecursiveLeastSquares solves exactly
//   RecursiveLeastSquares              Eqs. 3.20-3.23 with a forgetting factor lambda in (0, 1]
#pragma once

#include <vector>

#include "rovbench/model/types.h"

namespace rovbench {

/// The batch least-squares estimate and its statistics. The covariance assumes the classical
/// model: H known exactly, e_i independent with zero mean and one variance sigma^2 (output noise).
/// Noise in H (errors in variables, e.g. a measured velocity used as a regressor) biases theta,
/// and nothing below shows it (docs/identification.md, "Noise").
struct LeastSquaresFit {
  VecX theta;                     ///< p, argmin ||y - H theta||_2 (Eq. 3.19)
  MatX covariance;                ///< p x p, sigma^2 (H'H)^-1 (the book's cov(theta_LS))
  VecX std_dev;                   ///< p, sqrt(diag(covariance))
  VecX residuals;                 ///< N, y - H theta
  double rss = 0.0;               ///< ||y - H theta||^2
  double sigma2 = 0.0;            ///< residual variance rss / (N - p), the unbiased estimate of sigma^2
  double r_squared = 0.0;         ///< 1 - rss / sum (y_i - mean(y))^2 (centred; 1 when y is constant and fit)
  double r_squared_origin = 0.0;  ///< 1 - rss / sum y_i^2: the uncentred R^2 that spreadsheet
                                  ///< trendlines report when the intercept is forced to zero
  int rows = 0;                   ///< N
  int params = 0;                 ///< p
};

/// theta = (H'H)^-1 H'y of Eq. 3.19, computed by a column-pivoted Householder QR of H with its
/// columns scaled to unit norm (the normal equations would square the condition number).
/// InputError when: H is empty or has no columns; y.size() != H.rows(); an entry of H or y is not
/// finite (the message names the row and column); N <= p (no degrees of freedom are left for
/// sigma^2); H is rank deficient (the message gives the rank: the book's "H has to be a full rank
/// matrix"). The rank counts pivots above 1e-10 of the largest after the column scaling: a regressor
/// closer to collinear than that leaves standard deviations 1e10 times the noise, no identification.
LeastSquaresFit LeastSquares(const MatX& H, const VecX& y);

/// The exact minimiser of
///   sum_{i=1..N} lambda^(N-i) (y_i - h_i' theta)^2 + lambda^N (theta - theta0)' P0^-1 (theta - theta0),
/// which is what RecursiveLeastSquares(lambda, theta0, P0) holds after the N updates h_i, y_i
/// (P_N^-1 = lambda^N P0^-1 + sum lambda^(N-i) h_i h_i'). With lambda = 1 it is the batch estimate
/// regularised by the prior (theta0, P0); it tends to LeastSquares(H, y) as P0 -> infinity.
/// InputError for the same bad input as LeastSquares (N < 1 allowed: the prior alone), lambda
/// outside (0, 1], theta0 not p long, P0 not p x p symmetric positive definite.
VecX ExponentiallyWeightedLeastSquares(const MatX& H, const VecX& y, double lambda, const VecX& theta0,
                                       const MatX& P0);

struct RlsOptions {
  double lambda = 1.0;        ///< forgetting factor in (0, 1]; 1 = infinite memory. The book's 0.001
                              ///< (Sect. 3.6.4.1) is accepted; typically 0.95-1 (docs/model.md, erratum 7)
  VecX theta0;                ///< initial estimate, p; empty = 0 (the book)
  MatX P0;                    ///< initial covariance, p x p symmetric positive definite; empty = p0_scale I
  double p0_scale = 100.0;    ///< the book's P = 100 I_2
  bool keep_history = false;  ///< record theta(t) and eps(t) after every update
};

/// Recursive least squares, Eqs. 3.20-3.23 in the order the book computes them:
///   eps(t)   = y(t) - h(t)' theta(t-1)                       (3.21, the a-priori error)
///   K(t)     = P(t-1) h(t) / (lambda + h(t)' P(t-1) h(t))    (3.22, multiplied through by lambda)
///   theta(t) = theta(t-1) + K(t) eps(t)                      (3.20)
///   P(t)     = (P(t-1) - K(t) h(t)' P(t-1)) / lambda         (3.23; the book prints K' H P, whose
///                                                             sizes do not agree, for K h' P)
/// P is computed in the algebraically equal Joseph form ((I - K h') P (I - K h')' + lambda K K') / lambda
/// and re-symmetrised: the printed difference of two nearly equal matrices goes indefinite under
/// rounding when lambda is small, and 1/lambda then blows it up (with the book's lambda = 0.001 it
/// overflowed within ~130 updates on random regressors and on a heave step record).
class RecursiveLeastSquares {
 public:
  /// InputError for p < 1, lambda outside (0, 1] or not finite, theta0 or P0 of the wrong size, P0
  /// not symmetric positive definite, p0_scale <= 0.
  explicit RecursiveLeastSquares(int params, const RlsOptions& options = {});

  /// One step with the regressor h (p) and the measurement y; returns eps(t) of Eq. 3.21.
  /// InputError for a wrong size or a non-finite entry. RunError if P stops being finite: with a
  /// small lambda, P grows as lambda^-t along directions the regressors do not excite.
  double Update(const VecX& h, double y);

  /// Update for every row of H (N x p) in turn; returns the N a-priori errors.
  VecX UpdateAll(const MatX& H, const VecX& y);

  /// Back to theta0, P0, no history.
  void Reset();

  const VecX& theta() const { return theta_; }
  const MatX& P() const { return P_; }
  double lambda() const { return lambda_; }
  int params() const { return static_cast<int>(theta_.size()); }
  long updates() const { return updates_; }
  /// theta(t) and eps(t) after each update t = 1.. (empty unless keep_history).
  const std::vector<VecX>& theta_history() const { return theta_history_; }
  const std::vector<double>& error_history() const { return error_history_; }

 private:
  double lambda_;
  bool keep_history_;
  VecX theta0_, theta_;
  MatX P0_, P_;
  long updates_ = 0;
  std::vector<VecX> theta_history_;
  std::vector<double> error_history_;
};

}  // namespace rovbench
