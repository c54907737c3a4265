// Modes, transmission zeros, controllability/observability, PBH, condition number and minimal
// realisation against systems whose answers are known by hand.
#include "rovbench/analysis/properties.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "rovbench/analysis/book_linear.h"
#include "rovbench/analysis/frequency.h"
#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::MakeSs;
using test::RandomMatrix;

using Complex = std::complex<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();

MatX RandomOrthogonal(Eigen::Index n) {
  return Eigen::HouseholderQR<MatX>(RandomMatrix(n, n)).householderQ() * MatX::Identity(n, n);
}

// sigma_min / sigma_max of the Rosenbrock matrix [A - zI, B; C, D]: ~eps at an invariant zero of a
// square system. This is the definition of a zero, independent of AB08ND's staircase.
double RosenbrockRelativeSigmaMin(const StateSpace& ss, Complex z) {
  const Eigen::Index n = ss.A.rows(), m = ss.B.cols(), p = ss.C.rows();
  Eigen::MatrixXcd r(n + p, n + m);
  r << ss.A.cast<Complex>() - z * Eigen::MatrixXcd::Identity(n, n), ss.B.cast<Complex>(),
      ss.C.cast<Complex>(), ss.D.cast<Complex>();
  const VecX s = Eigen::JacobiSVD<Eigen::MatrixXcd>(r).singularValues();
  return s(s.size() - 1) / s(0);
}

// Eigenvalues and zeros of these small, well-conditioned examples are backward stable to a few
// ulps of ||A|| (<= 10 here): 1e-12 leaves a factor 100 of headroom and still catches any real error.
constexpr double kRootTol = 1e-12;

// --- AnalyzeModes ---------------------------------------------------------------------------------

MatX BlockDiag(const MatX& a, const MatX& b) {
  MatX m = MatX::Zero(a.rows() + b.rows(), a.cols() + b.cols());
  m.topLeftCorner(a.rows(), a.cols()) = a;
  m.bottomRightCorner(b.rows(), b.cols()) = b;
  return m;
}

MatX Scalar(double x) { return MatX::Constant(1, 1, x); }

MatX Oscillator() {  // -1 +- 2i
  MatX a(2, 2);
  a << -1, 2, -2, -1;
  return a;
}

TEST(AnalyzeModes, KnownEigenvaluesGiveExactFrequencyDampingAndTimeConstant) {
  const ModalAnalysis ma = AnalyzeModes(BlockDiag(BlockDiag(Oscillator(), Scalar(-3)), Scalar(0)));
  ASSERT_EQ(ma.modes.size(), 4u);
  // Sorted by real part, then imaginary part: -3, -1 - 2i, -1 + 2i, 0.
  const Complex want[4] = {{-3, 0}, {-1, -2}, {-1, 2}, {0, 0}};
  const double wn[4] = {3, std::sqrt(5.0), std::sqrt(5.0), 0};
  const double zeta[4] = {1, 1 / std::sqrt(5.0), 1 / std::sqrt(5.0), 1};  // 1 at lambda = 0 by convention
  const double tau[4] = {1.0 / 3.0, 1, 1, kInf};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(ma.modes[i].eigenvalue.real(), want[i].real(), kRootTol) << i;
    EXPECT_NEAR(ma.modes[i].eigenvalue.imag(), want[i].imag(), kRootTol) << i;
    EXPECT_NEAR(ma.modes[i].natural_frequency_rad_s, wn[i], kRootTol) << i;
    EXPECT_NEAR(ma.modes[i].damping_ratio, zeta[i], kRootTol) << i;
    if (std::isinf(tau[i])) {
      EXPECT_EQ(ma.modes[i].time_constant_s, kInf) << i;
    } else {
      EXPECT_NEAR(ma.modes[i].time_constant_s, tau[i], kRootTol) << i;
    }
  }
  // A simple (semisimple) eigenvalue at 0 is marginal, not unstable.
  EXPECT_EQ(ma.stability, Stability::MarginallyStable);
  EXPECT_EQ(ma.verdict,
            "marginally stable: 1 eigenvalue at 0 (|Re| <= 3e-09)");  // tol * |lambda|max = 1e-9 * 3
}

