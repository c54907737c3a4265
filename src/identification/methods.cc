#include "rovbench/identification/methods.h"

#include <fmt/format.h>
#include <boost/math/special_functions/ellint_rd.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "rovbench/common/errors.h"
#include "rovbench/sim/integrator.h"

namespace rovbench {

namespace {

// The identification models are scalar ODEs.
using Scalar = std::array<double, 1>;

}  // namespace
namespace {

void CheckSeries(const VecX& x, const char* what, const char* name) {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x(i))) {
      throw InputError(fmt::format("{}: {} has a non-finite entry ({}) at sample {}", what, name, x(i), i));
    }
  }
}

void CheckSameSize(const VecX& a, const char* a_name, const VecX& b, const char* b_name, const char* what) {
  if (a.size() != b.size()) {
    throw InputError(
        fmt::format("{}: {} has {} samples but {} has {}", what, a_name, a.size(), b_name, b.size()));
  }
}

void CheckPositive(double x, const char* what, const char* name) {
  if (!(x > 0.0 && std::isfinite(x))) {
    throw InputError(fmt::format("{}: {} = {} must be positive and finite", what, name, x));
  }
}

// Carlson's symmetric elliptic integral of the second kind,
//   R_D(x, y, z) = 3/2 int_0^inf dt / (sqrt(t + x) sqrt(t + y) (t + z)^(3/2)),
// by Boost.Math's duplication. Its default policy evaluates in long double where that is wider: to
// 1e-16 relative on x86-64 against 3e-15 when kept in double (the hand-written series here had 8e-16).
double CarlsonRd(double x, double y, double z) { return boost::math::ellint_rd(x, y, z); }

// Lamb's added moment of inertia for rotation about the axis normal to the semi-axes p and q, whose
// coefficients (alpha0, beta0, gamma0 of the ellipsoid) are gp and gq; m is the displaced mass.
double RotationalAddedInertia(double m, double p, double gp, double q, double gq) {
  const double p2 = p * p, q2 = q * q, d = p2 - q2;
  if (d == 0.0) return 0.0;  // a body of revolution about this axis sets up no potential flow
  return m / 5.0 * d * d * (gq - gp) / (2.0 * d + (p2 + q2) * (gp - gq));
}

}  // namespace

double PercentError(double reference, double value) {
  if (!std::isfinite(reference) || reference == 0.0) {
    throw InputError(fmt::format("percent error: the reference {} must be finite and non-zero", reference));
  }
  if (!std::isfinite(value))
    throw InputError(fmt::format("percent error: the value {} is not finite", value));
  return 100.0 * (value - reference) / reference;
}

// ---------------------------------------------------------------------------------------------
// Drag

namespace {

DragFit FitDrag(const VecX& speed, const VecX& force, bool with_linear, const char* what) {
  CheckSameSize(speed, "speed", force, "force", what);
  CheckSeries(speed, what, "speed");
  CheckSeries(force, what, "force");
  const int p = with_linear ? 2 : 1;
  if (speed.size() < p + 1) {
    throw InputError(fmt::format("{}: {} points for {} coefficients: at least {} are needed", what,
                                 speed.size(), p, p + 1));
  }
  MatX H(speed.size(), p);
  H.col(0) = speed.array().abs() * speed.array();
  if (with_linear) H.col(1) = speed;
  DragFit d;
  try {
    d.fit = LeastSquares(H, force);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: the speeds do not determine the drag law ({})", what, e.what()));
  }
  d.quadratic = d.fit.theta(0);
  d.quadratic_sd = d.fit.std_dev(0);
  if (with_linear) {
    d.linear = d.fit.theta(1);
    d.linear_sd = d.fit.std_dev(1);
  }
  d.r_squared = d.fit.r_squared;
  d.r_squared_origin = d.fit.r_squared_origin;
  return d;
}

}  // namespace

DragFit FitDragQuadraticLinear(const VecX& speed, const VecX& force) {
  return FitDrag(speed, force, true, "drag fit a|v|v + bv");
}

