// The identification methods of Sect. 3.6 on the book's own numbers (Tables 3.4-3.5, 3.7, 3.9-3.10,
// Figs. 3.9-3.10, 3.23, Eqs. 3.27-3.29) and on synthetic records with known parameters.
#include "rovbench/identification/methods.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

constexpr double kMass = 75.0;  // Table 3.11
constexpr double kDt = 0.01;    // the book's 100 Hz sampling (Sect. 3.6.4)

using test::ErrorOf;

using test::Contains;

VecX Range(double first, double step, int n) {
  VecX v(n);
  for (int i = 0; i < n; ++i) v(i) = first + step * i;
  return v;
}

// ---------------------------------------------------------------------------------------------
// Drag (Sect. 3.6.2)

TEST(DragFit, TableThreeFiveGivesTheBooksQuadraticYawDamping) {
  // Table 3.5: yaw moment 0.067, 0.248, 0.542 N m at 0.1, 0.2, 0.3 rad/s. Through the origin in r^2
  // (Fig. 3.10), N_rr = sum(x y) / sum(x^2) with x = r^2 = 0.05937 / 0.0098.
  const VecX r = (VecX(3) << 0.100, 0.200, 0.300).finished();
  const VecX N = (VecX(3) << 0.067, 0.248, 0.542).finished();
  const DragFit d = FitDragQuadratic(r, N);
  EXPECT_NEAR(d.quadratic, 0.05937 / 0.0098, 1e-12);
  EXPECT_NEAR(d.quadratic, 6.06, 0.005);  // docs/model.md: N_rr = 6.06
  EXPECT_EQ(d.linear, 0.0);
  // The figure's 6.0794 (and Table 3.4's 6.079) is the sum of its pressure and shear fits, fitted
  // to the unrounded CFD moments; the table's three-decimal moments give 6.058.
  EXPECT_NEAR(4.8045 + 1.2749, 6.0794, 1e-12);
  EXPECT_NEAR(d.quadratic, 6.0794, 0.025);
  // R^2 by its definitions, from the residuals of y = N_rr x computed here: centred
  // 1 - RSS / sum (y - mean y)^2, and uncentred (a trendline through 0) 1 - RSS / sum y^2.
  const VecX x = r.array().square();
  const double k = x.dot(N) / x.squaredNorm();
  const double rss = (N - k * x).squaredNorm();
  const double centred = 1.0 - rss / (N.array() - N.mean()).square().sum();
  const double uncentred = 1.0 - rss / N.squaredNorm();
  // Three points, a handful of operations: rounding, 1e-12.
  EXPECT_NEAR(d.r_squared, centred, 1e-12);
  EXPECT_NEAR(d.r_squared_origin, uncentred, 1e-12);
  EXPECT_NEAR(centred, 0.99927, 1e-5);         // the values quoted in docs/identification.md
  EXPECT_NEAR(uncentred, 0.99977, 1e-5);       // (Fig. 3.10 prints 0.9994, fitted to the unrounded CFD)
  EXPECT_GT(d.r_squared_origin, d.r_squared);  // sum y^2 > sum (y - mean)^2 for these y
  EXPECT_GT(d.quadratic_sd, 0.0);
  EXPECT_LT(d.quadratic_sd, 0.1);
}

struct BookDragCurve {
  const char* axis;
  double quadratic, linear;   // Fig. 3.9's trendlines
  double table_kq, table_kl;  // Table 3.4's rounded values
};
constexpr BookDragCurve kFig39[] = {{"surge", 105.29, 3.221, 105.3, 3.221},
                                    {"sway", 139.63, 3.2911, 139.6, 3.291},
                                    {"heave", 273.83, 5.6815, 273.8, 5.682}};

TEST(DragFit, FigureThreeNineCoefficientsAreRecoveredFromTheirCurves) {
  // The text gives Fig. 3.9's trendlines but not its CFD points: points on each curve over the
  // figure's speed range 0.1-1.2 m/s must give the coefficients back. Noise-free, two columns of
  // similar scale (cond ~ 30): rounding is ~1e-14, so 1e-9 relative is a safe and sharp bound.
  const VecX v = Range(0.1, 0.1, 12);
  for (const BookDragCurve& c : kFig39) {
    const VecX F = c.quadratic * v.array().square() + c.linear * v.array();
    const DragFit d = FitDragQuadraticLinear(v, F);
    EXPECT_NEAR(d.quadratic, c.quadratic, 1e-9 * c.quadratic) << c.axis;
    EXPECT_NEAR(d.linear, c.linear, 1e-9 * c.linear) << c.axis;
    EXPECT_NEAR(d.r_squared, 1.0, 1e-12) << c.axis;
    // Table 3.4 and Eqs. 3.10-3.11 are the same fits rounded.
    EXPECT_NEAR(d.quadratic, c.table_kq, 0.05) << c.axis;
    EXPECT_NEAR(d.linear, c.table_kl, 0.0005) << c.axis;
    EXPECT_NEAR(d.Force(0.5), F(4), 1e-9 * F(4)) << c.axis;
  }
}