TEST(AnalyzeModes, AllInTheLeftHalfPlaneIsAsymptoticallyStable) {
  const ModalAnalysis ma = AnalyzeModes(BlockDiag(Oscillator(), Scalar(-3)));
  EXPECT_EQ(ma.stability, Stability::AsymptoticallyStable);
  EXPECT_NE(ma.verdict.find("largest real part -1"), std::string::npos) << ma.verdict;
}

TEST(AnalyzeModes, JordanBlockAtZeroIsUnstable) {
  MatX j(2, 2);
  j << 0, 1, 0, 0;  // double integrator: t grows without bound
  const ModalAnalysis ma = AnalyzeModes(BlockDiag(j, Scalar(-1)));
  EXPECT_EQ(ma.stability, Stability::Unstable);
  EXPECT_NE(ma.verdict.find("not semisimple (algebraic multiplicity 2, geometric 1)"), std::string::npos)
      << ma.verdict;
}

TEST(AnalyzeModes, SemisimpleDoubleZeroAndUndampedOscillatorAreMarginal) {
  const ModalAnalysis zero = AnalyzeModes(MatX::Zero(2, 2));
  EXPECT_EQ(zero.stability, Stability::MarginallyStable);
  EXPECT_EQ(zero.verdict, "marginally stable: 2 eigenvalues at 0 (|Re| <= 1e-09)");

  MatX osc(2, 2);
  osc << 0, 1, -4, 0;  // +- 2i
  const ModalAnalysis ma = AnalyzeModes(osc);
  EXPECT_EQ(ma.stability, Stability::MarginallyStable);
  ASSERT_EQ(ma.modes.size(), 2u);
  EXPECT_NEAR(ma.modes[1].eigenvalue.imag(), 2.0, kRootTol);
  EXPECT_NEAR(ma.modes[1].natural_frequency_rad_s, 2.0, kRootTol);
  EXPECT_NEAR(ma.modes[1].damping_ratio, 0.0, kRootTol);
  EXPECT_EQ(ma.modes[1].time_constant_s, kInf);
}

TEST(AnalyzeModes, DefectiveImaginaryPairIsUnstable) {
  // [J I; 0 J] with J = +-i: resonance, t sin t grows. A defective eigenvalue can come out of the
  // QR iteration split by up to ~sqrt(eps); the geometric multiplicity is checked on the cluster.
  MatX j(2, 2);
  j << 0, 1, -1, 0;
  MatX a = BlockDiag(j, j);
  a.topRightCorner(2, 2) = MatX::Identity(2, 2);
  const ModalAnalysis ma = AnalyzeModes(a);
  EXPECT_EQ(ma.stability, Stability::Unstable);
  EXPECT_NE(
      ma.verdict.find("on the imaginary axis is not semisimple (algebraic multiplicity 2, geometric 1)"),
      std::string::npos)
      << ma.verdict;
}

TEST(AnalyzeModes, PositiveEigenvalueIsUnstable) {
  MatX a(2, 2);
  a << -1, 0, 0, 0.5;
  const ModalAnalysis ma = AnalyzeModes(a);
  EXPECT_EQ(ma.stability, Stability::Unstable);
  EXPECT_EQ(ma.verdict, "unstable: 1 eigenvalue with Re > 1e-09 (largest real part 0.5)");
  EXPECT_EQ(ma.modes[1].time_constant_s, kInf);
  EXPECT_NEAR(ma.modes[1].damping_ratio, -1.0, kRootTol);
}

TEST(AnalyzeModes, RejectsANonSquareMatrix) { EXPECT_THROW(AnalyzeModes(MatX::Zero(2, 3)), InputError); }

// --- TransmissionZeros ----------------------------------------------------------------------------

// Controllable canonical form of (b2 s^2 + b1 s + b0) / (s^2 + a1 s + a0).
StateSpace Companion2(double a1, double a0, double b1, double b0, double d) {
  MatX A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, -a0, -a1;
  B << 0, 1;
  C << b0, b1;
  return MakeSs(A, B, C, Scalar(d));
}

