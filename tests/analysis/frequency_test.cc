// Transfer functions, frequency responses, singular values over frequency and ZOH discretisation
// against closed forms.
#include "rovbench/analysis/frequency.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "rovbench/analysis/book_linear.h"
#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::MakeSs;
using test::RandomMatrix;

using Complex = std::complex<double>;

// (s+2)/((s+1)(s+3)) + d in controllable canonical form.
StateSpace Siso(double d) {
  MatX A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, -3, -4;
  B << 0, 1;
  C << 2, 1;
  return MakeSs(A, B, C, MatX::Constant(1, 1, d));
}

Complex Polyval(const VecX& c, Complex s) {
  Complex v = 0.0;
  for (Eigen::Index i = 0; i < c.size(); ++i) v = v * s + c(i);
  return v;
}

::testing::AssertionResult ComplexNear(const MatXc& a, const MatXc& b, double rel) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return ::testing::AssertionFailure() << "size differs";
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (!(std::abs(a(i, j) - b(i, j)) <= rel * std::abs(b(i, j)))) {
        return ::testing::AssertionFailure() << "entry (" << i << "," << j << "): " << a(i, j) << " vs "
                                             << b(i, j) << " (rel " << rel << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

std::string ThrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return std::string("InputError: ") + e.what();
  } catch (const RunError& e) {
    return std::string("RunError: ") + e.what();
  }
  return "nothing thrown";
}

// --- ToTransferFunction ---------------------------------------------------------------------------

TEST(ToTransferFunction, SisoCoefficientsAsMatlabsSs2tf) {
  // Eigenvalues -1, -3 are exact to a few ulps, so the coefficients are good to ~1e-15 of 4.
  const TransferFunction tf = ToTransferFunction(Siso(0));
  ASSERT_EQ(tf.num.size(), 1u);
  ASSERT_EQ(tf.num[0].size(), 1u);
  EXPECT_TRUE(test::Near(tf.den, Eigen::Vector3d(1, 4, 3), 1e-13));
  EXPECT_TRUE(test::Near(tf.num[0][0], Eigen::Vector3d(0, 1, 2), 1e-13));
  EXPECT_EQ(tf.num[0][0](0), 0.0);  // 1 + (d - 1) * 1 cancels exactly for d = 0
  // With feedthrough d = 2: 2 (s^2 + 4 s + 3) + s + 2.
  EXPECT_TRUE(test::Near(ToTransferFunction(Siso(2)).num[0][0], Eigen::Vector3d(2, 9, 8), 1e-13));
}

TEST(ToTransferFunction, WithoutStatesIsTheFeedthrough) {
  const TransferFunction tf = ToTransferFunction(
      MakeSs(MatX::Zero(0, 0), MatX::Zero(0, 1), MatX::Zero(1, 0), MatX::Constant(1, 1, 3)));
  EXPECT_TRUE(test::Near(tf.den, VecX::Ones(1), 0.0));
  EXPECT_TRUE(test::Near(tf.num[0][0], VecX::Constant(1, 3), 0.0));
}

TEST(ToTransferFunction, RandomMimoAgreesWithTheFrequencyResponseAndADenseInverse) {
  const int n = 4, m = 2, p = 2;
  const StateSpace ss = MakeSs(RandomMatrix(n, n) - 2.0 * MatX::Identity(n, n), RandomMatrix(n, m),
                               RandomMatrix(p, n), RandomMatrix(p, m));
  const TransferFunction tf = ToTransferFunction(ss);
  ASSERT_EQ(tf.den.size(), n + 1);
  EXPECT_EQ(tf.den(0), 1.0);
  VecX w(5);
  w << 0.1, 1, 3, 10, 100;
  const std::vector<MatXc> g = FrequencyResponse(ss, w);
  ASSERT_EQ(g.size(), 5u);
  for (Eigen::Index k = 0; k < w.size(); ++k) {
    const Complex s(0.0, w(k));
    MatXc from_tf(p, m);
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < m; ++j) from_tf(i, j) = Polyval(tf.num[i][j], s) / Polyval(tf.den, s);
    }
    const MatXc dense =
        ss.C * (s * MatXc::Identity(n, n) - ss.A.cast<Complex>()).inverse() * ss.B + ss.D.cast<Complex>();
    // LU solve and dense inverse differ by rounding in a well-conditioned 4x4 (1e-12 is 1e4 ulps).
    EXPECT_TRUE(ComplexNear(g[k], dense, 1e-12)) << w(k);
    // The polynomial form loses a little to cancellation in poly(A - b c) - poly(A): 1e-9.
    EXPECT_TRUE(ComplexNear(from_tf, g[k], 1e-9)) << w(k);
  }
}