DragFit FitDragQuadratic(const VecX& speed, const VecX& force) {
  return FitDrag(speed, force, false, "drag fit a|v|v");
}

// ---------------------------------------------------------------------------------------------
// Added mass of simple shapes

Vec6 SphereAddedMass(double radius, double rho) {
  CheckPositive(radius, "sphere added mass", "the radius");
  CheckPositive(rho, "sphere added mass", "the density rho");
  const double a = 2.0 / 3.0 * std::numbers::pi * rho * radius * radius * radius;
  Vec6 m;
  m << a, a, a, 0.0, 0.0, 0.0;
  return m;
}

LambCoefficients ProlateSpheroidLamb(double a, double b) {
  constexpr const char* kWhat = "prolate spheroid";
  CheckPositive(a, kWhat, "the semi-axis a");
  CheckPositive(b, kWhat, "the semi-axis b");
  if (a < b) {
    throw InputError(fmt::format(
        "{}: a = {} < b = {} is an oblate spheroid (the axis of symmetry must be the long one); use "
        "EllipsoidAddedMass",
        kWhat, a, b));
  }
  // q = 1 - e^2 = (b/a)^2 exactly, never as 1 - e*e, which loses everything when a >> b.
  const double q = (b / a) * (b / a);
  const double e2 = 1.0 - q, e = std::sqrt(e2);
  // T = (atanh(e) - e) / e^3 = 1/3 + e^2 U, U = sum_{k>=2} e^(2k-4) / (2k+1). The closed forms
  // cancel for small e (T - 1/3 loses ~log10(1/e^2) digits), so below e = 0.5 the series is used;
  // it converges like 0.25^k there.
  double T = 0.0, U = 0.0;
  if (e < 0.5) {
    double term = 1.0;
    for (int k = 2; k < 80; ++k) {
      U += term / (2.0 * k + 1.0);
      term *= e2;
      if (term < 1e-18) break;
    }
    T = 1.0 / 3.0 + e2 * U;
  } else {
    // atanh(e) = 1/2 log((1 + e) / (1 - e)) with 1 - e = q / (1 + e): no cancellation near e = 1.
    const double atanh_e = 0.5 * std::log1p(2.0 * e * (1.0 + e) / q);
    T = (atanh_e - e) / (e2 * e);
    U = (T - 1.0 / 3.0) / e2;
  }
  const double alpha0 = 2.0 * q * T;  // 2 (1 - e^2) (atanh(e) - e) / e^3
  const double beta0 = 1.0 - q * T;   // 1/e^2 - (1 - e^2) atanh(e) / e^3
  // (beta0 - alpha0) / e^2 = 1 - 3 (1 - e^2) U, so k' = e^4 D1 / ((2 - e^2)(2 - (2 - e^2) D1)).
  const double D1 = 1.0 - 3.0 * q * U;
  LambCoefficients k;
  k.eccentricity = e;
  k.k1 = alpha0 / (2.0 - alpha0);
  k.k2 = beta0 / (2.0 - beta0);
  k.k_prime = e2 * e2 * D1 / ((2.0 - e2) * (2.0 - (2.0 - e2) * D1));
  return k;
}

Vec6 ProlateSpheroidAddedMass(double a, double b, double rho) {
  const LambCoefficients k = ProlateSpheroidLamb(a, b);
  CheckPositive(rho, "prolate spheroid", "the density rho");
  const double m = 4.0 / 3.0 * std::numbers::pi * rho * a * b * b;
  const double Iy = m * (a * a + b * b) / 5.0;
  Vec6 out;
  out << k.k1 * m, k.k2 * m, k.k2 * m, 0.0, k.k_prime * Iy, k.k_prime * Iy;
  return out;
}