TEST(TransmissionZeros, SisoZeroOfTheNumerator) {
  // G(s) = (s + 2) / ((s + 1)(s + 3)) = (s + 2) / (s^2 + 4 s + 3).
  const std::vector<Complex> z = TransmissionZeros(Companion2(4, 3, 1, 2, 0));
  ASSERT_EQ(z.size(), 1u);
  EXPECT_NEAR(z[0].real(), -2.0, kRootTol);
  EXPECT_EQ(z[0].imag(), 0.0);
}

TEST(TransmissionZeros, SisoWithFeedthrough) {
  // G(s) = 2 + (s + 2)/(s^2 + 4 s + 3) = (2 s^2 + 9 s + 8)/(s^2 + 4 s + 3): zeros (-9 +- sqrt(17))/4.
  const std::vector<Complex> z = TransmissionZeros(Companion2(4, 3, 1, 2, 2));
  ASSERT_EQ(z.size(), 2u);
  EXPECT_NEAR(z[0].real(), (-9 - std::sqrt(17.0)) / 4, kRootTol);
  EXPECT_NEAR(z[1].real(), (-9 + std::sqrt(17.0)) / 4, kRootTol);
  EXPECT_NEAR(z[0].imag(), 0.0, kRootTol);
  EXPECT_NEAR(z[1].imag(), 0.0, kRootTol);
}

TEST(TransmissionZeros, SquareMimoWithFeedthroughHasTheRightHalfPlaneZeroAtFour) {
  // Skogestad & Postlethwaite's example G(s) = 1/(s+2) [s-1 4; 4.5 2(s-1)]:
  // det G = 2 (s - 4)(s + 2)/(s + 2)^2, so one zero at s = 4. One-state realisation: G = D + R/(s+2)
  // with D = diag(1, 2) and R = G's numerator at s = -2 = [-3 4; 4.5 -6] = [1; -1.5] [-3 4].
  MatX A(1, 1), B(1, 2), C(2, 1), D(2, 2);
  A << -2;
  B << -3, 4;
  C << 1, -1.5;
  D << 1, 0, 0, 2;
  const std::vector<Complex> z = TransmissionZeros(MakeSs(A, B, C, D));
  ASSERT_EQ(z.size(), 1u);
  EXPECT_NEAR(z[0].real(), 4.0, kRootTol);
  EXPECT_NEAR(z[0].imag(), 0.0, kRootTol);
}

// G(s) = [1/(s+1) 1/(s+2); 1/(s+3) k/(s+4)] realised with one state per pole (rank-1 residues at
// distinct poles, so the realisation is minimal).
StateSpace Coupled2x2(double k) {
  MatX A = MatX::Zero(4, 4), B(4, 2), C(2, 4);
  A.diagonal() << -1, -2, -3, -4;
  B << 1, 0, 0, 1, 1, 0, 0, 1;
  C << 1, 1, 0, 0, 0, 0, 1, k;
  return MakeSs(A, B, C, MatX::Zero(2, 2));
}

TEST(TransmissionZeros, StrictlyProperSquareMimoWithAComplexPair) {
  // k = 2: det G = (s^2 + 5 s + 8) / ((s+1)(s+2)(s+3)(s+4)): zeros -5/2 +- i sqrt(7)/2.
  const StateSpace ss = Coupled2x2(2);
  const std::vector<Complex> z = TransmissionZeros(ss);
  ASSERT_EQ(z.size(), 2u);
  EXPECT_NEAR(z[0].real(), -2.5, kRootTol);
  EXPECT_NEAR(z[0].imag(), -std::sqrt(7.0) / 2, kRootTol);
  EXPECT_NEAR(z[1].real(), -2.5, kRootTol);
  EXPECT_NEAR(z[1].imag(), std::sqrt(7.0) / 2, kRootTol);
  // And, independently of the staircase, the system matrix loses rank there.
  for (const Complex& zi : z) EXPECT_LT(RosenbrockRelativeSigmaMin(ss, zi), 1e-14);
  // k = 1: det G = 2 / (...): no finite zero, and none invented.
  EXPECT_TRUE(TransmissionZeros(Coupled2x2(1)).empty());
}

