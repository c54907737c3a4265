// Loop interaction (book Sect. 4.6.1): dominance ratios, Gershgorin bands, the Perron root, the
// three design scalings, and the Nyquist-array and singular-value figures (Figs. 4.17-4.18).
#include "rovbench/analysis/interaction.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "rovbench/analysis/book_linear.h"
#include "rovbench/common/errors.h"
#include "rovbench/report/analysis_plots.h"
#include "test_util.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;
using cd = std::complex<double>;

constexpr ScalingMethod kMethods[] = {ScalingMethod::Edmunds, ScalingMethod::OneNorm,
                                      ScalingMethod::PerronFrobenius};

// Entries with real and imaginary parts uniform in [-1, 1], from a per-test seed so that tests do
// not depend on each other's draws.
MatXc RandomComplex(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatXc g(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) g(i, j) = cd(u(rng), u(rng));
  }
  return g;
}

MatXc Paired(const MatXc& g, const std::vector<int>& pairing) {
  MatXc gp(g.rows(), g.cols());
  for (Eigen::Index i = 0; i < g.cols(); ++i) gp.col(i) = g.col(pairing[static_cast<size_t>(i)]);
  return gp;
}

// G_s = diag(pre) * G * P * diag(post), as the header defines it.
MatXc ScaledPlant(const MatXc& g, const Scaling& s) {
  return s.pre.asDiagonal() * Paired(g, s.pairing) * s.post.asDiagonal();
}

VecX RowRatios(const MatXc& g) {
  const MatX a = g.cwiseAbs();
  return (a.rowwise().sum() - a.diagonal()).cwiseQuotient(a.diagonal());
}
VecX ColRatios(const MatXc& g) { return RowRatios(g.transpose()); }

// Z = diag(|g_ii|)^-1 |G - diag G|.
MatX InteractionMatrix(const MatXc& gp) {
  const MatX a = gp.cwiseAbs();
  MatX z = a.diagonal().cwiseInverse().asDiagonal() * a;
  z.diagonal().setZero();
  return z;
}

double SpectralRadius(const MatX& z) {
  const Eigen::EigenSolver<MatX> es(z, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// ---- Dominance and Gershgorin -----------------------------------------------------------------

// G1 has |.| = [[2, 1, 1], [0.5, sqrt2, 0], [3, 4, 5]]; G2 = (3 - 4i) G1^T, which has G1's column
// ratios as its row ratios and 5 times G1's column sums as its row radii.
std::vector<MatXc> HandMade() {
  MatXc g1(3, 3);
  g1 << cd(2, 0), cd(0, 1), cd(-1, 0),  //
      cd(0.5, 0), cd(1, 1), cd(0, 0),   //
      cd(3, 0), cd(0, 4), cd(-5, 0);
  const MatXc g2 = cd(3, -4) * g1.transpose();
  return {g1, g2};
}

TEST(Dominance, HandMadeMatrixAtTwoFrequencies) {
  const std::vector<MatXc> G = HandMade();
  VecX w(2);
  w << 0.1, 2.0;
  const DominanceRatios d = Dominance(G, w);
  ASSERT_EQ(d.row.rows(), 2);
  ASSERT_EQ(d.row.cols(), 3);
  const double r2 = std::sqrt(2.0);
  MatX row(2, 3), col(2, 3);
  row << 1.0, 0.5 / r2, 1.4,  //
      1.75, 5.0 / r2, 0.2;
  col << 1.75, 5.0 / r2, 0.2,  //
      1.0, 0.5 / r2, 1.4;
  EXPECT_TRUE(test::Near(d.row, row, 1e-14, 1e-14));
  EXPECT_TRUE(test::Near(d.col, col, 1e-14, 1e-14));
  EXPECT_NEAR(d.row_norm, row.norm(), 1e-14);
  EXPECT_NEAR(d.col_norm, col.norm(), 1e-14);
  EXPECT_EQ(d.w_rad_s, w);
}

TEST(Gershgorin, HandMadeMatrixAtTwoFrequencies) {
  const std::vector<MatXc> G = HandMade();
  VecX w(2);
  w << 0.1, 2.0;
  const GershgorinBands b = Gershgorin(G, w);
  ASSERT_EQ(b.centre.rows(), 3);
  ASSERT_EQ(b.centre.cols(), 2);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b.centre(i, 0), G[0](i, i));
    EXPECT_EQ(b.centre(i, 1), G[1](i, i));
  }
  MatX row(3, 2), col(3, 2);
  row << 2.0, 17.5,  //
      0.5, 25.0,     //
      7.0, 5.0;
  col << 3.5, 10.0,  //
      5.0, 2.5,      //
      1.0, 35.0;
  EXPECT_TRUE(test::Near(b.row_radius, row, 1e-14, 1e-14));
  EXPECT_TRUE(test::Near(b.col_radius, col, 1e-14, 1e-14));
}

