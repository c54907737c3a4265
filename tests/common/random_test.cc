// The project's own random draws: the open unit interval, the normal quantile and the seeded normal
// generator of the closed loop's measurement noise.
#include "rovbench/common/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace rovbench {
namespace {

TEST(Random, OpenIntervalNeverReachesTheEnds) {
  EXPECT_EQ(OpenUnitInterval(0), 0x1.0p-53);
  EXPECT_EQ(OpenUnitInterval(~0ULL), 1.0 - 0x1.0p-53);
  EXPECT_LT(OpenUnitInterval(~0ULL), 1.0);
  EXPECT_EQ(OpenUnitInterval(1ULL << 63), 0.5 + 0x1.0p-53);
}

TEST(Random, NormalQuantileMatchesReferenceValues) {
  // Reference values of Phi^-1 (R: qnorm), to 1e-15 relative.
  EXPECT_EQ(NormalQuantile(0.5), 0.0);
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 2e-15);
  EXPECT_NEAR(NormalQuantile(0.025), -1.959963984540054, 2e-15);
  EXPECT_NEAR(NormalQuantile(0.8413447460685429), 1.0, 2e-15);
  EXPECT_NEAR(NormalQuantile(1e-10), -6.361340902404056, 1e-14);
  EXPECT_NEAR(NormalQuantile(0x1.0p-53), -8.209536151601387, 1e-13);
  // Round trip Phi(Phi^-1(p)) = p over 16 decades.
  for (double p = 1e-16; p < 0.5; p *= 3.7) {
    const double x = NormalQuantile(p);
    EXPECT_NEAR(0.5 * std::erfc(-x / std::numbers::sqrt2), p, 1e-13 * p) << "p = " << p;
  }
  // Exactly odd about 1/2 on the grid of OpenUnitInterval, where 1 - u is exact too.
  std::mt19937_64 rng(8);
  for (int i = 0; i < 1000; ++i) {
    const double u = OpenUnitInterval(rng());
    EXPECT_EQ(NormalQuantile(1.0 - u), -NormalQuantile(u)) << "u = " << u;
  }
}

TEST(Random, NormalQuantileRejectsTheEnds) {
  EXPECT_THROW(NormalQuantile(0.0), std::domain_error);
  EXPECT_THROW(NormalQuantile(1.0), std::domain_error);
  EXPECT_THROW(NormalQuantile(std::nan("")), std::domain_error);
}

TEST(Random, NormalCdfIsTheInverseOfTheQuantile) {
  // Phi(1) and Phi(-3) to 1e-15 relative (R: pnorm).
  EXPECT_NEAR(NormalCdf(1.0), 0.8413447460685429, 1e-15);
  EXPECT_NEAR(NormalCdf(-3.0), 0.0013498980316300946, 1e-15 * 0.00135);
  // The lower half only: above 0, Phi(x) = 1 - (a small number) keeps only the absolute precision of
  // 1, which the quantile amplifies by 1/phi(x) (10^-16 becomes 10^-10 at x = 5.3).
  for (double x = -8.0; x <= 0.0; x += 0.37) EXPECT_NEAR(NormalQuantile(NormalCdf(x)), x, 1e-12) << x;
}

// The generator's contract is its algorithm: std::mt19937_64 (bit-exact by the C++ standard) mapped
// by NormalQuantile(OpenUnitInterval(.)), one engine output per draw. Any other mapping (e.g.
// std::normal_distribution, which differs between standard libraries) fails the equality.
TEST(Random, NormalGeneratorIsTheDocumentedAlgorithm) {
  NormalGenerator g(42);
  std::mt19937_64 engine(42);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(g(), NormalQuantile(OpenUnitInterval(engine()))) << i;
}

TEST(Random, NormalGeneratorSeedsReproduceAndDiffer) {
  NormalGenerator a(7), b(7), c(8);
  int same_as_other_seed = 0;
  for (int i = 0; i < 100; ++i) {
    const double x = a();
    EXPECT_EQ(x, b());
    same_as_other_seed += x == c() ? 1 : 0;
  }
  EXPECT_EQ(same_as_other_seed, 0);
}

// n = 200,000 draws; 4 standard errors: 1/sqrt(n) for the mean, sqrt(2/n) for the variance.
TEST(Random, NormalGeneratorMoments) {
  constexpr int n = 200000;
  NormalGenerator g(3);
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = g();
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n, var = sum_sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 4.0 * std::sqrt(2.0 / n));
}

}  // namespace
}  // namespace rovbench