Vec6 EllipsoidAddedMass(double a, double b, double c, double rho) {
  constexpr const char* kWhat = "ellipsoid added mass";
  CheckPositive(a, kWhat, "the semi-axis a");
  CheckPositive(b, kWhat, "the semi-axis b");
  CheckPositive(c, kWhat, "the semi-axis c");
  CheckPositive(rho, kWhat, "the density rho");
  // The integrals scale with the size; normalise by the largest semi-axis so R_D sees O(1) arguments.
  const double s = std::max({a, b, c});
  const double an = a / s, bn = b / s, cn = c / s, abc = an * bn * cn;
  const double a2 = an * an, b2 = bn * bn, c2 = cn * cn;
  const double alpha0 = 2.0 / 3.0 * abc * CarlsonRd(b2, c2, a2);
  const double beta0 = 2.0 / 3.0 * abc * CarlsonRd(c2, a2, b2);
  const double gamma0 = 2.0 / 3.0 * abc * CarlsonRd(a2, b2, c2);
  const double m = 4.0 / 3.0 * std::numbers::pi * rho * a * b * c;
  Vec6 out;
  out(0) = alpha0 / (2.0 - alpha0) * m;
  out(1) = beta0 / (2.0 - beta0) * m;
  out(2) = gamma0 / (2.0 - gamma0) * m;
  out(3) = RotationalAddedInertia(m, b, beta0, c, gamma0);
  out(4) = RotationalAddedInertia(m, c, gamma0, a, alpha0);
  out(5) = RotationalAddedInertia(m, a, alpha0, b, beta0);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Heave

void BuildHeaveRegression(const VecX& w, const VecX& w_dot, const VecX& thrust, bool quadratic, MatX* H,
                          VecX* y) {
  constexpr const char* kWhat = "heave identification";
  CheckSameSize(w, "w", w_dot, "w_dot", kWhat);
  CheckSameSize(w, "w", thrust, "the thrust Z", kWhat);
  if (w.size() == 0) throw InputError(fmt::format("{}: the record is empty", kWhat));
  CheckSeries(w, kWhat, "w");
  CheckSeries(w_dot, kWhat, "w_dot");
  CheckSeries(thrust, kWhat, "the thrust Z");
  H->resize(w.size(), quadratic ? 3 : 2);
  H->col(0) = thrust;
  H->col(1) = -w;
  if (quadratic) H->col(2) = -(w.array().abs() * w.array()).matrix();
  *y = w_dot;
}

HeaveEstimate HeaveFromTheta(const VecX& theta, double mass, const MatX& covariance) {
  constexpr const char* kWhat = "heave identification";
  CheckPositive(mass, kWhat, "the mass m");
  if (theta.size() != 2 && theta.size() != 3) {
    throw InputError(fmt::format("{}: theta has {} entries, expected 2 or 3", kWhat, theta.size()));
  }
  const Eigen::Index p = theta.size();
  if (covariance.size() != 0 && (covariance.rows() != p || covariance.cols() != p)) {
    throw InputError(fmt::format("{}: the covariance is {}x{}, expected {}x{}", kWhat, covariance.rows(),
                                 covariance.cols(), p, p));
  }
  HeaveEstimate h;
  h.theta = theta;
  h.covariance = covariance;
  h.alpha = theta(0);
  h.beta = theta(1);
  if (!(h.alpha > 0.0)) {
    throw RunError(fmt::format(
        "{}: alpha = 1/(m + A33) was estimated as {} <= 0: the record does not describe a positive "
        "inertia (is the thrust sign right, is there excitation?)",
        kWhat, h.alpha));
  }
  h.added_mass = 1.0 / h.alpha - mass;
  h.linear_damping = h.beta / h.alpha;
  if (p == 3) {
    h.gamma = theta(2);
    h.quadratic_damping = h.gamma / h.alpha;
  }
  if (covariance.size() != 0) {
    // Delta method: var f(theta) ~ grad' C grad.
    const double a2 = h.alpha * h.alpha;
    VecX g = VecX::Zero(p);
    g(0) = -1.0 / a2;
    h.added_mass_sd = std::sqrt(std::max(0.0, g.dot(covariance * g)));
    g.setZero();
    g(0) = -h.beta / a2;
    g(1) = 1.0 / h.alpha;
    h.linear_damping_sd = std::sqrt(std::max(0.0, g.dot(covariance * g)));
    if (p == 3) {
      g.setZero();
      g(0) = -h.gamma / a2;
      g(2) = 1.0 / h.alpha;
      h.quadratic_damping_sd = std::sqrt(std::max(0.0, g.dot(covariance * g)));
    }
  }
  return h;
}

HeaveEstimate IdentifyHeaveBatch(const VecX& w, const VecX& w_dot, const VecX& thrust,
                                 const HeaveOptions& options) {
  CheckPositive(options.mass, "heave identification", "the mass m");
  MatX H;
  VecX y;
  BuildHeaveRegression(w, w_dot, thrust, options.quadratic, &H, &y);
  LeastSquaresFit fit;
  try {
    fit = LeastSquares(H, y);
  } catch (const InputError& e) {
    throw InputError(fmt::format("heave identification (regressors [Z, -w{}]): {}",
                                 options.quadratic ? ", -|w|w" : "", e.what()));
  }
  HeaveEstimate h = HeaveFromTheta(fit.theta, options.mass, fit.covariance);
  h.fit = std::move(fit);
  return h;
}

HeaveEstimate IdentifyHeaveRls(const VecX& w, const VecX& w_dot, const VecX& thrust,
                               const HeaveOptions& options, const RlsOptions& rls) {
  CheckPositive(options.mass, "heave identification", "the mass m");
  MatX H;
  VecX y;
  BuildHeaveRegression(w, w_dot, thrust, options.quadratic, &H, &y);
  RecursiveLeastSquares est(static_cast<int>(H.cols()), rls);
  est.UpdateAll(H, y);
  HeaveEstimate h = HeaveFromTheta(est.theta(), options.mass);
  h.theta_history = est.theta_history();
  h.error_history = est.error_history();
  return h;
}

VecX SimulateHeave(const HeaveEstimate& model, const VecX& thrust, double dt, double w0) {
  constexpr const char* kWhat = "heave simulation";
  CheckPositive(dt, kWhat, "the sample period dt");
  CheckSeries(thrust, kWhat, "the thrust Z");
  if (!std::isfinite(w0)) throw InputError(fmt::format("{}: w0 = {} is not finite", kWhat, w0));
  const double alpha = model.alpha, beta = model.beta;
  const double gamma = std::isnan(model.gamma) ? 0.0 : model.gamma;
  if (!std::isfinite(alpha) || !std::isfinite(beta) || !std::isfinite(gamma)) {
    throw InputError(fmt::format("{}: the model has a non-finite coefficient", kWhat));
  }
  VecX w(thrust.size());
  if (thrust.size() == 0) return w;
  w(0) = w0;
  double Z = 0.0;  // held over each sample period
  auto f = [&](const Scalar& v, Scalar& dv, double) {
    dv[0] = alpha * Z - beta * v[0] - gamma * std::abs(v[0]) * v[0];
  };
  Rk4Integrator<Scalar> rk4;
  Scalar v = {w0};
  for (Eigen::Index k = 0; k + 1 < thrust.size(); ++k) {
    Z = thrust(k);
    rk4.Step(f, v, static_cast<double>(k) * dt, dt);
    w(k + 1) = v[0];
  }
  return w;
}

VecX SimulateHeading(const HeadingModel& m, double r0, const VecX& moment, double dt) {
  constexpr const char* kWhat = "heading simulation";
  CheckPositive(dt, kWhat, "the sample period dt");
  CheckSeries(moment, kWhat, "the moment N");
  if (!std::isfinite(r0)) throw InputError(fmt::format("{}: r0 = {} is not finite", kWhat, r0));
  VecX r(moment.size());
  if (moment.size() == 0) return r;
  r(0) = r0;
  Eigen::Index k = 0;  // the sample period being integrated: N linear from moment(k) to moment(k+1)
  auto f = [&](const Scalar& x, Scalar& dx, double t) {
    const double s = t / dt - static_cast<double>(k);
    dx[0] = m.Acceleration(x[0], (1.0 - s) * moment(k) + s * moment(k + 1));
  };
  Rk4Integrator<Scalar> rk4;
  Scalar x = {r0};
  for (; k + 1 < moment.size(); ++k) {
    rk4.Step(f, x, static_cast<double>(k) * dt, dt);
    r(k + 1) = x[0];
  }
  return r;
}

VecX Differentiate(const VecX& x, double dt) {
  constexpr const char* kWhat = "differentiate";
  CheckPositive(dt, kWhat, "the sample period dt");
  if (x.size() < 3) throw InputError(fmt::format("{}: {} samples (at least 3)", kWhat, x.size()));
  CheckSeries(x, kWhat, "x");
  const Eigen::Index n = x.size();
  VecX d(n);
  for (Eigen::Index k = 1; k + 1 < n; ++k) d(k) = (x(k + 1) - x(k - 1)) / (2.0 * dt);
  d(0) = (-3.0 * x(0) + 4.0 * x(1) - x(2)) / (2.0 * dt);
  d(n - 1) = (3.0 * x(n - 1) - 4.0 * x(n - 2) + x(n - 3)) / (2.0 * dt);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Yaw

double HeadingModel::SteadyRate(double moment) const {
  if (!std::isfinite(moment))
    throw InputError(fmt::format("heading model: the moment {} is not finite", moment));
  if (!(quadratic >= 0.0 && linear >= 0.0 && quadratic + linear > 0.0)) {
    throw InputError(fmt::format(
        "heading model: the steady rate needs non-negative damping, not both zero (quadratic {}, linear {})",
        quadratic, linear));
  }
  // quadratic r^2 + linear r = |N| for r >= 0, in the form that stays accurate when quadratic -> 0.
  const double n = std::abs(moment);
  const double r = 2.0 * n / (linear + std::sqrt(linear * linear + 4.0 * quadratic * n));
  return std::copysign(r, moment);
}

DragFit FitYawSteadyState(const VecX& rate, const VecX& moment) {
  return FitDrag(rate, moment, true, "yaw steady-state fit N_|r|r |r|r + N_r r");
}

double YawInertiaFromSineTest(double sine_moment, double steady_moment, double peak_acceleration) {
  constexpr const char* kWhat = "yaw sine test";
  if (!std::isfinite(sine_moment) || !std::isfinite(steady_moment)) {
    throw InputError(
        fmt::format("{}: the moments ({}, {}) must be finite", kWhat, sine_moment, steady_moment));
  }
  CheckPositive(peak_acceleration, kWhat, "the peak yaw acceleration");
  return (sine_moment - steady_moment) / peak_acceleration;  // Eq. 3.28
}

YawFit FitYawModel(const VecX& rate, const VecX& rate_dot, const VecX& moment) {
  constexpr const char* kWhat = "yaw identification";
  CheckSameSize(rate, "r", rate_dot, "r_dot", kWhat);
  CheckSameSize(rate, "r", moment, "the moment N", kWhat);
  CheckSeries(rate, kWhat, "r");
  CheckSeries(rate_dot, kWhat, "r_dot");
  CheckSeries(moment, kWhat, "the moment N");
  MatX H(rate.size(), 3);
  H.col(0) = rate_dot;
  H.col(1) = rate.array().abs() * rate.array();
  H.col(2) = rate;
  YawFit y;
  try {
    y.fit = LeastSquares(H, moment);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{} (regressors [r_dot, |r|r, r]): {}", kWhat, e.what()));
  }
  y.model.inertia = y.fit.theta(0);
  y.model.quadratic = y.fit.theta(1);
  y.model.linear = y.fit.theta(2);
  return y;
}

}  // namespace rovbench