// One input, two outputs, den = (s+1)(s+3)(s+4) = s^3 + 8 s^2 + 19 s + 12 in controllable
// canonical form; each output row holds its numerator b0 b1 b2.
StateSpace OneInputTwoOutputs(double b0_1, double b1_1, double b0_2, double b1_2) {
  MatX A(3, 3), B(3, 1), C(2, 3);
  A << 0, 1, 0, 0, 0, 1, -12, -19, -8;
  B << 0, 0, 1;
  C << b0_1, b1_1, 1, b0_2, b1_2, 1;
  return MakeSs(A, B, C, MatX::Zero(2, 1));
}

TEST(TransmissionZeros, NonSquareSystemHasOnlyTheZeroItsOutputsShare) {
  // y1 = (s+2)(s+4)/den, y2 = (s+2)(s+3)/den: G(-2) = 0, so -2 is a zero of the column.
  const std::vector<Complex> shared = TransmissionZeros(OneInputTwoOutputs(8, 6, 6, 5));
  ASSERT_EQ(shared.size(), 1u);
  EXPECT_NEAR(shared[0].real(), -2.0, kRootTol);
  EXPECT_NEAR(shared[0].imag(), 0.0, kRootTol);
  // y1 = (s+2)(s+4)/den, y2 = (s+3)(s+5)/den: G(s) never vanishes, so no zeros (the SISO zeros
  // -2, -4, -3, -5 of the single entries are not zeros of the 2x1 system).
  EXPECT_TRUE(TransmissionZeros(OneInputTwoOutputs(8, 6, 15, 8)).empty());
}

// The same system in state coordinates x' = T x with T a random orthogonal matrix times a random
// diagonal scaling of 1e-2..1e2: the zeros are invariant, but the rank decisions inside AB08ND see
// different rounding. This is the case that SLICOT's default tolerance got wrong in ~6% of draws
// (spurious zeros near 1e14, or the shared zero lost).
StateSpace RandomCoordinates(const StateSpace& ss) {
  const Eigen::Index n = ss.A.rows();
  VecX scale(n);
  for (Eigen::Index i = 0; i < n; ++i) scale(i) = std::pow(10.0, test::Uniform(-2.0, 2.0));
  const MatX T = scale.asDiagonal() * RandomOrthogonal(n), Ti = T.inverse();
  return MakeSs(T * ss.A * Ti, T * ss.B, ss.C * Ti, ss.D);
}

TEST(TransmissionZeros, DoNotDependOnTheStateCoordinates) {
  const StateSpace shared = OneInputTwoOutputs(8, 6, 6, 5), unshared = OneInputTwoOutputs(8, 6, 15, 8);
  const StateSpace coupled = Coupled2x2(2), no_zero = Coupled2x2(1);
  for (int trial = 0; trial < 300; ++trial) {
    const std::vector<Complex> z1 = TransmissionZeros(RandomCoordinates(shared));
    ASSERT_EQ(z1.size(), 1u) << trial;
    // cond(T) up to 1e4 costs accuracy: 1e-9 is still 1e-4 of the distance to the poles.
    EXPECT_NEAR(z1[0].real(), -2.0, 1e-9) << trial;
    EXPECT_TRUE(TransmissionZeros(RandomCoordinates(unshared)).empty()) << trial;
    EXPECT_TRUE(TransmissionZeros(RandomCoordinates(no_zero)).empty()) << trial;
    const std::vector<Complex> z2 = TransmissionZeros(RandomCoordinates(coupled));
    ASSERT_EQ(z2.size(), 2u) << trial;
    for (const Complex& z : z2) {
      EXPECT_NEAR(z.real(), -2.5, 1e-9) << trial;
      EXPECT_NEAR(std::abs(z.imag()), std::sqrt(7.0) / 2, 1e-9) << trial;
    }
  }
}