TEST(DragFit, NoisyPointsKeepTheTrueCoefficientsWithinThreeStandardDeviations) {
  // Fig. 3.9's heave curve with 1 N of force noise on its 12 points: N - p = 10 degrees of
  // freedom, P(|t| > 3) = 1.3 %, so about 3 misses in 200 trials; at least 95 % must hold.
  std::mt19937_64 rng(39);
  std::normal_distribution<double> noise(0.0, 1.0);
  const VecX v = Range(0.1, 0.1, 12);
  int within_q = 0, within_l = 0;
  for (int trial = 0; trial < 200; ++trial) {
    VecX F = 273.83 * v.array().square() + 5.6815 * v.array();
    for (int i = 0; i < F.size(); ++i) F(i) += noise(rng);
    const DragFit d = FitDragQuadraticLinear(v, F);
    within_q += std::abs(d.quadratic - 273.83) <= 3.0 * d.quadratic_sd;
    within_l += std::abs(d.linear - 5.6815) <= 3.0 * d.linear_sd;
  }
  EXPECT_GE(within_q, 190);
  EXPECT_GE(within_l, 190);
}

TEST(DragFit, NegativeSpeedsGiveAnOddLaw) {
  const VecX v = (VecX(6) << -0.9, -0.5, -0.2, 0.1, 0.4, 0.8).finished();
  VecX F(6);
  for (int i = 0; i < 6; ++i) F(i) = 105.29 * std::abs(v(i)) * v(i) + 3.221 * v(i);
  const DragFit d = FitDragQuadraticLinear(v, F);
  EXPECT_NEAR(d.quadratic, 105.29, 1e-9 * 105.29);
  EXPECT_NEAR(d.Force(-0.3), -d.Force(0.3), 1e-12);
}

TEST(DragFit, BadInputIsAnInputErrorThatSaysWhat) {
  const VecX v = Range(0.1, 0.1, 5);
  EXPECT_TRUE(Contains(ErrorOf([&] { FitDragQuadraticLinear(v, VecX::Ones(4)); }),
                       "speed has 5 samples but force has 4"));
  EXPECT_TRUE(Contains(ErrorOf([&] { FitDragQuadraticLinear(v.head(2), VecX::Ones(2)); }), "at least 3"));
  VecX bad = v;
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Contains(ErrorOf([&] { FitDragQuadraticLinear(bad, v); }),
                       "speed has a non-finite entry (nan) at sample 3"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { FitDragQuadratic(v, bad); }), "force has a non-finite entry (nan) at sample 3"));
  // One speed magnitude cannot separate |v| v from v.
  const VecX same = VecX::Constant(4, 0.5);
  EXPECT_TRUE(Contains(ErrorOf([&] { FitDragQuadraticLinear(same, VecX::Ones(4)); }), "rank 1 < 2"));
  EXPECT_TRUE(Contains(ErrorOf([&] { FitDragQuadratic(VecX::Zero(3), VecX::Ones(3)); }), "rank 0 < 1"));
}

TEST(PercentError, ReproducesTheBooksErrorRows) {
  // Table 3.9 (heave): added mass 126.14 -> 136.40 is "8 %", linear damping 5.68 -> 4.0874 "28 %".
  EXPECT_NEAR(PercentError(126.14, 136.40), 8.134, 1e-3);
  EXPECT_NEAR(PercentError(5.6800, 4.0874), -28.039, 1e-3);
  // Table 3.10 (yaw): 5.263 -> 4.300 "18 %", 6.079 -> 5.481 "9.8 %".
  EXPECT_NEAR(PercentError(5.263, 4.300), -18.298, 1e-3);
  EXPECT_NEAR(PercentError(6.079, 5.481), -9.837, 1e-3);
  EXPECT_TRUE(Contains(ErrorOf([] { PercentError(0.0, 1.0); }), "non-zero"));
  EXPECT_TRUE(Contains(ErrorOf([] { PercentError(1.0, std::nan("")); }), "not finite"));
}

// ---------------------------------------------------------------------------------------------
// Added mass of simple shapes (Sect. 3.6.3)