TEST(Dominance, RejectsBadInput) {
  std::vector<MatXc> G = HandMade();
  EXPECT_THROW(Dominance(G, VecX::Ones(3)), InputError);
  EXPECT_THROW(Gershgorin({}, VecX()), InputError);
  EXPECT_THROW(Dominance({MatXc::Ones(2, 3)}, VecX::Ones(1)), InputError);
  G[1](1, 1) = 0.0;
  try {
    Dominance(G, VecX::LinSpaced(2, 1.0, 2.0));
    FAIL() << "a zero diagonal element was accepted";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("G(2,2)"), std::string::npos) << e.what();
  }
  G[1](1, 1) = cd(std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_THROW(Gershgorin(G, VecX::LinSpaced(2, 1.0, 2.0)), RunError);
}

// ---- Names ------------------------------------------------------------------------------------

TEST(ScalingNames, RoundTripAndUnknown) {
  for (const ScalingMethod m : kMethods) EXPECT_EQ(ParseScaling(ScalingName(m)), m);
  EXPECT_STREQ(ScalingName(ScalingMethod::OneNorm), "one-norm");
  try {
    ParseScaling("perron");
    FAIL() << "an unknown name was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    for (const char* name : {"perron", "edmunds", "one-norm", "perron-frobenius"}) {
      EXPECT_NE(what.find(name), std::string::npos) << what;
    }
  }
}

// ---- Perron root ------------------------------------------------------------------------------

TEST(PerronRoot, KnownTwoByTwo) {
  MatX z(2, 2);
  z << 0, 2, 8, 0;  // eigenvalues +-4: periodic, so plain power iteration on Z would oscillate
  VecX v;
  EXPECT_NEAR(PerronRoot(z, &v), 4.0, 1e-14);
  EXPECT_TRUE(test::Near(v, Eigen::Vector2d(0.5, 1.0), 1e-14));
  EXPECT_NEAR(PerronRoot(z), 4.0, 1e-14);
}

TEST(PerronRoot, PositiveRandomMatchesEigenSolver) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const int n : {3, 5, 8, 20}) {
    MatX z(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) z(i, j) = u(rng);
    }
    VecX v;
    const double rho = PerronRoot(z, &v);
    EXPECT_NEAR(rho, SpectralRadius(z), 1e-12 * rho) << n;
    EXPECT_NEAR(v.maxCoeff(), 1.0, 1e-15);
    EXPECT_GT(v.minCoeff(), 0.0);
    EXPECT_LE((z * v - rho * v).cwiseAbs().maxCoeff(), 1e-12 * rho) << n;
  }
}