TEST(TransmissionZeros, NoInputsNoOutputsOrNoStatesGiveNoZeros) {
  const StateSpace ss = Companion2(4, 3, 1, 2, 0);
  EXPECT_TRUE(TransmissionZeros(MakeSs(ss.A, MatX::Zero(2, 0), ss.C, MatX::Zero(1, 0))).empty());
  EXPECT_TRUE(TransmissionZeros(MakeSs(ss.A, ss.B, MatX::Zero(0, 2), MatX::Zero(0, 1))).empty());
  EXPECT_TRUE(
      TransmissionZeros(MakeSs(MatX::Zero(0, 0), MatX::Zero(0, 1), MatX::Zero(1, 0), Scalar(1))).empty());
}

TEST(TransmissionZeros, RejectsInconsistentSizes) {
  StateSpace ss = Companion2(4, 3, 1, 2, 0);
  ss.D = MatX::Zero(2, 1);
  EXPECT_THROW(TransmissionZeros(ss), InputError);
}

// --- Controllability, observability, PBH ------------------------------------------------------------

TEST(ControllabilityRank, DoubleIntegratorIsControllable) {
  MatX A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const RankResult r = ControllabilityRank(A, B);
  EXPECT_EQ(r.rank, 2);
  EXPECT_EQ(r.full, 2);
  EXPECT_EQ(r.tolerance, 1e-10);
  ASSERT_EQ(r.singular_values.size(), 2);
  // [B AB] = [0 1; 1 0] with unit blocks: both singular values 1.
  EXPECT_TRUE(test::Near(r.singular_values, VecX::Ones(2), 1e-15));
}

TEST(ControllabilityRank, DetectsUncontrollablePairs) {
  MatX A = MatX::Zero(2, 2), B(2, 1);
  A.diagonal() << -1, -2;
  B << 1, 0;  // the second state is not driven
  EXPECT_EQ(ControllabilityRank(A, B).rank, 1);
  // A repeated eigenvalue needs as many inputs as Jordan blocks: one input cannot steer two
  // identical decoupled states independently.
  const MatX A2 = -MatX::Identity(2, 2);
  const RankResult r = ControllabilityRank(A2, MatX::Ones(2, 1));
  EXPECT_EQ(r.rank, 1);
  EXPECT_EQ(r.full, 2);
  EXPECT_EQ(ControllabilityRank(A2, MatX::Identity(2, 2)).rank, 2);
}

TEST(ObservabilityRank, DetectsUnobservablePairs) {
  MatX A = MatX::Zero(2, 2), C(1, 2);
  A.diagonal() << -1, -2;
  C << 1, 0;
  EXPECT_EQ(ObservabilityRank(A, C).rank, 1);
  C << 1, 1;
  EXPECT_EQ(ObservabilityRank(A, C).rank, 2);
  EXPECT_THROW(ObservabilityRank(A, MatX::Ones(1, 3)), InputError);
}

// diag(-1, -2, -3) with -2 not driven by B and -3 not seen by C, in coordinates rotated by a
// random orthogonal Q so that nothing is visible from the sparsity pattern.
struct Decoupled {
  StateSpace diagonal, rotated;
};
Decoupled MakeDecoupled() {
  MatX A = MatX::Zero(3, 3), B(3, 1), C(1, 3);
  A.diagonal() << -1, -2, -3;
  B << 1, 0, 1;
  C << 1, 1, 0;
  Decoupled d;
  d.diagonal = MakeSs(A, B, C, Scalar(0.5));
  const MatX Q = RandomOrthogonal(3);
  d.rotated = MakeSs(Q * A * Q.transpose(), Q * B, C * Q.transpose(), Scalar(0.5));
  return d;
}

TEST(PbhTest, FlagsExactlyTheUncontrollableAndUnobservableEigenvalues) {
  const Decoupled d = MakeDecoupled();
  for (const StateSpace* ss : {&d.diagonal, &d.rotated}) {
    const std::vector<PbhResult> r = PbhTest(ss->A, ss->B, ss->C);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_NEAR(r[0].eigenvalue.real(), -3.0, kRootTol);
    EXPECT_NEAR(r[1].eigenvalue.real(), -2.0, kRootTol);
    EXPECT_NEAR(r[2].eigenvalue.real(), -1.0, kRootTol);
    EXPECT_TRUE(r[0].controllable);
    EXPECT_FALSE(r[0].observable);
    EXPECT_EQ(r[0].observability_rank, 2);
    EXPECT_FALSE(r[1].controllable);
    EXPECT_EQ(r[1].controllability_rank, 2);
    EXPECT_TRUE(r[1].observable);
    EXPECT_TRUE(r[2].controllable);
    EXPECT_TRUE(r[2].observable);
    // The Kalman ranks agree: one mode missing from each.
    EXPECT_EQ(ControllabilityRank(ss->A, ss->B).rank, 2);
    EXPECT_EQ(ObservabilityRank(ss->A, ss->C).rank, 2);
  }
}