TEST(AddedMass, SphereIsTwoThirdsPiRhoRCubed) {
  const Vec6 a = SphereAddedMass(1.0, 1.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a(i), 2.0 / 3.0 * std::numbers::pi, 1e-15);
  EXPECT_NEAR(a(0), 2.094, 5e-4);  // Table 3.7's theoretical value [m^3]
  for (int i = 3; i < 6; ++i) EXPECT_EQ(a(i), 0.0);
  EXPECT_NEAR(SphereAddedMass(0.5, 1025.0)(2), 2.0 / 3.0 * std::numbers::pi * 1025.0 * 0.125, 1e-12);
  // Table 3.7's error row is the 1024-panel result against 2.094: -0.5 %, -0.5 %, -0.1 %.
  EXPECT_NEAR(PercentError(2.094, 2.083), -0.5, 0.05);
  EXPECT_NEAR(PercentError(2.094, 2.091), -0.1, 0.05);
  EXPECT_TRUE(test::Near(EllipsoidAddedMass(1.0, 1.0, 1.0, 1.0), a, 1e-14));
}

TEST(AddedMass, ProlateSpheroidMatchesLambsTable) {
  // Lamb (1932) Art. 115 tabulates k1 = 0.059, k2 = 0.895, k' = 0.701 for a/b = 4.99 (hand
  // computed to three places). The closed forms give 0.0593, 0.8940, 0.6991 there (0.0591, 0.8943,
  // 0.6999 at a/b = 5); independent quadrature of alpha0, beta0 agrees with these, so the table's
  // third decimal of k2 and k' is off by 1-2 units. Bounds: 1e-3 on k1, 2e-3 on k2 and k'.
  const LambCoefficients k = ProlateSpheroidLamb(5.0, 1.0);
  EXPECT_NEAR(k.k1, 0.059, 1e-3);
  EXPECT_NEAR(k.k2, 0.895, 2e-3);
  EXPECT_NEAR(k.k_prime, 0.701, 2e-3);
  EXPECT_NEAR(k.eccentricity, std::sqrt(0.96), 1e-15);
  const LambCoefficients k2 = ProlateSpheroidLamb(2.0, 1.0);  // Lamb: 0.209, 0.702, 0.240
  EXPECT_NEAR(k2.k1, 0.209, 2e-3);
  EXPECT_NEAR(k2.k2, 0.702, 3e-3);
  EXPECT_NEAR(k2.k_prime, 0.240, 2e-3);
}

TEST(AddedMass, ProlateSpheroidClosedFormsAgreeWithTheGeneralEllipsoid) {
  // Two independent evaluations: the series / closed forms in e, and Carlson's R_D for the
  // ellipsoid's integrals. Both are accurate to a few ulps, hence 1e-12 relative.
  for (double ratio : {1.0, 1.0 + 1e-9, 1.0001, 1.2, 1.5, 1.99, 2.01, 3.0, 5.0, 10.0, 100.0, 1e4}) {
    const Vec6 p = ProlateSpheroidAddedMass(ratio * 0.3, 0.3, 1000.0);
    const Vec6 e = EllipsoidAddedMass(ratio * 0.3, 0.3, 0.3, 1000.0);
    EXPECT_TRUE(test::Near(p, e, 1e-12 * e.cwiseAbs().maxCoeff(), 1e-11)) << "a/b = " << ratio;
  }
  const LambCoefficients s = ProlateSpheroidLamb(1.0, 1.0);
  EXPECT_NEAR(s.k1, 0.5, 1e-15);
  EXPECT_NEAR(s.k2, 0.5, 1e-15);
  EXPECT_NEAR(s.k_prime, 0.0, 1e-15);
  const LambCoefficients slender = ProlateSpheroidLamb(1e4, 1.0);  // slender-body limit
  EXPECT_NEAR(slender.k1, 0.0, 1e-6);
  EXPECT_NEAR(slender.k2, 1.0, 1e-6);
  EXPECT_NEAR(slender.k_prime, 1.0, 1e-5);
}

TEST(AddedMass, OblateSpheroidMatchesLambsClosedForms) {
  // An oblate spheroid, a = b > c, e^2 = 1 - c^2 / a^2 (Lamb 1932, Art. 114): along the axis of
  // symmetry gamma0 = 2 / e^2 (1 - sqrt(1 - e^2) asin(e) / e), across it alpha0 = beta0 = 1 - gamma0 / 2;
  // A_ii = k m with k = x0 / (2 - x0). Closed forms in asin, independent of Carlson's R_D; for
  // e >= 0.3 they lose at most two digits to cancellation, hence 1e-13 relative to each entry.
  for (const double ratio : {0.95, 0.8, 0.5, 0.2, 0.05}) {
    const double a = 0.4, c = ratio * a, rho = 1025.0;
    const double e = std::sqrt(1.0 - ratio * ratio);
    const double gamma0 = 2.0 / (e * e) * (1.0 - std::sqrt(1.0 - e * e) * std::asin(e) / e);
    const double alpha0 = 1.0 - gamma0 / 2.0;
    const double m = 4.0 / 3.0 * std::numbers::pi * rho * a * a * c;
    const Vec6 added = EllipsoidAddedMass(a, a, c, rho);
    const double a11 = alpha0 / (2.0 - alpha0) * m, a33 = gamma0 / (2.0 - gamma0) * m;
    EXPECT_NEAR(added(0), a11, 1e-13 * a11) << "c/a = " << ratio;
    EXPECT_NEAR(added(1), a11, 1e-13 * a11) << "c/a = " << ratio;
    EXPECT_NEAR(added(2), a33, 1e-13 * a33) << "c/a = " << ratio;
  }
}