// --- FrequencyResponse, grids ---------------------------------------------------------------------

TEST(FrequencyResponse, SisoClosedForm) {
  VecX w(3);
  w << 0.5, 1, 7;
  const std::vector<MatXc> g = FrequencyResponse(Siso(0), w);
  for (Eigen::Index k = 0; k < w.size(); ++k) {
    const Complex s(0, w(k));
    const Complex want = (s + 2.0) / ((s + 1.0) * (s + 3.0));
    EXPECT_LE(std::abs(g[k](0, 0) - want), 1e-14 * std::abs(want)) << w(k);  // a 2x2 solve: a few ulps
  }
}

TEST(FrequencyResponse, AtAPoleThrowsRunErrorNamingTheFrequency) {
  MatX A(2, 2);
  A << 0, 1, -4, 0;  // poles +- 2i
  const StateSpace ss = MakeSs(A, MatX::Identity(2, 1), MatX::Identity(1, 2), MatX::Zero(1, 1));
  VecX w(2);
  w << 1, 2;
  const std::string msg = ThrownMessage([&] { FrequencyResponse(ss, w); });
  EXPECT_EQ(msg.rfind("RunError: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("w = 2 rad/s"), std::string::npos) << msg;
  // Just off the pole the response is large but finite: |G| ~ 1 / (4 * 1e-6).
  w << 1, 2 + 1e-6;
  EXPECT_NO_THROW(FrequencyResponse(ss, w));
}

TEST(FrequencyResponse, RejectsADiscreteModel) {
  StateSpace ss = Siso(0);
  ss.sample_time_s = 0.1;
  EXPECT_THROW(FrequencyResponse(ss, VecX::Ones(1)), InputError);
}

TEST(Logspace, MatchesMatlab) {
  EXPECT_TRUE(test::Near(Logspace(-1, 2, 4), Eigen::Vector4d(0.1, 1, 10, 100), 0.0, 1e-15));
  EXPECT_TRUE(test::Near(Logspace(-1, 2, 1), VecX::Constant(1, 100), 0.0));
  EXPECT_EQ(Logspace(0, 1, 0).size(), 0);
  EXPECT_THROW(Logspace(0, 1, -1), InputError);
  const VecX w = Logspace(-1, 2, 200);
  EXPECT_NO_THROW(ValidateFrequencyGrid(w, "Logspace"));
  EXPECT_EQ(w(199), 100.0);
}

TEST(ValidateFrequencyGrid, RejectsBadGridsNamingTheCaller) {
  auto message = [](std::vector<double> v) {
    const VecX w = Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size()));
    return ThrownMessage([&] { ValidateFrequencyGrid(w, "bode --w"); });
  };
  for (const auto& [grid, why] :
       std::vector<std::pair<std::vector<double>, std::string>>{{{}, "empty"},
                                                                {{1, 1}, "not strictly increasing"},
                                                                {{2, 1}, "not strictly increasing"},
                                                                {{0, 1}, "not positive"},
                                                                {{-1, 1}, "not positive"},
                                                                {{1, std::nan("")}, "not finite"},
                                                                {{1, HUGE_VAL}, "not finite"}}) {
    const std::string msg = message(grid);
    EXPECT_EQ(msg.rfind("InputError: bode --w: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(why), std::string::npos) << msg;
  }
  EXPECT_EQ(message({0.1, 1, 10}), "nothing thrown");
}

// --- SingularValuesOverFrequency ------------------------------------------------------------------

TEST(SingularValuesOverFrequency, DiagonalSystemGivesSortedMagnitudes) {
  // G = diag(2/(s+10), 1/(s+1)): the second entry is larger at low frequency, the first at high.
  MatX A = MatX::Zero(2, 2), B = MatX::Zero(2, 2);
  A.diagonal() << -10, -1;
  B.diagonal() << 2, 1;
  const StateSpace ss = MakeSs(A, B, MatX::Identity(2, 2), MatX::Zero(2, 2));
  VecX w(3);
  w << 0.1, 3, 100;
  const SigmaResult r = SingularValuesOverFrequency(ss, w);
  ASSERT_EQ(r.singular_values.rows(), 2);
  ASSERT_EQ(r.singular_values.cols(), 3);
  EXPECT_TRUE(test::Near(r.w_rad_s, w, 0.0));
  for (Eigen::Index k = 0; k < w.size(); ++k) {
    const double g1 = 2 / std::hypot(w(k), 10.0), g2 = 1 / std::hypot(w(k), 1.0);
    // |G_ii| is exact to a few ulps; the SVD of a diagonal matrix does not mix them.
    EXPECT_NEAR(r.singular_values(0, k), std::max(g1, g2), 1e-14 * std::max(g1, g2)) << w(k);
    EXPECT_NEAR(r.singular_values(1, k), std::min(g1, g2), 1e-14 * std::min(g1, g2)) << w(k);
    const double cond = std::max(g1, g2) / std::min(g1, g2);
    EXPECT_NEAR(r.condition_number(k), cond, 1e-13 * cond) << w(k);
  }
}

TEST(SingularValuesOverFrequency, BookModelConditionNumberPeaksNearTheRollPitchResonance) {
  const StateSpace ss = BookVelocityModel(MakeModel(BenchmarkVehicle()), 0.001, 0.05);
  const VecX w = Logspace(-1, 2, 200);
  const SigmaResult r = SingularValuesOverFrequency(ss, w);
  ASSERT_EQ(r.singular_values.rows(), 6);
  Eigen::Index k = 0;
  r.condition_number.maxCoeff(&k);
  // Fig. 4.18 peaks at 0.387 rad/s (next to the -0.0128 +- 0.3848i mode); the grid step is 3/199 decade.
  EXPECT_LE(std::abs(std::log10(w(k)) - std::log10(0.387)), 3.0 / 199.0) << w(k);
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    EXPECT_GE(r.condition_number(i), 1.0);
    EXPECT_GE(r.singular_values(0, i), r.singular_values(5, i));
  }
}

// --- DiscretizeZoh --------------------------------------------------------------------------------

TEST(DiscretizeZoh, ScalarClosedForm) {
  const double T = 0.1;
  const StateSpace ss = MakeSs(MatX::Constant(1, 1, -2), MatX::Constant(1, 1, 3), MatX::Constant(1, 1, 5),
                               MatX::Constant(1, 1, 0.25));
  const StateSpace d = DiscretizeZoh(ss, T);
  // Scaling-and-squaring Pade is accurate to a few ulps for such a small, normal matrix.
  EXPECT_NEAR(d.A(0, 0), std::exp(-2 * T), 1e-15);
  EXPECT_NEAR(d.B(0, 0), 3 * (1 - std::exp(-2 * T)) / 2, 1e-15);
  EXPECT_EQ(d.C, ss.C);
  EXPECT_EQ(d.D, ss.D);
  EXPECT_EQ(d.sample_time_s, T);
  EXPECT_EQ(d.states, ss.states);
}

TEST(DiscretizeZoh, DoubleIntegratorWithSingularA) {
  const double T = 0.5;
  MatX A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const StateSpace d = DiscretizeZoh(MakeSs(A, B, MatX::Identity(1, 2), MatX::Zero(1, 1)), T);
  MatX Ad(2, 2), Bd(2, 1);
  Ad << 1, T, 0, 1;
  Bd << T * T / 2, T;
  EXPECT_TRUE(test::Near(d.A, Ad, 1e-15));
  EXPECT_TRUE(test::Near(d.B, Bd, 1e-15));
}

TEST(DiscretizeZoh, RejectsBadPeriodsAndDiscreteModels) {
  const StateSpace ss = Siso(0);
  EXPECT_THROW(DiscretizeZoh(ss, 0.0), InputError);
  EXPECT_THROW(DiscretizeZoh(ss, -0.1), InputError);
  EXPECT_THROW(DiscretizeZoh(ss, std::nan("")), InputError);
  const StateSpace d = DiscretizeZoh(ss, 0.1);
  EXPECT_THROW(DiscretizeZoh(d, 0.1), InputError);
}

}  // namespace
}  // namespace rovbench
