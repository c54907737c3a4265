// Batch and recursive least squares (Eqs. 3.18-3.23): exact recovery, the covariance's coverage,
// RLS against the batch problem it solves, forgetting, and bad input.
#include "rovbench/identification/least_squares.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

// A regressor matrix whose columns differ by five orders of magnitude (a thrust in N next to a
// velocity in m/s does the same), entries drawn from the seeded generator.
MatX ScaledRegressors(std::mt19937_64& rng, int N) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatX H(N, 4);
  const double scale[4] = {1.0, 1e3, 1e-2, 10.0};
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < 4; ++j) H(i, j) = scale[j] * u(rng);
  }
  return H;
}

using test::ErrorOf;

using test::Contains;

TEST(LeastSquares, RecoversNoiseFreeParameters) {
  // Householder QR is backward stable: the error is about cond(H) * eps. After the column scaling
  // cond is O(10) here, so 1e-9 relative leaves six orders of margin for rounding and still fails
  // any real mistake (a transposed scale, a wrong permutation) by many orders.
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const MatX H = ScaledRegressors(rng, 40);
    // Magnitudes in [1, 5]: the bound is relative entry by entry, and a parameter near zero would
    // only measure the rounding of the others.
    VecX theta(4);
    for (int j = 0; j < 4; ++j) theta(j) = std::copysign(test::Uniform(1.0, 5.0), test::Uniform(-1.0, 1.0));
    const LeastSquaresFit f = LeastSquares(H, H * theta);
    EXPECT_TRUE(test::Near(f.theta, theta, 0.0, 1e-9)) << "trial " << trial;
    EXPECT_LT(f.rss, 1e-20 * (H * theta).squaredNorm());
    EXPECT_NEAR(f.r_squared, 1.0, 1e-12);
    EXPECT_EQ(f.rows, 40);
    EXPECT_EQ(f.params, 4);
  }
}

TEST(LeastSquares, CovarianceAndRSquaredMatchTheirDefinitions) {
  // Independent oracle: the normal equations, acceptable on this well-conditioned problem.
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n(0.0, 0.3);
  const MatX H = test::RandomMatrix(30, 3);
  VecX y = H * Eigen::Vector3d(1.0, -2.0, 0.5);
  for (int i = 0; i < y.size(); ++i) y(i) += n(rng);
  const LeastSquaresFit f = LeastSquares(H, y);
  const MatX HtH = H.transpose() * H;
  const VecX theta = HtH.llt().solve(H.transpose() * y);
  EXPECT_TRUE(test::Near(f.theta, theta, 1e-12, 1e-10));
  const double rss = (y - H * theta).squaredNorm();
  EXPECT_NEAR(f.rss, rss, 1e-12 * rss);
  EXPECT_NEAR(f.sigma2, rss / 27.0, 1e-12 * rss);
  EXPECT_TRUE(test::Near(f.covariance, MatX(rss / 27.0 * HtH.inverse()), 1e-14, 1e-10));
  EXPECT_TRUE(test::Near(f.std_dev, VecX(f.covariance.diagonal().cwiseSqrt()), 0.0, 1e-14));
  EXPECT_NEAR(f.r_squared, 1.0 - rss / (y.array() - y.mean()).square().sum(), 1e-12);
  EXPECT_NEAR(f.r_squared_origin, 1.0 - rss / y.squaredNorm(), 1e-12);
  EXPECT_TRUE(test::Near(f.residuals, VecX(y - H * theta), 1e-12));
}

TEST(LeastSquares, TheTrueValueLiesWithinThreeStandardDeviations) {
  // With Gaussian output noise the t-statistic (theta_hat - theta) / sd has a t distribution
  // with N - p = 36 degrees of freedom: |t| <= 3 with probability 0.995, so 200 trials should
  // miss about once; requiring 95 % (190) makes a false failure vanishingly rare (binomial tail
  // < 1e-6) while a covariance wrong by a factor of 2 fails it.
  std::mt19937_64 rng(2020);
  std::normal_distribution<double> noise(0.0, 0.05);
  const VecX theta = (VecX(4) << 0.7, -0.002, 30.0, 0.1).finished();
  int within[4] = {0, 0, 0, 0};
  for (int trial = 0; trial < 200; ++trial) {
    const MatX H = ScaledRegressors(rng, 40);
    VecX y = H * theta;
    for (int i = 0; i < y.size(); ++i) y(i) += noise(rng);
    const LeastSquaresFit f = LeastSquares(H, y);
    for (int j = 0; j < 4; ++j) within[j] += std::abs(f.theta(j) - theta(j)) <= 3.0 * f.std_dev(j);
  }
  for (int j = 0; j < 4; ++j) EXPECT_GE(within[j], 190) << "parameter " << j;
}