TEST(AddedMass, EllipsoidCoefficientsSumToTwo) {
  // alpha0 + beta0 + gamma0 = 2 for every ellipsoid: Carlson's identity
  // x R_D(y, z, x) + y R_D(z, x, y) + z R_D(x, y, z) = 3 / sqrt(x y z) on three separate R_D
  // evaluations. alpha0 = 2 A11 / (A11 + m) from A11 = alpha0 / (2 - alpha0) m; a few ulps each.
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> axis(0.05, 2.0);
  for (int k = 0; k < 200; ++k) {
    const double a = axis(rng), b = axis(rng), c = axis(rng);
    const double m = 4.0 / 3.0 * std::numbers::pi * a * b * c;
    const Vec6 added = EllipsoidAddedMass(a, b, c, 1.0);
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) sum += 2.0 * added(i) / (added(i) + m);
    EXPECT_NEAR(sum, 2.0, 1e-14) << a << " " << b << " " << c;
  }
}

TEST(AddedMass, EllipsoidLimitsAndSymmetry) {
  // A thin disk of radius R moving normal to itself: 8/3 rho R^3; turning about a diameter:
  // 16/45 rho R^5 (Lamb Art. 108). Semi-axis 1e-7 leaves an O(1e-7) error.
  const Vec6 disk = EllipsoidAddedMass(1e-7, 1.0, 1.0, 1.0);
  EXPECT_NEAR(disk(0), 8.0 / 3.0, 1e-6);
  EXPECT_NEAR(disk(4), 16.0 / 45.0, 1e-6);
  EXPECT_NEAR(disk(5), 16.0 / 45.0, 1e-6);
  EXPECT_NEAR(disk(3), 0.0, 1e-12);
  // Relabelling the axes permutes the entries.
  const Vec6 abc = EllipsoidAddedMass(3.0, 2.0, 1.0, 1.0);
  const Vec6 bca = EllipsoidAddedMass(2.0, 1.0, 3.0, 1.0);
  EXPECT_TRUE(test::Near(Eigen::Vector3d(bca(2), bca(0), bca(1)), Eigen::Vector3d(abc.head(3)), 0.0, 1e-13));
  EXPECT_TRUE(test::Near(Eigen::Vector3d(bca(5), bca(3), bca(4)), Eigen::Vector3d(abc.tail(3)), 0.0, 1e-12));
  for (int i = 0; i < 6; ++i) EXPECT_GT(abc(i), 0.0);
}

TEST(AddedMass, BadInputIsAnInputError) {
  EXPECT_TRUE(Contains(ErrorOf([] { SphereAddedMass(0.0, 1.0); }), "radius"));
  EXPECT_TRUE(Contains(ErrorOf([] { SphereAddedMass(1.0, -1.0); }), "density"));
  EXPECT_TRUE(Contains(ErrorOf([] { ProlateSpheroidLamb(1.0, 2.0); }), "oblate"));
  EXPECT_TRUE(Contains(ErrorOf([] { ProlateSpheroidLamb(1.0, std::nan("")); }), "semi-axis b"));
  EXPECT_TRUE(Contains(ErrorOf([] { EllipsoidAddedMass(1.0, 1.0, 0.0, 1.0); }), "semi-axis c"));
}

// ---------------------------------------------------------------------------------------------
// Heave (Sect. 3.6.4.1)

