// The identification methods of the book's Sect. 3.6 as pure functions on sampled arrays
// (docs/identification.md). SI units throughout; every array of one call has one entry per sample.
//
// Signs: the project stores added mass and damping as positive magnitudes, as the vehicle's M_A,
// D_L and D_Q do (docs/model.md, derivative signs): added_mass = -Z_wdot, linear_damping = -Z_w in SNAME
// notation. The book's Eq. 3.14 prints (m + Z_wdot); with its sign convention that is m - Z_wdot,
// body mass plus added mass (docs/model.md, erratum 7), and that is what is implemented.
//
//   Sect. 3.6.2   FitDragQuadraticLinear, FitDragQuadratic       (Figs. 3.9-3.10, Tables 3.4-3.5)
//   Sect. 3.6.3   SphereAddedMass, ProlateSpheroidLamb, ...      (Table 3.7's check of the panel code)
//   Sect. 3.6.4.1 IdentifyHeaveBatch, IdentifyHeaveRls           (Eqs. 3.14-3.23, Table 3.9)
//   Sect. 3.6.4.2 FitYawSteadyState, YawInertiaFromSineTest,     (Eqs. 3.24-3.29, Table 3.10)
//                 HeadingModel, FitYawModel
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "rovbench/identification/least_squares.h"
#include "rovbench/model/types.h"

namespace rovbench {

/// 100 (value - reference) / reference [%], signed: the "Error" rows of Tables 3.7, 3.9 and 3.10
/// (the reference is the simulation or theoretical value; Tables 3.9 and 3.10 print magnitudes).
/// InputError for a zero or non-finite reference or a non-finite value.
double PercentError(double reference, double value);

// ---------------------------------------------------------------------------------------------
// Drag from CFD tables (Sect. 3.6.2)

/// A drag law F = quadratic |v| v + linear v through the origin. For a translation v is in m/s, F in
/// N, quadratic in N s^2/m^2, linear in N s/m; for a rotation r in rad/s, a moment in N m,
/// N m s^2/rad^2 and N m s/rad. |v| v equals the book's v^2 for the non-negative speeds it tabulates
/// and keeps the law odd (a drag opposes the motion) for negative ones.
struct DragFit {
  double quadratic = 0.0;         ///< K_Q (Table 3.4), the diagonal of D_Q
  double linear = 0.0;            ///< K_L (Table 3.4), the diagonal of D_L; 0 for FitDragQuadratic
  double quadratic_sd = 0.0;      ///< standard deviations from the least-squares covariance
  double linear_sd = 0.0;         ///< (0 for FitDragQuadratic, whose linear term is fixed)
  double r_squared = 0.0;         ///< centred R^2
  double r_squared_origin = 0.0;  ///< uncentred R^2 (what a spreadsheet trendline through 0 prints)
  LeastSquaresFit fit;            ///< theta = [quadratic, linear] or [quadratic]