TEST(PerronRoot, ReducibleAndZeroMatrices) {
  VecX v;
  EXPECT_EQ(PerronRoot(MatX::Zero(3, 3), &v), 0.0);
  EXPECT_EQ(v, VecX::Ones(3));

  MatX d = MatX::Zero(3, 3);
  d.diagonal() << 1.0, 3.0, 2.0;
  EXPECT_NEAR(PerronRoot(d, &v), 3.0, 1e-14);
  EXPECT_TRUE(test::Near(v, Eigen::Vector3d(0.0, 1.0, 0.0), 1e-12));

  MatX jordan(2, 2);  // defective rho = 1: the eigenvalue comes out only to ~sqrt(eps)
  jordan << 1, 1, 0, 1;
  EXPECT_NEAR(PerronRoot(jordan, &v), 1.0, 1e-7);
  EXPECT_TRUE(v.allFinite());
  EXPECT_GE(v.minCoeff(), 0.0);
  EXPECT_NEAR(v(0), 1.0, 1e-12);
  EXPECT_LT(v(1), 1e-6);

  MatX nilpotent = MatX::Zero(3, 3);
  nilpotent(0, 1) = 5.0;
  nilpotent(1, 2) = 2.0;
  EXPECT_NEAR(PerronRoot(nilpotent, &v), 0.0, 1e-12);
  EXPECT_TRUE(v.allFinite());
  EXPECT_GE(v.minCoeff(), 0.0);

  EXPECT_THROW(PerronRoot(-MatX::Identity(2, 2)), InputError);
  EXPECT_THROW(PerronRoot(MatX::Ones(2, 3)), InputError);
  EXPECT_THROW(PerronRoot(MatX()), InputError);
}

// ---- Design scaling ---------------------------------------------------------------------------

TEST(DesignScaling, PerronFrobeniusEqualisesRowRatiosAtRhoZ) {
  std::mt19937_64 rng(11);
  for (const int n : {4, 6}) {
    for (int trial = 0; trial < 5; ++trial) {
      const MatXc g = RandomComplex(n, rng);
      const Scaling s = DesignScaling(g, 0.5, ScalingMethod::PerronFrobenius);
      EXPECT_EQ(s.method, ScalingMethod::PerronFrobenius);
      EXPECT_EQ(s.w_rad_s, 0.5);
      ASSERT_EQ(s.pre.size(), n);
      ASSERT_EQ(s.post.size(), n);
      EXPECT_GT(s.pre.minCoeff(), 0.0);
      EXPECT_GT(s.post.minCoeff(), 0.0);
      const double rho = SpectralRadius(InteractionMatrix(Paired(g, s.pairing)));
      const VecX rows = RowRatios(ScaledPlant(g, s));
      EXPECT_TRUE(test::Near(rows, VecX::Constant(n, rho), 0.0, 1e-9)) << "n " << n << " trial " << trial;
      EXPECT_NEAR(s.measure_after, rho, 1e-9 * rho);
      EXPECT_NEAR(s.measure_before, RowRatios(Paired(g, s.pairing)).maxCoeff(), 1e-14);
      EXPECT_LE(s.measure_after, s.measure_before);
      EXPECT_NEAR(s.row_dominance_after, rho, 1e-9 * rho);
      EXPECT_NEAR(s.row_dominance_before, RowRatios(g).maxCoeff(), 1e-14);
      EXPECT_NEAR(s.col_dominance_before, ColRatios(g).maxCoeff(), 1e-14);
      EXPECT_NEAR(s.col_dominance_after, ColRatios(ScaledPlant(g, s)).maxCoeff(), 1e-12);
    }
  }
}

TEST(DesignScaling, OneNormEqualisesColumnRatiosAtRhoZ) {
  std::mt19937_64 rng(12);
  for (const int n : {4, 6}) {
    for (int trial = 0; trial < 5; ++trial) {
      const MatXc g = RandomComplex(n, rng);
      const Scaling s = DesignScaling(g, 1.0, ScalingMethod::OneNorm);
      const double rho = SpectralRadius(InteractionMatrix(Paired(g, s.pairing)));
      const VecX cols = ColRatios(ScaledPlant(g, s));
      EXPECT_TRUE(test::Near(cols, VecX::Constant(n, rho), 0.0, 1e-9)) << "n " << n << " trial " << trial;
      EXPECT_NEAR(s.measure_after, rho, 1e-9 * rho);
      EXPECT_NEAR(s.measure_before, ColRatios(Paired(g, s.pairing)).maxCoeff(), 1e-14);
      EXPECT_LE(s.measure_after, s.measure_before);
      EXPECT_NEAR(s.col_dominance_after, rho, 1e-9 * rho);
    }
  }
}