// A heave record of the model (m + A33) w_dot + D_L w + D_Q |w| w = Z at 100 Hz: thrust steps of
// 20, -10, 5 and 15 N (the book's test used ~10 N per vertical thruster), 40 s. w_dot is the
// model's exact rate at each sample, so the regression holds to rounding.
struct HeaveRecord {
  VecX Z, w, w_dot;
};
HeaveRecord MakeHeaveRecord(double added_mass, double linear, double quadratic) {
  const int n = 4000;
  HeaveRecord r;
  r.Z.resize(n);
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    r.Z(k) = t < 10 ? 20.0 : (t < 20 ? -10.0 : (t < 30 ? 5.0 : 15.0));
  }
  HeaveEstimate truth;
  truth.alpha = 1.0 / (kMass + added_mass);
  truth.beta = linear * truth.alpha;
  truth.gamma = quadratic * truth.alpha;
  r.w = SimulateHeave(truth, r.Z, kDt);
  r.w_dot =
      truth.alpha * r.Z.array() - truth.beta * r.w.array() - truth.gamma * r.w.array().abs() * r.w.array();
  return r;
}

TEST(Heave, BatchRecoversTableThreeNinesExperimentalValues) {
  // Table 3.9's experiment: added mass 136.40 kg, linear damping 4.0874 N s/m. Noise-free: 1e-9
  // relative (cond of the scaled regressors ~10, rounding ~1e-14; the 1/alpha - m step loses
  // a factor m / A33 ~ 0.5 at most).
  const HeaveRecord r = MakeHeaveRecord(136.40, 4.0874, 0.0);
  const HeaveEstimate e = IdentifyHeaveBatch(r.w, r.w_dot, r.Z);
  EXPECT_NEAR(e.added_mass, 136.40, 1e-9 * 136.40);
  EXPECT_NEAR(e.linear_damping, 4.0874, 1e-9 * 4.0874);
  EXPECT_NEAR(e.alpha, 1.0 / 211.40, 1e-9 / 211.40);
  EXPECT_NEAR(e.beta, 4.0874 / 211.40, 1e-9 * 4.0874 / 211.40);
  EXPECT_TRUE(std::isnan(e.quadratic_damping));
  EXPECT_EQ(e.fit.rows, 4000);
  // Against the CFD/panel values (126.14 kg, 5.68 N s/m) the book's errors: 8 % and 28 %.
  EXPECT_NEAR(std::abs(PercentError(126.14, e.added_mass)), 8.0, 0.5);
  EXPECT_NEAR(std::abs(PercentError(5.68, e.linear_damping)), 28.0, 0.5);
}

TEST(Heave, QuadraticTermIsRecoveredAndItsOmissionBiasesTheLinearDamping) {
  // The benchmark vehicle's heave: A33 = 126.144, D_L = 5.682, D_Q = 273.8 (Table 3.11).
  const HeaveRecord r = MakeHeaveRecord(126.144, 5.682, 273.8);
  HeaveOptions q;
  q.quadratic = true;
  const HeaveEstimate e = IdentifyHeaveBatch(r.w, r.w_dot, r.Z, q);
  EXPECT_NEAR(e.added_mass, 126.144, 1e-9 * 126.144);
  EXPECT_NEAR(e.linear_damping, 5.682, 1e-8 * 5.682);
  EXPECT_NEAR(e.quadratic_damping, 273.8, 1e-9 * 273.8);
  // The book's two-parameter model on the same record absorbs the quadratic drag into the linear
  // term (measured 63 N s/m, eleven times 5.682): the linear damping a two-parameter fit reports
  // depends on the speeds in the record, so Table 3.9's 4.09 and 5.68 describe different things.
  const HeaveEstimate lin = IdentifyHeaveBatch(r.w, r.w_dot, r.Z);
  EXPECT_GT(lin.linear_damping, 5.0 * 5.682);
}

TEST(Heave, RlsAgreesWithTheBatchEstimate) {
  const HeaveRecord r = MakeHeaveRecord(136.40, 4.0874, 0.0);
  const HeaveEstimate batch = IdentifyHeaveBatch(r.w, r.w_dot, r.Z);
  // The book's settings: theta0 = 0, P0 = 100 I, lambda = 1. The prior's pull is 0.01 against
  // sum w^2 ~ 1300 in H'H: ~1e-5 relative on beta (measured 1e-5), so 1e-4 here; exactly (1e-9) it
  // is the regularised batch solution.
  RlsOptions book;
  book.keep_history = true;
  const HeaveEstimate rls = IdentifyHeaveRls(r.w, r.w_dot, r.Z, {}, book);
  EXPECT_NEAR(rls.added_mass, batch.added_mass, 1e-4 * batch.added_mass);
  EXPECT_NEAR(rls.linear_damping, batch.linear_damping, 1e-4 * batch.linear_damping);
  MatX H;
  VecX y;
  BuildHeaveRegression(r.w, r.w_dot, r.Z, false, &H, &y);
  const VecX exact =
      ExponentiallyWeightedLeastSquares(H, y, 1.0, VecX::Zero(2), 100.0 * MatX::Identity(2, 2));
  EXPECT_TRUE(test::Near(rls.theta, exact, 0.0, 1e-9));
  EXPECT_EQ(rls.theta_history.size(), 4000u);
  EXPECT_EQ(rls.error_history.size(), 4000u);
  EXPECT_EQ(rls.covariance.size(), 0);
  EXPECT_TRUE(std::isnan(rls.added_mass_sd));
  // With forgetting, on noise-free data the end of the record gives the same model: lambda = 0.95
  // and the book's 0.001 (which keeps ~1 sample of memory) both recover it to 1e-6.
  for (double lambda : {0.95, 0.001}) {
    RlsOptions o;
    o.lambda = lambda;
    const HeaveEstimate f = IdentifyHeaveRls(r.w, r.w_dot, r.Z, {}, o);
    EXPECT_NEAR(f.added_mass, 136.40, 1e-6 * 136.40) << "lambda " << lambda;
    EXPECT_NEAR(f.linear_damping, 4.0874, 1e-6 * 4.0874) << "lambda " << lambda;
  }
}