TEST(LeastSquares, BadInputIsAnInputErrorThatSaysWhat) {
  MatX H = test::RandomMatrix(10, 3);
  H.col(2) = 2.0 * H.col(0) - H.col(1);  // rank 2
  const VecX y = VecX::Ones(10);
  EXPECT_TRUE(Contains(ErrorOf([&] { LeastSquares(H, y); }), "rank 2 < 3"));
  MatX Z = test::RandomMatrix(10, 2);
  Z.col(1).setZero();
  EXPECT_TRUE(Contains(ErrorOf([&] { LeastSquares(Z, y); }), "rank 1 < 2"));
  const MatX G = test::RandomMatrix(10, 3);
  EXPECT_TRUE(Contains(ErrorOf([&] { LeastSquares(G, VecX::Ones(9)); }), "10 rows but y has 9"));
  EXPECT_TRUE(Contains(ErrorOf([&] { LeastSquares(G.topRows(3), VecX::Ones(3)); }), "at least 4"));
  EXPECT_TRUE(Contains(ErrorOf([&] { LeastSquares(MatX(0, 2), VecX()); }), "empty"));
  MatX Hn = G;
  Hn(4, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(
      Contains(ErrorOf([&] { LeastSquares(Hn, y); }), "H has a non-finite entry (nan) at row 4, column 1"));
  VecX yn = y;
  yn(7) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(Contains(ErrorOf([&] { LeastSquares(G, yn); }), "y has a non-finite entry (inf) at row 7"));
}

TEST(ExponentiallyWeightedLeastSquares, IsTheBatchProblemWrittenOut) {
  // With a flat prior (P0 huge) and lambda = 1 it is ordinary least squares; with lambda < 1 it
  // is least squares on rows weighted by sqrt(lambda^(N-i)).
  std::mt19937_64 rng(5);
  const MatX H = ScaledRegressors(rng, 25);
  const VecX y = test::RandomMatrix(25, 1);
  const VecX flat = ExponentiallyWeightedLeastSquares(H, y, 1.0, VecX::Zero(4), 1e20 * MatX::Identity(4, 4));
  EXPECT_TRUE(test::Near(flat, LeastSquares(H, y).theta, 0.0, 1e-8));
  MatX Hw = H;
  VecX yw = y;
  for (int i = 0; i < 25; ++i) {
    const double w = std::pow(0.9, 0.5 * (24 - i));
    Hw.row(i) *= w;
    yw(i) *= w;
  }
  const VecX weighted =
      ExponentiallyWeightedLeastSquares(H, y, 0.9, VecX::Zero(4), 1e20 * MatX::Identity(4, 4));
  EXPECT_TRUE(test::Near(weighted, LeastSquares(Hw, yw).theta, 0.0, 1e-8));
  // No data: the prior mean.
  const VecX t0 = (VecX(2) << 1.0, -3.0).finished();
  EXPECT_TRUE(test::Near(ExponentiallyWeightedLeastSquares(MatX(0, 2), VecX(), 0.5, t0, MatX::Identity(2, 2)),
                         t0, 1e-15));
}

TEST(RecursiveLeastSquares, WithLambdaOneEqualsTheRegularisedBatchSolution) {
  // RLS from (theta0, P0) is not plain least squares: it minimises the data misfit plus
  // (theta - theta0)' P0^-1 (theta - theta0), so P0 = 100 I (the book) acts as a prior of weight
  // 0.01. Against that exact solution the only difference is the rounding accumulated over the
  // rank-one updates (measured 1.5e-16 relative here); 1e-9 allows for it with margin.
  std::mt19937_64 rng(6);
  std::normal_distribution<double> noise(0.0, 0.1);
  const MatX H = test::RandomMatrix(200, 3) * 2.0;
  VecX y = H * Eigen::Vector3d(0.4, -1.5, 2.5);
  for (int i = 0; i < y.size(); ++i) y(i) += noise(rng);
  RecursiveLeastSquares rls(3);
  rls.UpdateAll(H, y);
  const VecX exact =
      ExponentiallyWeightedLeastSquares(H, y, 1.0, VecX::Zero(3), 100.0 * MatX::Identity(3, 3));
  EXPECT_TRUE(test::Near(rls.theta(), exact, 0.0, 1e-9));
  // P is the posterior covariance factor (P0^-1 + H'H)^-1.
  const MatX P = (0.01 * MatX::Identity(3, 3) + H.transpose() * H).inverse();
  EXPECT_TRUE(test::Near(rls.P(), P, 1e-15, 1e-9));
  // Against plain least squares the prior shows: its pull is ~ P0^-1 / lambda_min(H'H) ~ 1e-4
  // relative here (measured 3.9e-5), which a 1e-9 comparison would (rightly) reject.
  const VecX ls = LeastSquares(H, y).theta;
  EXPECT_TRUE(test::Near(rls.theta(), ls, 0.0, 1e-3));
  EXPECT_FALSE(test::Near(rls.theta(), ls, 0.0, 1e-9));
  // A diffuse prior (P0 = 1e6 I) brings RLS to plain least squares (measured 3.9e-9): the prior's
  // pull falls 1e4-fold and the first updates, which cancel P0 to O(1), lose ~eps * 1e6.
  RlsOptions diffuse;
  diffuse.p0_scale = 1e6;
  RecursiveLeastSquares rls2(3, diffuse);
  rls2.UpdateAll(H, y);
  EXPECT_TRUE(test::Near(rls2.theta(), ls, 0.0, 1e-7));
}

TEST(RecursiveLeastSquares, WithForgettingEqualsTheExponentiallyWeightedProblem) {
  std::mt19937_64 rng(7);
  const MatX H = test::RandomMatrix(150, 2);
  const VecX y = test::RandomMatrix(150, 1);
  RlsOptions o;
  o.lambda = 0.95;
  o.theta0 = Eigen::Vector2d(0.3, -0.2);
  o.P0 = (MatX(2, 2) << 10.0, 1.0, 1.0, 5.0).finished();
  RecursiveLeastSquares rls(2, o);
  rls.UpdateAll(H, y);
  EXPECT_TRUE(
      test::Near(rls.theta(), ExponentiallyWeightedLeastSquares(H, y, 0.95, o.theta0, o.P0), 0.0, 1e-9));
}

TEST(RecursiveLeastSquares, ReturnsTheAPrioriErrorAndKeepsHistory) {
  RlsOptions o;
  o.keep_history = true;
  RecursiveLeastSquares rls(2, o);
  const MatX H = test::RandomMatrix(5, 2);
  const VecX y = test::RandomMatrix(5, 1);
  for (int i = 0; i < 5; ++i) {
    const VecX before = rls.theta();
    const double eps = rls.Update(H.row(i).transpose(), y(i));
    EXPECT_DOUBLE_EQ(eps, y(i) - H.row(i).dot(before));  // Eq. 3.21 uses theta(t-1)
    EXPECT_TRUE(test::Near(rls.P(), MatX(rls.P().transpose()), 0.0));
  }
  ASSERT_EQ(rls.theta_history().size(), 5u);
  ASSERT_EQ(rls.error_history().size(), 5u);
  EXPECT_TRUE(test::Near(rls.theta_history().back(), rls.theta(), 0.0));
  EXPECT_EQ(rls.updates(), 5);
  rls.Reset();
  EXPECT_TRUE(rls.theta_history().empty());
  EXPECT_TRUE(test::Near(rls.P(), MatX(100.0 * MatX::Identity(2, 2)), 0.0));
  EXPECT_TRUE(test::Near(rls.theta(), VecX::Zero(2), 0.0));
}

// Samples until |theta_hat - theta_new| stays below 5 % of the step, after a step in theta at
// sample 500 of 1500 (low output noise, random regressors).
int SamplesToTrackAStep(double lambda) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector2d before(1.0, 2.0), after(2.0, 1.0);
  RlsOptions o;
  o.lambda = lambda;
  RecursiveLeastSquares rls(2, o);
  int settled = -1;
  for (int t = 0; t < 1500; ++t) {
    const Eigen::Vector2d h(u(rng), u(rng));
    const Eigen::Vector2d& theta = t < 500 ? before : after;
    rls.Update(h, h.dot(theta) + noise(rng));
    if (t >= 500) {
      const bool ok = (rls.theta() - after).norm() <= 0.05 * (after - before).norm();
      if (ok && settled < 0) settled = t - 500;
      if (!ok) settled = -1;
    }
  }
  return settled < 0 ? 1000 : settled;
}

