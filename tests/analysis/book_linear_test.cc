// Eq. 4.2 of the book rebuilt from the model data (docs/model.md, erratum 5).
#include "rovbench/analysis/book_linear.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <complex>

#include "rovbench/analysis/properties.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// The book prints 4 decimals: agreement to half a unit in the last place (0.5e-4).
constexpr double kFourDecimals = 0.5e-4 + 1e-12;

TEST(BookLinear, AMatchesEq42ToFourDecimals) {
  const StateSpace ss = BookVelocityModel(Bench(), 0.001, 0.05);
  Mat6 book;
  book << -0.0338, 0, 0, 0, -0.1054, 0,   //
      0, -0.0256, 0, 0.0783, 0, -0.0007,  //
      0, 0, -0.0282, 0, 0.0005, 0,        //
      0, -1.8933, 0, 0, 0, 0,             //
      0.5887, 0, -0.0056, 0, 0, 0,        //
      -0.0008, 0.0136, 0, 0, 0, 0;
  EXPECT_TRUE(test::Near(ss.A, book, kFourDecimals));
}

TEST(BookLinear, BMatchesEq42ToFourDecimalsExceptTheBooksRoundingOfRow4) {
  const StateSpace ss = BookVelocityModel(Bench(), 0.001, 0.05);
  Mat6 book;                                             // Eq. 4.2 as printed
  book << 0, 0, 0, 0, 0.0074, 0.0074,                    //
      -0.0055, 0.0055, 0, 0, 0.0055, -0.0055,            //
      0.0035, 0.0035, 0.0050, 0.0050, 0, 0,              //
      0.0207, -0.0207, -0.0518, 0.0518, 0, 0,            //
      0.0164, 0.0163, -0.0021, -0.0021, 0.0179, 0.0178,  //
      -0.0399, 0.0399, 0, 0, -0.0668, 0.0668;
  // B(4,1) = 0.155 cos(45 deg) / (I_x + 2.802) = 0.02063: the book's 0.0207 is off by one unit.
  book(3, 0) = 0.0206;
  book(3, 1) = -0.0206;
  EXPECT_TRUE(test::Near(ss.B, book, kFourDecimals));
  EXPECT_NEAR(ss.B(3, 0), 0.109601551 / 5.312, 1e-9);
}

TEST(BookLinear, EigenvaluesMatchSect41) {
  const StateSpace ss = BookVelocityModel(Bench(), 0.001, 0.05);
  Eigen::EigenSolver<MatX> es(ss.A);
  std::vector<std::complex<double>> ev(es.eigenvalues().data(), es.eigenvalues().data() + 6);
  std::sort(ev.begin(), ev.end(),
            [](auto a, auto b) { return a.imag() != b.imag() ? a.imag() < b.imag() : a.real() < b.real(); });
  // docs/model.md, erratum 5: -0.0169 +- 0.2486i, -0.0128 +- 0.3848i, -0.0282, 0 (4 decimals).
  const std::vector<std::complex<double>> want = {{-0.0128, -0.3848}, {-0.0169, -0.2486}, {-0.0282, 0.0},
                                                  {0.0, 0.0},         {-0.0169, 0.2486},  {-0.0128, 0.3848}};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(ev[i].real(), want[i].real(), kFourDecimals) << i;
    EXPECT_NEAR(ev[i].imag(), want[i].imag(), kFourDecimals) << i;
  }
}

TEST(BookLinear, ControllableWithRankSixAndASingularA) {
  const StateSpace ss = BookVelocityModel(Bench(), 0.001, 0.05);
  EXPECT_EQ(ControllabilityRank(ss.A, ss.B).rank, 6);
  // Observability with C = I is rank 6 by duality of the same routine.
  EXPECT_EQ(ControllabilityRank(ss.A.transpose(), ss.C.transpose()).rank, 6);
  // A is singular (no roll damping): its 2-norm condition number is rounding noise, > 1e15
  // (the book prints 1e22; docs/model.md, erratum 9).
  const Eigen::JacobiSVD<MatX> svd(ss.A);
  const double smin = svd.singularValues()(5);
  EXPECT_TRUE(smin == 0.0 || svd.singularValues()(0) / smin > 1e15);
}

TEST(BookLinear, RankDropsWhenAnInputColumnIsRemovedFromAnUncontrollablePair) {
  // A diagonal system driven only in its first state: rank 1, not 2.
  MatX A(2, 2), B(2, 1);
  A << -1, 0, 0, -2;
  B << 1, 0;
  EXPECT_EQ(ControllabilityRank(A, B).rank, 1);
}

TEST(BookLinear, CoriolisOfEq198IsSkewSymmetric) {
  const Mat6 c = BookCoriolisLinear(Bench(), 0.3, -0.2);
  EXPECT_TRUE(test::Near(c + c.transpose(), Mat6::Zero(), 1e-15));
  EXPECT_NEAR(c(3, 1), 201.144 * -0.2, 1e-12);  // (m - Z_wdot) w_o
}

}  // namespace
}  // namespace rovbench