TEST(Heave, OutputNoiseKeepsTheTrueValuesWithinThreeStandardDeviations) {
  // IMU noise of 0.002 m/s^2 on w_dot (the output), w and Z exact: the classical assumptions hold
  // and the delta-method standard deviations are accurate (the relative uncertainty of alpha is
  // ~1e-3, so the first-order propagation through 1/alpha is exact to ~1e-3).
  const HeaveRecord r = MakeHeaveRecord(136.40, 4.0874, 0.0);
  std::mt19937_64 rng(309);
  std::normal_distribution<double> noise(0.0, 0.002);
  int within_m = 0, within_d = 0;
  for (int trial = 0; trial < 200; ++trial) {
    VecX wd = r.w_dot;
    for (int i = 0; i < wd.size(); ++i) wd(i) += noise(rng);
    const HeaveEstimate e = IdentifyHeaveBatch(r.w, wd, r.Z);
    within_m += std::abs(e.added_mass - 136.40) <= 3.0 * e.added_mass_sd;
    within_d += std::abs(e.linear_damping - 4.0874) <= 3.0 * e.linear_damping_sd;
  }
  EXPECT_GE(within_m, 190);
  EXPECT_GE(within_d, 190);
}

TEST(Heave, RegressorNoiseBiasesTheDampingAsErrorsInVariablesPredicts) {
  // DVL noise of 0.1 m/s on w, which is also a regressor (-w). Least squares then converges to
  // (S + N diag(0, s^2))^-1 S theta (S = H'H of the clean regressors): beta shrinks toward zero by
  // about s^2 / mean(w^2) = 0.01 / 0.33 = 3 %. Measured over 100 trials: D_L 3.937 against 4.087
  // (-3.7 %, the prediction 3.9375), A33 137.17 against 136.40; the 3-sigma intervals, which assume
  // exact regressors, then almost never hold.
  const HeaveRecord r = MakeHeaveRecord(136.40, 4.0874, 0.0);
  const double s = 0.1;
  std::mt19937_64 rng(310);
  std::normal_distribution<double> g(0.0, 1.0);
  const int trials = 100;
  double sum = 0.0, sum2 = 0.0;
  int within = 0;
  for (int trial = 0; trial < trials; ++trial) {
    VecX w = r.w, wd = r.w_dot;
    for (int i = 0; i < w.size(); ++i) {
      w(i) += s * g(rng);
      wd(i) += 0.002 * g(rng);
    }
    const HeaveEstimate e = IdentifyHeaveBatch(w, wd, r.Z);
    sum += e.linear_damping;
    sum2 += e.linear_damping * e.linear_damping;
    within += std::abs(e.linear_damping - 4.0874) <= 3.0 * e.linear_damping_sd;
  }
  const double mean = sum / trials;
  const double se = std::sqrt((sum2 / trials - mean * mean) / trials);
  MatX H;
  VecX y;
  BuildHeaveRegression(r.w, r.w_dot, r.Z, false, &H, &y);
  const MatX S = H.transpose() * H;
  MatX Sn = S;
  Sn(1, 1) += static_cast<double>(H.rows()) * s * s;
  const VecX limit = Sn.llt().solve(S * Eigen::Vector2d(1.0 / 211.40, 4.0874 / 211.40));
  const double predicted = limit(1) / limit(0);
  EXPECT_NEAR(mean, predicted, 4.0 * se);
  EXPECT_LT(mean, 4.0874 - 20.0 * se);  // a bias, not scatter
  EXPECT_NEAR(PercentError(4.0874, mean), -3.7, 0.3);
  EXPECT_LT(within, 50);
}