TEST(PbhTest, MergesARepeatedEigenvalue) {
  // -I (2x2) with one input: a single eigenvalue -1, rank [0 b] = 1 < 2.
  const std::vector<PbhResult> r = PbhTest(-MatX::Identity(2, 2), MatX::Ones(2, 1), MatX::Identity(2, 2));
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].eigenvalue, Complex(-1, 0));
  EXPECT_EQ(r[0].controllability_rank, 1);
  EXPECT_FALSE(r[0].controllable);
  EXPECT_TRUE(r[0].observable);
}

// --- ConditionNumber ------------------------------------------------------------------------------

TEST(ConditionNumber, RatioOfExtremeSingularValues) {
  MatX a = MatX::Zero(2, 2);
  a.diagonal() << 1, -1e-3;
  EXPECT_NEAR(ConditionNumber(a), 1e3, 1e3 * 1e-14);
  EXPECT_NEAR(ConditionNumber(RandomOrthogonal(4)), 1.0, 1e-14);  // orthogonal: all sigma = 1
  MatX singular = MatX::Zero(2, 2);
  singular(0, 0) = 1;
  EXPECT_EQ(ConditionNumber(singular), kInf);
}

// --- MinimalRealization ---------------------------------------------------------------------------

// Relative agreement of two complex matrices, entry by entry in modulus.
::testing::AssertionResult ComplexNear(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b, double rel) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return ::testing::AssertionFailure() << "size differs";
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (!(std::abs(a(i, j) - b(i, j)) <= rel * std::abs(b(i, j)))) {
        return ::testing::AssertionFailure()
               << "entry (" << i << "," << j << "): " << a(i, j) << " vs " << b(i, j);
      }
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(MinimalRealization, RemovesTheUncontrollableAndTheUnobservableMode) {
  const Decoupled d = MakeDecoupled();
  const StateSpace mr = MinimalRealization(d.rotated);
  // What is left is 1/(s+1) + 0.5.
  ASSERT_EQ(mr.state_count(), 1);
  EXPECT_NEAR(mr.A(0, 0), -1.0, kRootTol);
  EXPECT_NEAR(mr.C(0, 0) * mr.B(0, 0), 1.0, kRootTol);
  EXPECT_EQ(mr.D(0, 0), 0.5);
  EXPECT_EQ(mr.states, std::vector<std::string>{"x1"});
  EXPECT_EQ(mr.inputs, d.rotated.inputs);
  EXPECT_EQ(mr.outputs, d.rotated.outputs);
}

TEST(MinimalRealization, DefaultToleranceIsRobustToTheCoordinates) {
  // SLICOT's own default (n^2 eps) kept more than one state here in ~11% of rotations; the
  // sqrt(eps) default must remove both decoupled modes every time.
  for (int trial = 0; trial < 300; ++trial) {
    EXPECT_EQ(MinimalRealization(MakeDecoupled().rotated).state_count(), 1) << trial;
  }
}