TEST(DesignScaling, EdmundsMakesSquaredMagnitudesDoublyStochastic) {
  std::mt19937_64 rng(13);
  for (const int n : {2, 4, 6}) {
    for (int trial = 0; trial < 5; ++trial) {
      const MatXc g = RandomComplex(n, rng);
      const Scaling s = DesignScaling(g, 1.0, ScalingMethod::Edmunds);
      const MatX a = ScaledPlant(g, s).cwiseAbs2();
      EXPECT_TRUE(test::Near(a.rowwise().sum(), VecX::Ones(n), 1e-10)) << "n " << n << " trial " << trial;
      EXPECT_TRUE(test::Near(a.colwise().sum().transpose(), VecX::Ones(n), 1e-10));
      EXPECT_LE(s.measure_after, s.measure_before + 1e-12);
      EXPECT_NEAR(s.measure_before, g.squaredNorm(), 1e-12 * g.squaredNorm());
      // At the doubly stochastic point sum x_i a_ij y_j = n, and x_i y_j = (pre_i post_j)^2.
      const double geo = std::exp(2.0 * (s.pre.array().log().sum() + s.post.array().log().sum()) / n);
      EXPECT_NEAR(s.measure_after, n / geo, 1e-9 * s.measure_after);
      // The free factor is used to balance pre and post.
      EXPECT_NEAR(s.pre.array().log().sum(), s.post.array().log().sum(), 1e-9);
    }
  }
}

TEST(DesignScaling, EdmundsOfADiagonalPlantIsTheGeometricMean) {
  MatXc g = MatXc::Zero(3, 3);
  g.diagonal() << cd(2, 0), cd(0, -0.5), cd(4, 3);
  const Scaling s = DesignScaling(g, 0.0, ScalingMethod::Edmunds);
  EXPECT_NEAR(s.measure_before, 4.0 + 0.25 + 25.0, 1e-12);
  EXPECT_NEAR(s.measure_after, 3.0 * std::cbrt(4.0 * 0.25 * 25.0), 1e-12);  // AM-GM
  for (const ScalingMethod m : {ScalingMethod::OneNorm, ScalingMethod::PerronFrobenius}) {
    const Scaling t = DesignScaling(g, 0.0, m);
    EXPECT_EQ(t.measure_before, 0.0);
    EXPECT_EQ(t.measure_after, 0.0);
    EXPECT_EQ(t.pre, VecX::Ones(3));
    EXPECT_EQ(t.post, VecX::Ones(3));
    EXPECT_EQ(t.pairing, (std::vector<int>{0, 1, 2}));
  }
}