TEST(Heave, SimulationAndDifferentiation) {
  // Constant thrust from rest: w(t) = alpha Z / beta (1 - exp(-beta t)). RK4 at beta dt = 2e-4
  // is exact to ~1e-16 per step.
  HeaveEstimate m;
  m.alpha = 1.0 / 211.40;
  m.beta = 4.0874 / 211.40;
  const VecX Z = VecX::Constant(2000, 20.0);
  const VecX w = SimulateHeave(m, Z, kDt);
  for (int k : {0, 1, 500, 1999}) {
    const double exact = m.alpha * 20.0 / m.beta * (1.0 - std::exp(-m.beta * k * kDt));
    EXPECT_NEAR(w(k), exact, 1e-12) << "sample " << k;
  }
  // Second-order differences are exact on a quadratic.
  const VecX t = Range(0.0, kDt, 50);
  const VecX x = 3.0 * t.array().square() - 2.0 * t.array() + 1.0;
  EXPECT_TRUE(test::Near(Differentiate(x, kDt), VecX(6.0 * t.array() - 2.0), 1e-9));
  EXPECT_TRUE(Contains(ErrorOf([] { Differentiate(VecX::Ones(2), 0.01); }), "at least 3"));
  EXPECT_TRUE(Contains(ErrorOf([] { Differentiate(VecX::Ones(5), 0.0); }), "sample period"));
}

TEST(Heave, BadInputIsAnErrorThatSaysWhat) {
  const VecX ones = VecX::Ones(10);
  EXPECT_TRUE(Contains(ErrorOf([&] { IdentifyHeaveBatch(ones, VecX::Ones(9), ones); }),
                       "w has 10 samples but w_dot has 9"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { IdentifyHeaveBatch(ones, ones, VecX::Ones(11)); }), "the thrust Z has 11"));
  VecX bad = ones;
  bad(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Contains(ErrorOf([&] { IdentifyHeaveBatch(ones, ones, bad); }),
                       "the thrust Z has a non-finite entry (nan) at sample 2"));
  EXPECT_TRUE(Contains(ErrorOf([&] { IdentifyHeaveBatch(bad, ones, ones); }),
                       "w has a non-finite entry (nan) at sample 2"));
  // Constant thrust and constant speed: Z and -w are proportional, rank 1.
  EXPECT_TRUE(
      Contains(ErrorOf([&] { IdentifyHeaveBatch(0.1 * ones, VecX::Zero(10), 10.0 * ones); }), "rank 1 < 2"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { IdentifyHeaveBatch(0.1 * ones, VecX::Zero(10), 10.0 * ones); }), "[Z, -w]"));
  HeaveOptions no_mass;
  no_mass.mass = 0.0;
  const HeaveRecord r = MakeHeaveRecord(136.40, 4.0874, 0.0);
  EXPECT_TRUE(Contains(ErrorOf([&] { IdentifyHeaveBatch(r.w, r.w_dot, r.Z, no_mass); }), "the mass m = 0"));
  for (double lambda : {0.0, 1.5}) {
    RlsOptions o;
    o.lambda = lambda;
    EXPECT_TRUE(Contains(ErrorOf([&] { IdentifyHeaveRls(r.w, r.w_dot, r.Z, {}, o); }), "must lie in (0, 1]"))
        << lambda;
  }
  // A negative thrust sign makes alpha negative: no positive inertia.
  EXPECT_THROW(IdentifyHeaveBatch(r.w, r.w_dot, VecX(-r.Z)), RunError);
  EXPECT_TRUE(Contains(ErrorOf([] { HeaveFromTheta(VecX::Ones(4), 75.0); }), "4 entries"));
}

// ---------------------------------------------------------------------------------------------
// Yaw (Sect. 3.6.4.2)

TEST(Yaw, SineTestArithmeticGivesTheBooksInertia) {
  // Eq. 3.28: (35.17 - 31.52) / 0.85 = 3.65 / 0.85 = 4.294, "4.3 kg m^2".
  EXPECT_NEAR(YawInertiaFromSineTest(35.17, 31.52, 0.85), 3.65 / 0.85, 1e-12);
  EXPECT_NEAR(YawInertiaFromSineTest(35.17, 31.52, 0.85), 4.3, 0.01);
  EXPECT_TRUE(Contains(ErrorOf([] { YawInertiaFromSineTest(35.17, 31.52, 0.0); }), "peak yaw acceleration"));
  EXPECT_TRUE(Contains(ErrorOf([] { YawInertiaFromSineTest(std::nan(""), 31.52, 0.85); }), "finite"));
}