  /// The fitted drag at speed v.
  double Force(double v) const { return quadratic * std::abs(v) * v + linear * v; }
};

/// F = a |v| v + b v by least squares through the origin: the second-order polynomial fits of
/// Fig. 3.9 (surge 105.29 v^2 + 3.221 v, sway 139.63 v^2 + 3.2911 v, heave 273.83 v^2 + 5.6815 v),
/// giving Table 3.4 and Eqs. 3.10-3.11. InputError for mismatched sizes, fewer than 3 points,
/// non-finite data, or speeds that do not separate the two terms (e.g. a single speed magnitude).
DragFit FitDragQuadraticLinear(const VecX& speed, const VecX& force);

/// F = a |v| v through the origin: the yaw fit of Fig. 3.10 (the moment against r^2; "the linear
/// damping in yaw direction is ignored"). On Table 3.5's three points this gives N_rr = 6.06; the
/// figure prints 6.0794, the sum of its separate pressure (4.8045) and shear (1.2749) fits.
/// InputError for mismatched sizes, fewer than 2 points, non-finite data, all speeds zero.
DragFit FitDragQuadratic(const VecX& speed, const VecX& force);

// ---------------------------------------------------------------------------------------------
// Added mass of simple shapes (Sect. 3.6.3): the book checks its panel code (WAMIT) against a sphere.
// Results are the diagonal of M_A as positive magnitudes [A11 A22 A33 A44 A55 A66]: kg and kg m^2
// for a density rho in kg/m^3; with rho = 1 the translational entries are in m^3, as in Table 3.7.
// Ideal (potential) flow, deep and unbounded fluid (Table 3.8's depth study converges to this).

/// A sphere of radius r [m]: 2/3 pi rho r^3 in surge, sway and heave (half the displaced mass),
/// zero in rotation (no potential flow is set up by a sphere turning about its centre).
/// 2.094 for r = 1 m and rho = 1 (Table 3.7). InputError for r <= 0 or rho <= 0.
Vec6 SphereAddedMass(double radius, double rho);

/// Lamb's inertia coefficients of a prolate spheroid with semi-axes a (along body x, the axis of
/// symmetry) >= b = c [m]: the added mass is k1 m in surge, k2 m in sway and heave, k' I_y in pitch and
/// yaw, with m = 4/3 pi rho a b^2 the displaced mass and I_y = m (a^2 + b^2) / 5. Closed forms of
/// Lamb (Hydrodynamics, 1932, Arts. 114-115), as given by Imlay (1961, DTMB Report 1528) and Fossen's
/// handbook (the prolate-spheroid added mass of its underwater-vehicle chapter):
///   e = sqrt(1 - (b/a)^2),  alpha0 = 2 (1 - e^2) / e^3 (atanh(e) - e),
///   beta0 = 1 / e^2 - (1 - e^2) / e^3 atanh(e),
///   k1 = alpha0 / (2 - alpha0),  k2 = beta0 / (2 - beta0),
///   k' = e^4 (beta0 - alpha0) / ((2 - e^2) (2 e^2 - (2 - e^2)(beta0 - alpha0))).
/// Evaluated through series in e where the closed forms cancel (e < 0.5), so a -> b gives the
/// sphere (k1 = k2 = 1/2, k' = 0) to rounding. a/b = 5: k1 = 0.059, k2 = 0.895, k' = 0.701.
/// InputError for b <= 0 or a < b (an oblate spheroid: use EllipsoidAddedMass).
struct LambCoefficients {
  double k1 = 0.0;       ///< axial (surge)
  double k2 = 0.0;       ///< transverse (sway, heave)
  double k_prime = 0.0;  ///< rotation about a transverse axis (pitch, yaw)
  double eccentricity = 0.0;
};
LambCoefficients ProlateSpheroidLamb(double a, double b);

/// The prolate spheroid's M_A diagonal from ProlateSpheroidLamb; roll (about the axis of symmetry)
/// is zero in potential flow.
Vec6 ProlateSpheroidAddedMass(double a, double b, double rho);

/// A general ellipsoid with semi-axes a, b, c [m] along body x, y, z (Lamb 1932, Arts. 114-115):
///   alpha0 = a b c int_0^inf dl / ((a^2 + l) D(l)),  D = sqrt((a^2 + l)(b^2 + l)(c^2 + l)),
///   (beta0, gamma0 likewise with b, c), evaluated as 2/3 a b c R_D(b^2, c^2, a^2) with Carlson's
///   symmetric elliptic integral (alpha0 + beta0 + gamma0 = 2);
///   A11 = alpha0 / (2 - alpha0) m,  m = 4/3 pi rho a b c (A22, A33 likewise),
///   A44 = m / 5 (b^2 - c^2)^2 (gamma0 - beta0) / (2 (b^2 - c^2) + (b^2 + c^2)(beta0 - gamma0))
///   (A55, A66 by the cyclic permutation a -> b -> c). Equals SphereAddedMass and
/// ProlateSpheroidAddedMass in those cases. InputError for a non-positive semi-axis or rho.
Vec6 EllipsoidAddedMass(double a, double b, double c, double rho);

// ---------------------------------------------------------------------------------------------
// Heave step test (Sect. 3.6.4.1)
//
// Model (Eq. 3.14 with the sign of docs/model.md erratum 7, neutral buoyancy, heave only, no Coriolis):
//   (m + A33) w_dot + D_L33 w [+ D_Q33 |w| w] = Z
// Regression (Eqs. 3.15-3.18): w_dot = alpha Z - beta w [- gamma |w| w], i.e. y = w_dot and the row
// h' = [Z, -w (, -|w| w)], theta = [alpha, beta (, gamma)], with (Eq. 3.17)
//   alpha = 1 / (m + A33) [1/kg],  beta = D_L33 / (m + A33) [1/s],  gamma = D_Q33 / (m + A33) [1/m],
// hence A33 = 1/alpha - m, D_L33 = beta/alpha, D_Q33 = gamma/alpha. The book's printed beta has
// a minus sign that, with its regressor -w, would make the damping negative; the form above is the
// one that agrees with Eq. 3.15. w is the body heave velocity [m/s] (DVL), w_dot its rate [m/s^2]
// (IMU, or Differentiate(w, dt)), Z the total heave thrust [N] (T3 + T4 in the book's test).

struct HeaveOptions {
  double mass = 75.0;      ///< rigid-body mass m [kg] (Table 3.11)
  bool quadratic = false;  ///< also estimate D_Q33 (the book's experiment does not: Table 3.9's "-")
};

struct HeaveEstimate {
  VecX theta;       ///< [alpha, beta] or [alpha, beta, gamma]
  MatX covariance;  ///< of theta (batch); empty for RLS
  double alpha = 0.0, beta = 0.0;
  double gamma = std::numeric_limits<double>::quiet_NaN();              ///< NaN unless quadratic
  double added_mass = 0.0;                                              ///< A33 = -Z_wdot [kg]
  double linear_damping = 0.0;                                          ///< D_L33 = -Z_w [N s/m]
  double quadratic_damping = std::numeric_limits<double>::quiet_NaN();  ///< D_Q33 [N s^2/m^2]
  /// First-order (delta-method) standard deviations from the covariance; NaN without one.
  double added_mass_sd = std::numeric_limits<double>::quiet_NaN();
  double linear_damping_sd = std::numeric_limits<double>::quiet_NaN();
  double quadratic_damping_sd = std::numeric_limits<double>::quiet_NaN();
  LeastSquaresFit fit;                ///< the batch fit (empty for RLS)
  std::vector<VecX> theta_history;    ///< RLS with keep_history: theta(t) after each sample
  std::vector<double> error_history;  ///< RLS with keep_history: eps(t) of Eq. 3.21
};

/// The rows of Eq. 3.18: H = [Z_i, -w_i (, -|w_i| w_i)] (N x 2 or 3) and y = w_dot.
/// InputError for mismatched sizes, an empty record or a non-finite sample (named).
void BuildHeaveRegression(const VecX& w, const VecX& w_dot, const VecX& thrust, bool quadratic, MatX* H,
                          VecX* y);

/// The physical parameters from theta = [alpha, beta (, gamma)] and the body mass [kg]; covariance
/// (optional, of theta) gives the standard deviations. RunError for alpha <= 0 (no positive inertia:
/// the data do not describe this model). A negative added mass (1/alpha < m) is returned as it is.
HeaveEstimate HeaveFromTheta(const VecX& theta, double mass, const MatX& covariance = MatX());

/// Batch least squares, Eq. 3.19. InputError as BuildHeaveRegression and LeastSquares (a constant
/// thrust with w proportional to it is rank deficient), and for mass <= 0.
HeaveEstimate IdentifyHeaveBatch(const VecX& w, const VecX& w_dot, const VecX& thrust,
                                 const HeaveOptions& options = {});

/// Recursive least squares, Eqs. 3.20-3.23, over the samples in order (the book: theta0 = 0,
/// P0 = 100 I, lambda = 1 and 0.001, Fig. 3.21); the estimate after the last sample. With
/// lambda < 1 that estimate describes the end of the record only.
HeaveEstimate IdentifyHeaveRls(const VecX& w, const VecX& w_dot, const VecX& thrust,
                               const HeaveOptions& options = {}, const RlsOptions& rls = {});

/// Free-run response of the identified model, w_dot = alpha Z - beta w - gamma |w| w (gamma = 0 if
/// not estimated), from w(0) = w0 [m/s] with the thrust held over each sample period dt [s]
/// (classical RK4): the comparison of Fig. 3.21. Returns w at the N sample instants.
/// InputError for dt <= 0 or non-finite input.
VecX SimulateHeave(const HeaveEstimate& model, const VecX& thrust, double dt, double w0 = 0.0);

/// dx/dt of a uniformly sampled signal (period dt [s], at least 3 samples): central differences
/// inside, second-order one-sided differences at the ends. Differencing multiplies white noise of
/// standard deviation s by about s / (sqrt(2) dt): prefer a measured acceleration when there is one.
VecX Differentiate(const VecX& x, double dt);

// ---------------------------------------------------------------------------------------------
// Yaw (Sect. 3.6.4.2)

/// The heading model of Eqs. 3.24-3.25 and 3.29: inertia r_dot + quadratic |r| r + linear r = N,
/// psi_dot = r. The defaults are the book's identified Eq. 3.29. The book calls N_rdot "the added
/// inertia (= I_r + N_rdot)", i.e. the total of body and added inertia about z, and its sine test
/// measures that total; Table 3.10 nevertheless compares 4.3 with the added inertia alone (5.263).
struct HeadingModel {
  double inertia = 4.3;       ///< N_rdot [kg m^2]
  double quadratic = 5.4815;  ///< N_|r|r [N m s^2/rad^2]
  double linear = 4.6114;     ///< N_r [N m s/rad]