TEST(RecursiveLeastSquares, ForgettingTracksAParameterStepFaster) {
  // lambda = 0.95 remembers ~1/(1 - lambda) = 20 samples: it settles within a few tens. With
  // lambda = 1 the 500 samples before the step keep weight: the estimate is still the running
  // mean (1/3 of the way back after 1000 samples), never within 5 %.
  const int fast = SamplesToTrackAStep(0.95);
  const int slow = SamplesToTrackAStep(1.0);
  EXPECT_LT(fast, 100);
  EXPECT_GT(slow, 5 * fast);
}

TEST(RecursiveLeastSquares, TheBooksTinyForgettingFactorFitsTheLastSamples) {
  // lambda = 0.001 (Sect. 3.6.4.1) keeps ~1 sample of memory: with rich regressors the estimate
  // solves the last p equations, so on noise-free data it is exact, and it follows a new parameter
  // within a few samples (the old data keep weight lambda^k: 1e-15 after 5 samples, but the
  // sensitivity to them grows with cond(P), measured ~1e-6 after 3 samples).
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RlsOptions o;
  o.lambda = 0.001;
  RecursiveLeastSquares rls(2, o);
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector2d h(u(rng), u(rng));
    rls.Update(h, h.dot(t < 150 ? Eigen::Vector2d(1.0, 2.0) : Eigen::Vector2d(-1.0, 0.5)));
    if (t == 155) {
      EXPECT_TRUE(test::Near(rls.theta(), Eigen::Vector2d(-1.0, 0.5), 1e-6));
    }
  }
  EXPECT_TRUE(test::Near(rls.theta(), Eigen::Vector2d(-1.0, 0.5), 1e-9));
}