TEST(DesignScaling, PairingRecoversAPermutedDominantPlant) {
  std::mt19937_64 rng(14);
  const std::vector<int> perm = {2, 0, 3, 1, 4};
  MatXc dominant = 0.3 * RandomComplex(5, rng);
  for (int i = 0; i < 5; ++i) dominant(i, i) = std::polar(5.0 + i, 0.7 * i);
  MatXc g(5, 5);
  for (int i = 0; i < 5; ++i) g.col(perm[static_cast<size_t>(i)]) = dominant.col(i);
  for (const ScalingMethod m : kMethods) {
    const Scaling s = DesignScaling(g, 1.0, m);
    EXPECT_EQ(s.pairing, perm) << ScalingName(m);
    // As given, the diagonal of g is the weak part: its ratios are far worse than after.
    EXPECT_GT(s.row_dominance_before, 1.0) << ScalingName(m);
    EXPECT_LT(s.row_dominance_after, 1.0) << ScalingName(m);
  }
  const Scaling id = DesignScaling(dominant, 1.0, ScalingMethod::PerronFrobenius);
  EXPECT_EQ(id.pairing, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(DesignScaling, NeverWorsensTheMeasureItOptimises) {
  std::mt19937_64 rng(15);
  std::uniform_int_distribution<int> size(2, 7);
  std::uniform_real_distribution<double> decades(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = size(rng);
    MatXc g = RandomComplex(n, rng);
    // Badly scaled rows and columns, as physical plants have.
    for (int i = 0; i < n; ++i) {
      g.row(i) *= std::pow(10.0, decades(rng));
      g.col(i) *= std::pow(10.0, decades(rng));
    }
    for (const ScalingMethod m : kMethods) {
      const Scaling s = DesignScaling(g, 1.0, m);
      const double slack = m == ScalingMethod::Edmunds ? 1e-12 * s.measure_before : 0.0;
      EXPECT_LE(s.measure_after, s.measure_before + slack) << ScalingName(m) << " trial " << trial;
      EXPECT_TRUE(s.pre.allFinite() && s.post.allFinite()) << ScalingName(m) << " trial " << trial;
      EXPECT_GT(s.pre.minCoeff(), 0.0);
      EXPECT_GT(s.post.minCoeff(), 0.0);
      EXPECT_TRUE(std::isfinite(s.row_dominance_after) && std::isfinite(s.col_dominance_after));
      std::vector<int> sorted = s.pairing;
      std::sort(sorted.begin(), sorted.end());
      std::vector<int> iota(static_cast<size_t>(n));
      std::iota(iota.begin(), iota.end(), 0);
      EXPECT_EQ(sorted, iota);
    }
  }
}

TEST(DesignScaling, ReducibleInteractionGivesFinitePositiveFactors) {
  // Lower triangular: Z is reducible and its Perron vectors have zero entries.
  MatXc g(3, 3);
  g << cd(1, 0), 0, 0,            //
      cd(0.5, 0.5), cd(2, 0), 0,  //
      cd(0.3, 0), cd(0, 0.4), cd(1, -1);
  for (const ScalingMethod m : kMethods) {
    const Scaling s = DesignScaling(g, 1.0, m);
    EXPECT_TRUE(s.pre.allFinite() && s.post.allFinite()) << ScalingName(m);
    EXPECT_GT(s.pre.minCoeff(), 0.0) << ScalingName(m);
    EXPECT_GT(s.post.minCoeff(), 0.0) << ScalingName(m);
    EXPECT_LE(s.measure_after, s.measure_before) << ScalingName(m);
    EXPECT_FALSE(std::isnan(s.measure_after)) << ScalingName(m);
    // rho(Z) = 0: the interaction can be scaled down towards zero, if not to it.
    if (m != ScalingMethod::Edmunds) {
      EXPECT_LT(s.measure_after, 1e-3 * s.measure_before) << ScalingName(m);
    }
  }
}

TEST(DesignScaling, ZeroDiagonalAsGivenIsRepairedOrRejected) {
  MatXc anti(2, 2);
  anti << 0, cd(3, 0), cd(0, 2), 0;
  const Scaling s = DesignScaling(anti, 1.0, ScalingMethod::PerronFrobenius);
  EXPECT_EQ(s.pairing, (std::vector<int>{1, 0}));
  EXPECT_EQ(s.row_dominance_before, std::numeric_limits<double>::infinity());
  EXPECT_EQ(s.row_dominance_after, 0.0);

  MatXc singular = MatXc::Ones(3, 3);
  singular.col(1).setZero();  // every pairing puts a zero on the diagonal
  for (const ScalingMethod m : kMethods) {
    try {
      DesignScaling(singular, 1.0, m);
      FAIL() << ScalingName(m) << ": a structurally singular G was accepted";
    } catch (const RunError& e) {
      EXPECT_NE(std::string(e.what()).find("structurally singular"), std::string::npos) << e.what();
    }
  }
}

TEST(DesignScaling, RejectsBadInput) {
  EXPECT_THROW(DesignScaling(MatXc::Ones(9, 9), 1.0, ScalingMethod::Edmunds), InputError);
  EXPECT_THROW(DesignScaling(MatXc::Ones(2, 3), 1.0, ScalingMethod::Edmunds), InputError);
  EXPECT_THROW(DesignScaling(MatXc(), 1.0, ScalingMethod::Edmunds), InputError);
  EXPECT_THROW(DesignScaling(MatXc::Identity(2, 2), -1.0, ScalingMethod::Edmunds), InputError);
  MatXc nan = MatXc::Identity(2, 2);
  nan(0, 1) = cd(0, std::numeric_limits<double>::infinity());
  EXPECT_THROW(DesignScaling(nan, 1.0, ScalingMethod::OneNorm), RunError);
  // n = 8 is still enumerated (40320 permutations).
  std::mt19937_64 rng(16);
  const Scaling s = DesignScaling(RandomComplex(8, rng), 1.0, ScalingMethod::Edmunds);
  EXPECT_EQ(s.pairing.size(), 8u);
}

// ---- The book's case (Eq. 4.2) ----------------------------------------------------------------

// G(s) = C (s I - A)^-1 B + D, computed here so that the test does not depend on frequency.cc.
MatXc FrequencyPoint(const StateSpace& ss, cd s, Eigen::Index n) {
  const MatXc sI_A = s * MatXc::Identity(n, n) - ss.A.cast<cd>();
  return ss.C.cast<cd>() * sI_A.partialPivLu().solve(ss.B.cast<cd>()) + ss.D.cast<cd>();
}

struct BookCase {
  StateSpace ss;
  VecX w;
  std::vector<MatXc> G;
};

// G(j w) = (j w I - A)^-1 B (C = I, D = 0) on the book's grid logspace(-5, 2, 100).
const BookCase& Book() {
  static const BookCase c = [] {
    BookCase b;
    b.ss = BookVelocityModel(MakeModel(BenchmarkVehicle()), 0.001, 0.05);
    b.w.resize(100);
    for (int k = 0; k < 100; ++k) b.w(k) = std::pow(10.0, -5.0 + 7.0 * k / 99.0);
    const Eigen::Index n = b.ss.A.rows();
    for (int k = 0; k < 100; ++k) b.G.push_back(FrequencyPoint(b.ss, cd(0.0, b.w(k)), n));
    return b;
  }();
  return c;
}

TEST(BookCase, DominanceNormsMatchTheBook) {
  const DominanceRatios d = Dominance(Book().G, Book().w);
  // docs/model.md: 3.21e3 and 7.6e5 (the book: 3.21e3, 7.58e5). Tolerance 1 % relative: the book
  // and docs/model.md print three significant figures, and the model data carry four decimals.
  EXPECT_NEAR(d.row_norm, 3.21e3, 0.01 * 3.21e3);
  EXPECT_NEAR(d.col_norm, 7.6e5, 0.01 * 7.6e5);
  std::cout << fmt::format("book dominance norms: row {:.6g}, column {:.6g}\n", d.row_norm, d.col_norm);
  RecordProperty("row_norm", fmt::format("{:.6g}", d.row_norm));
  RecordProperty("col_norm", fmt::format("{:.6g}", d.col_norm));
}

TEST(BookCase, DesignScalingAtW038) {
  const BookCase& b = Book();
  const MatXc g = FrequencyPoint(b.ss, cd(0.0, 0.38), b.ss.A.rows());
  for (const ScalingMethod m : kMethods) {
    const Scaling s = DesignScaling(g, 0.38, m);
    EXPECT_LE(s.measure_after, s.measure_before * (1.0 + 1e-12)) << ScalingName(m);
    EXPECT_TRUE(s.pre.allFinite() && s.post.allFinite()) << ScalingName(m);
    std::string pairing;
    for (const int p : s.pairing) pairing += fmt::format("{}", p + 1);
    const std::string line = fmt::format(
        "book scaling at 0.38 rad/s, {:>16}: pairing {}, measure {:.4g} -> {:.4g}, max row ratio {:.4g} -> "
        "{:.4g}, max column ratio {:.4g} -> {:.4g}",
        ScalingName(m), pairing, s.measure_before, s.measure_after, s.row_dominance_before,
        s.row_dominance_after, s.col_dominance_before, s.col_dominance_after);
    std::cout << line << "\n";
    RecordProperty(ScalingName(m), line);
  }
}

// ---- Figures ----------------------------------------------------------------------------------

class AnalysisPlotsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / fmt::format("rovbench_interaction_test_{}_{}", info->name(),
                                                std::chrono::steady_clock::now().time_since_epoch().count());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  static void ExpectPng(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 10u * 1024u) << p;
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p;
  }

  static SigmaResult Sigma(const BookCase& b) {
    SigmaResult s;
    s.w_rad_s = b.w;
    s.singular_values.resize(6, b.w.size());
    s.condition_number.resize(b.w.size());
    for (Eigen::Index k = 0; k < b.w.size(); ++k) {
      const Eigen::JacobiSVD<MatXc> svd(b.G[static_cast<size_t>(k)]);
      s.singular_values.col(k) = svd.singularValues();
      s.condition_number(k) = svd.singularValues()(0) / svd.singularValues()(5);
    }
    return s;
  }

  fs::path dir_;
};