TEST(Yaw, TheHeadingModelIsEquationThreeTwentyNine) {
  const HeadingModel h;
  EXPECT_EQ(h.inertia, 4.3);
  EXPECT_EQ(h.quadratic, 5.4815);
  EXPECT_EQ(h.linear, 4.6114);
  EXPECT_NEAR(h.Moment(0.2, 0.1), 4.3 * 0.1 + 5.4815 * 0.04 + 4.6114 * 0.2, 1e-14);
  EXPECT_NEAR(h.Moment(-0.2, 0.0), -h.Moment(0.2, 0.0), 1e-14);
  EXPECT_NEAR(h.Acceleration(0.2, h.Moment(0.2, 0.1)), 0.1, 1e-14);
  for (double r : {-0.45, -0.1, 0.0, 1e-9, 0.2, 0.435}) EXPECT_NEAR(h.SteadyRate(h.Moment(r, 0.0)), r, 1e-14);
  // The book's 2.7 V steady test: 0.435 rad/s. Its own fit (Fig. 3.23) puts that at 3.04 N m, a
  // tenth of the 31.52 N m the text quotes for it (docs/identification.md, "Ambiguities").
  EXPECT_NEAR(h.Moment(0.435, 0.0), 3.043, 1e-3);
  HeadingModel none;
  none.quadratic = none.linear = 0.0;
  EXPECT_TRUE(Contains(ErrorOf([&] { none.SteadyRate(1.0); }), "damping"));
}

TEST(Yaw, SteadyStateFitRecoversFigureThreeTwentyThree) {
  // Fig. 3.23's trendline 5.4815 r^2 + 4.6114 r; steady rates over the figure's 0.05-0.45 rad/s.
  const VecX r = Range(0.05, 0.05, 9);
  const VecX N = 5.4815 * r.array().square() + 4.6114 * r.array();
  const DragFit d = FitYawSteadyState(r, N);
  EXPECT_NEAR(d.quadratic, 5.4815, 1e-9 * 5.4815);
  EXPECT_NEAR(d.linear, 4.6114, 1e-9 * 4.6114);
}

// A sine-moment record of the book's heading model (Eq. 3.29): N = A sin(omega t), RK4 at 100 Hz,
// r_dot from the model at each sample.
struct YawRecord {
  VecX r, r_dot, N;
};
YawRecord MakeSineRecord(double amplitude, double omega, double duration) {
  const HeadingModel h;
  const int n = static_cast<int>(duration / kDt);
  YawRecord y;
  y.r.resize(n);
  y.r_dot.resize(n);
  y.N.resize(n);
  double r = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    auto f = [&](double tt, double rr) { return h.Acceleration(rr, amplitude * std::sin(omega * tt)); };
    y.r(k) = r;
    y.N(k) = amplitude * std::sin(omega * t);
    y.r_dot(k) = f(t, r);
    const double k1 = f(t, r), k2 = f(t + kDt / 2, r + kDt / 2 * k1), k3 = f(t + kDt / 2, r + kDt / 2 * k2),
                 k4 = f(t + kDt, r + kDt * k3);
    r += kDt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return y;
}

TEST(Yaw, TheFullRegressionRecoversTheModelWhereTheSineShortcutFallsShort) {
  // 3.517 N m at 1 rad/s, 60 s. The regression of Eq. 3.24 on all samples is exact (1e-9).
  const YawRecord y = MakeSineRecord(3.517, 1.0, 60.0);
  const YawFit fit = FitYawModel(y.r, y.r_dot, y.N);
  EXPECT_NEAR(fit.model.inertia, 4.3, 1e-9 * 4.3);
  EXPECT_NEAR(fit.model.quadratic, 5.4815, 1e-9 * 5.4815);
  EXPECT_NEAR(fit.model.linear, 4.6114, 1e-9 * 4.6114);
  // Eqs. 3.27-3.28 on the same record (after the transient): the sine amplitude less the steady
  // moment at the peak rate, over the peak acceleration. The inertial moment peaks when the drag
  // is zero, a quarter period from the peak rate, so the difference of peaks is not I r_dot_max:
  // measured 0.94 kg m^2 here against the true 4.3.
  const int from = static_cast<int>(40.0 / kDt);
  const double r_peak = y.r.tail(y.r.size() - from).cwiseAbs().maxCoeff();
  const double a_peak = y.r_dot.tail(y.r.size() - from).cwiseAbs().maxCoeff();
  const double shortcut = YawInertiaFromSineTest(3.517, HeadingModel{}.Moment(r_peak, 0.0), a_peak);
  EXPECT_LT(shortcut, 0.5 * 4.3);
  EXPECT_GT(shortcut, 0.0);
  EXPECT_TRUE(Contains(ErrorOf([&] { FitYawModel(y.r, y.r_dot, y.N.head(10)); }), "the moment N has 10"));
}

}  // namespace
}  // namespace rovbench