TEST(RecursiveLeastSquares, ASmallLambdaWithoutExcitationIsARunError) {
  // One regressor direction only: P grows as 1000^t across it and overflows after ~100 steps.
  RlsOptions o;
  o.lambda = 0.001;
  RecursiveLeastSquares rls(2, o);
  const Eigen::Vector2d h(1.0, 0.5);
  EXPECT_THROW(
      {
        for (int t = 0; t < 400; ++t) rls.Update(h, 1.0);
      },
      RunError);
}

TEST(RecursiveLeastSquares, BadInputIsAnInputErrorThatSaysWhat) {
  auto with_lambda = [](double lambda) {
    RlsOptions o;
    o.lambda = lambda;
    return ErrorOf([&] { RecursiveLeastSquares r(2, o); });
  };
  EXPECT_TRUE(Contains(with_lambda(0.0), "lambda = 0 must lie in (0, 1]"));
  EXPECT_TRUE(Contains(with_lambda(1.5), "lambda = 1.5 must lie in (0, 1]"));
  EXPECT_TRUE(Contains(with_lambda(-0.5), "(0, 1]"));
  EXPECT_TRUE(Contains(with_lambda(std::numeric_limits<double>::quiet_NaN()), "(0, 1]"));
  EXPECT_NO_THROW(RecursiveLeastSquares(2, RlsOptions{}));
  EXPECT_TRUE(Contains(ErrorOf([] { RecursiveLeastSquares r(0); }), "0 parameters"));
  RlsOptions bad_theta;
  bad_theta.theta0 = VecX::Zero(3);
  EXPECT_TRUE(
      Contains(ErrorOf([&] { RecursiveLeastSquares r(2, bad_theta); }), "theta0 has 3 entries, expected 2"));
  RlsOptions bad_p;
  bad_p.P0 = MatX::Identity(3, 3);
  EXPECT_TRUE(Contains(ErrorOf([&] { RecursiveLeastSquares r(2, bad_p); }), "P0 is 3x3, expected 2x2"));
  bad_p.P0 = (MatX(2, 2) << 1.0, 0.0, 0.0, -1.0).finished();
  EXPECT_TRUE(Contains(ErrorOf([&] { RecursiveLeastSquares r(2, bad_p); }), "not positive definite"));
  bad_p.P0 = (MatX(2, 2) << 1.0, 0.5, 0.0, 1.0).finished();
  EXPECT_TRUE(Contains(ErrorOf([&] { RecursiveLeastSquares r(2, bad_p); }), "not symmetric"));
  RlsOptions bad_scale;
  bad_scale.p0_scale = 0.0;
  EXPECT_TRUE(Contains(ErrorOf([&] { RecursiveLeastSquares r(2, bad_scale); }), "p0_scale"));

  RecursiveLeastSquares rls(2);
  EXPECT_TRUE(
      Contains(ErrorOf([&] { rls.Update(VecX::Ones(3), 1.0); }), "regressor has 3 entries, expected 2"));
  EXPECT_TRUE(Contains(ErrorOf([&] { rls.Update(Eigen::Vector2d(1.0, std::nan("")), 1.0); }),
                       "regressor h has a non-finite entry"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { rls.Update(Eigen::Vector2d(1.0, 1.0), std::nan("")); }), "measurement y = nan"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { rls.UpdateAll(MatX::Ones(3, 2), VecX::Ones(2)); }), "3 rows but y has 2"));
  EXPECT_EQ(rls.updates(), 0);  // nothing was applied

  EXPECT_TRUE(Contains(ErrorOf([] {
                         ExponentiallyWeightedLeastSquares(MatX::Ones(3, 2), VecX::Ones(3), 0.0,
                                                           VecX::Zero(2), MatX::Identity(2, 2));
                       }),
                       "lambda = 0"));
}

}  // namespace
}  // namespace rovbench