TEST_F(AnalysisPlotsTest, BothFiguresWritePngs) {
  const BookCase& b = Book();
  const GershgorinBands bands = Gershgorin(b.G, b.w);
  PlotNyquistArray(b.G, b.w, bands, b.ss.outputs, b.ss.inputs, Path("nyquist.png"), "Direct Nyquist array");
  ExpectPng(dir_ / "nyquist.png");
  PlotSingularValues(Sigma(b), Path("sigma.png"), "Singular values #1");
  ExpectPng(dir_ / "sigma.png");
  // Nothing but the two figures: no temporary files left behind.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"nyquist.png", "sigma.png"}));
}

TEST_F(AnalysisPlotsTest, LargerThanSixDrawsTheTopLeftBlockAndDefaultNames) {
  std::mt19937_64 rng(17);
  std::vector<MatXc> G;
  for (int k = 0; k < 20; ++k) G.push_back(RandomComplex(7, rng) + 3.0 * MatXc::Identity(7, 7));
  const VecX w = VecX::LinSpaced(20, 0.1, 2.0);
  PlotNyquistArray(G, w, Gershgorin(G, w), {}, {}, Path("seven.png"), "7x7");
  ExpectPng(dir_ / "seven.png");
}

TEST_F(AnalysisPlotsTest, BadPathAndBadData) {
  const BookCase& b = Book();
  const GershgorinBands bands = Gershgorin(b.G, b.w);
  EXPECT_THROW(PlotNyquistArray(b.G, b.w, bands, {}, {}, Path("no_such_dir/n.png"), "x"), InputError);
  EXPECT_THROW(PlotSingularValues(Sigma(b), Path("no_such_dir/s.png"), "x"), InputError);
  EXPECT_THROW(PlotNyquistArray(b.G, b.w, bands, {"a"}, {}, Path("n.png"), "x"), InputError);

  std::vector<MatXc> G = b.G;
  G[3](1, 2) = cd(std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_THROW(PlotNyquistArray(G, b.w, bands, {}, {}, Path("n.png"), "x"), RunError);
  SigmaResult s = Sigma(b);
  s.condition_number(5) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(PlotSingularValues(s, Path("s.png"), "x"), RunError);
  EXPECT_THROW(PlotSingularValues(SigmaResult{}, Path("s.png"), "x"), RunError);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace rovbench