  /// The moment N [N m] that gives yaw rate r [rad/s] and yaw acceleration r_dot [rad/s^2].
  double Moment(double r, double r_dot) const {
    return inertia * r_dot + quadratic * std::abs(r) * r + linear * r;
  }
  /// r_dot [rad/s^2] under the moment N [N m] at yaw rate r [rad/s].
  double Acceleration(double r, double moment) const {
    return (moment - quadratic * std::abs(r) * r - linear * r) / inertia;
  }
  /// The steady yaw rate [rad/s] that the constant moment N [N m] holds (Eq. 3.26 solved for r).
  double SteadyRate(double moment) const;
};

/// The yaw rate r [rad/s] of the heading model from r(0) = r0 under the moments N [N m] (n samples,
/// period dt [s], N linear between samples), by RK4 at dt (sim/integrator.h). InputError for a
/// non-positive dt or non-finite input.
VecX SimulateHeading(const HeadingModel& model, double r0, const VecX& moment, double dt);

/// Eq. 3.26 from steady (r, N) pairs [rad/s, N m] (Figs. 3.22-3.23; the book: N_|r|r = 5.4815,
/// N_r = 4.6114, R^2 = 0.9755): FitDragQuadraticLinear on the pairs.
DragFit FitYawSteadyState(const VecX& rate, const VecX& moment);

/// Eqs. 3.27-3.28: the moment amplitude of the sine test that reaches a peak rate, less the steady
/// moment that holds the same rate, divided by the peak yaw acceleration of the sine test:
///   N_rdot = (sine_moment - steady_moment) / peak_acceleration   [N m / (rad/s^2) = kg m^2],
/// the book's (35.17 - 31.52) / 0.85 = 3.65 / 0.85 = 4.3. This adds the inertial and the drag moment
/// as if they peaked together; in a sinusoid they are a quarter period apart, so the shortcut
/// underestimates the inertia (docs/identification.md). InputError for peak_acceleration <= 0 or a
/// non-finite argument.
double YawInertiaFromSineTest(double sine_moment, double steady_moment, double peak_acceleration);

/// All three coefficients of Eq. 3.24 from one record by batch least squares:
/// N = N_rdot r_dot + N_|r|r |r| r + N_r r, rows [r_dot, |r| r, r] (rate [rad/s], its rate
/// [rad/s^2], moment [N m]). The regression the sine test approximates. InputError as LeastSquares.
struct YawFit {
  HeadingModel model;
  LeastSquaresFit fit;  ///< theta = [inertia, quadratic, linear]
};
YawFit FitYawModel(const VecX& rate, const VecX& rate_dot, const VecX& moment);

}  // namespace rovbench