TEST(MinimalRealization, KeepsTheFrequencyResponseOfARandomMimoSystem) {
  // Kalman form: 4 controllable and observable states; state 4 is driven by none of them nor by
  // B (uncontrollable) but is seen by C and feeds the first four; state 5 is driven by them and B but
  // never seen (unobservable). Then rotated by a random orthogonal Q.
  const int n = 6, m = 2, p = 3;
  MatX A = MatX::Zero(n, n);
  A.topLeftCorner(4, 4) = RandomMatrix(4, 4) - 5.0 * MatX::Identity(4, 4);  // Re(lambda) <= -1 (Gershgorin)
  A.block(0, 4, 4, 1) = RandomMatrix(4, 1);
  A(4, 4) = -0.7;
  A.block(5, 0, 1, 4) = RandomMatrix(1, 4);
  A(5, 5) = -1.3;
  MatX B = RandomMatrix(n, m);
  B.row(4).setZero();
  MatX C = RandomMatrix(p, n);
  C.col(5).setZero();
  const MatX D = RandomMatrix(p, m);
  const MatX Q = RandomOrthogonal(n);
  const StateSpace full = MakeSs(Q * A * Q.transpose(), Q * B, C * Q.transpose(), D);

  const StateSpace mr = MinimalRealization(full);
  EXPECT_EQ(mr.state_count(), 4);
  EXPECT_EQ(mr.D, full.D);
  EXPECT_EQ(mr.states, (std::vector<std::string>{"x1", "x2", "x3", "x4"}));
  EXPECT_NO_THROW(ValidateStateSpace(mr, "minimal"));
  VecX w(5);
  w << 0.01, 0.3, 1, 4, 50;
  const std::vector<Eigen::MatrixXcd> g_full = FrequencyResponse(full, w), g_min = FrequencyResponse(mr, w);
  // Orthogonal reductions are backward stable: agreement to ~1e-15 relative on this well-conditioned
  // system; 1e-10 asks for that with margin, and a lost or kept mode would be off by O(1e-1).
  for (Eigen::Index k = 0; k < w.size(); ++k) EXPECT_TRUE(ComplexNear(g_min[k], g_full[k], 1e-10)) << w(k);
}

TEST(MinimalRealization, KeepsAMinimalSystemAndEmptiesOneWithoutOutputs) {
  const StateSpace ss = Companion2(4, 3, 1, 2, 0);  // (s+2)/((s+1)(s+3)): minimal
  EXPECT_EQ(MinimalRealization(ss).state_count(), 2);
  // (s+1)/((s+1)(s+3)) cancels: order 1.
  EXPECT_EQ(MinimalRealization(Companion2(4, 3, 1, 1, 0)).state_count(), 1);
  const StateSpace none = MinimalRealization(MakeSs(ss.A, ss.B, MatX::Zero(0, 2), MatX::Zero(0, 1)));
  EXPECT_EQ(none.state_count(), 0);
  EXPECT_EQ(none.B.cols(), 1);
}

// --- The book's velocity model (Sect. 4.1) ----------------------------------------------------------

TEST(BookModelProperties, NoZerosFullRanksAndASingularA) {
  const StateSpace ss = BookVelocityModel(MakeModel(BenchmarkVehicle()), 0.001, 0.05);
  // Sect. 4.1: MATLAB's tzero finds none (B is square and invertible, C = I, D = 0).
  EXPECT_TRUE(TransmissionZeros(ss).empty());
  EXPECT_EQ(ControllabilityRank(ss.A, ss.B).rank, 6);
  EXPECT_EQ(ObservabilityRank(ss.A, ss.C).rank, 6);
  for (const PbhResult& r : PbhTest(ss.A, ss.B, ss.C)) {
    EXPECT_TRUE(r.controllable) << r.eigenvalue;
    EXPECT_TRUE(r.observable) << r.eigenvalue;
  }
  EXPECT_EQ(MinimalRealization(ss).state_count(), 6);
  // A has an exactly zero eigenvalue (no roll damping): the condition number is infinite in exact
  // arithmetic and rounding noise above 1e15 here (docs/model.md, erratum 9).
  EXPECT_GT(ConditionNumber(ss.A), 1e15);
  const ModalAnalysis ma = AnalyzeModes(ss.A);
  EXPECT_EQ(ma.stability, Stability::MarginallyStable);
  EXPECT_EQ(ma.verdict, "marginally stable: 1 eigenvalue at 0 (|Re| <= 1e-09)");
  EXPECT_EQ(ma.modes.back().damping_ratio, 1.0);  // the rounding-noise zero follows the lambda = 0 convention
}

}  // namespace
}  // namespace rovbench
