#include "rovbench/navigation/ekf.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unsupported/Eigen/AutoDiff>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;

constexpr const char* kStateUnits[12] = {"m",   "m",   "m",   "rad",   "rad",   "rad",
                                         "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"};
constexpr const char* kForceNoiseUnits[6] = {"N^2 s",     "N^2 s",     "N^2 s",
                                             "N^2 m^2 s", "N^2 m^2 s", "N^2 m^2 s"};
constexpr int kMaxPredictionSubsteps = 1000;
constexpr const char* kUpdateNames[kNavigationInstrumentCount] = {
    "dvl update", "gyro update", "attitude update", "depth update", "position_fix update"};

std::string Prefix(const std::string& source) { return source.empty() ? "" : source + "."; }

// One classical RK4 step of the model with tau held (the plant's own scheme, sim/integrator.h).
Vec12 Rk4Step(const Model& m, const Vec12& x, const Vec6& tau, const Vec3& current, double h) {
  const Vec12 k1 = StateDerivative<double>(m, x, tau, current);
  const Vec12 k2 = StateDerivative<double>(m, Vec12(x + 0.5 * h * k1), tau, current);
  const Vec12 k3 = StateDerivative<double>(m, Vec12(x + 0.5 * h * k2), tau, current);
  const Vec12 k4 = StateDerivative<double>(m, Vec12(x + h * k3), tau, current);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void Symmetrize(Mat12* P) { *P = 0.5 * (*P + P->transpose()).eval(); }

}  // namespace

void ValidateNavigationFilterOptions(const NavigationFilterOptions& o, const std::string& source) {
  const std::string at = Prefix(source);
  for (int i = 0; i < 12; ++i) {
    if (!std::isfinite(o.initial_std(i)) || o.initial_std(i) <= 0.0) {
      throw InputError(fmt::format("{}initial_std[{}]: must be positive and finite, got {} [{}] (state {})",
                                   at, i, o.initial_std(i), kStateUnits[i], kStateNames[i]));
    }
  }
  for (int i = 0; i < 6; ++i) {
    const double q = o.force_noise_intensity(i);
    if (!std::isfinite(q) || q < 0.0) {
      throw InputError(
          fmt::format("{}force_noise_intensity[{}]: must be non-negative and finite, got {} [{}] ({})", at, i,
                      q, kForceNoiseUnits[i], kDofNames[i]));
    }
  }
  if (!o.current_ned.allFinite()) throw InputError(at + "current_ned: contains a non-finite number [m/s]");
  if (o.prediction_substeps < 1 || o.prediction_substeps > kMaxPredictionSubsteps) {
    throw InputError(fmt::format("{}prediction_substeps: must be an integer in [1, {}], got {}", at,
                                 kMaxPredictionSubsteps, o.prediction_substeps));
  }
  if (!std::isfinite(o.measurement_std_floor) || o.measurement_std_floor <= 0.0) {
    throw InputError(fmt::format("{}measurement_std_floor: must be positive and finite, got {}", at,
                                 o.measurement_std_floor));
  }
}

Mat12 StateJacobian(const Model& model, const Vec12& x, const Vec6& tau, const Vec3& current_ned,
                    JacobianMethod method) {
  Mat12 A;
  if (method == JacobianMethod::kAutoDiff) {
    Vec12T<AD> xa;
    for (int i = 0; i < 12; ++i) xa(i) = AD(x(i), 12, i);
    Vec6T<AD> ta;
    // Constants carry a zero derivative vector of the full size: AutoDiffScalar cannot mix sizes.
    for (int i = 0; i < 6; ++i) ta(i) = AD(tau(i), Eigen::VectorXd::Zero(12));
    const Vec12T<AD> f = StateDerivative<AD>(model, xa, ta, current_ned);
    for (int i = 0; i < 12; ++i) {
      if (f(i).derivatives().size() == 12) {
        A.row(i) = f(i).derivatives().transpose();
      } else {
        A.row(i).setZero();  // a row that depends on no state
      }
    }
    return A;
  }
  // h = eps^(1/3) scaled: the central difference's truncation error h^2 |f'''| / 6 and rounding
  // error eps |f| / h are then of the same size, ~eps^(2/3) ~ 4e-11 relative.
  const double step = std::cbrt(std::numeric_limits<double>::epsilon());
  Vec12 xp = x, xm = x;
  for (int j = 0; j < 12; ++j) {
    const double h = step * std::max(1.0, std::abs(x(j)));
    xp(j) = x(j) + h;
    xm(j) = x(j) - h;
    // Divide by the step actually taken: x + h rounds, and the difference of the rounded points is exact.
    A.col(j) = (StateDerivative<double>(model, xp, tau, current_ned) -
                StateDerivative<double>(model, xm, tau, current_ned)) /
               (xp(j) - xm(j));
    xp(j) = xm(j) = x(j);
  }
  return A;
}

Vec12 NavigationError(const Vec12& truth, const Vec12& estimate) {
  Vec12 e = truth - estimate;
  for (int i = 3; i < 6; ++i) e(i) = WrapAngle(e(i));
  return e;
}

NavigationFilter::NavigationFilter(const Model& model, const NavigationFilterOptions& options,
                                   const NavigationSensors& sensors, const std::string& source)
    : model_(model), options_(options), source_(source) {
  ValidateNavigationFilterOptions(options, source);
  for (int i = 0; i < kNavigationInstrumentCount; ++i) {
    const Vec3 std = sensors.NoiseStd(static_cast<NavigationInstrument>(i));
    for (int c = 0; c < kNavigationInstrumentSize[i]; ++c) {
      if (!std::isfinite(std(c)) || std(c) < 0.0) {
        throw InputError(fmt::format("{}sensors.{}.noise_std[{}]: must be non-negative and finite, got {}",
                                     Prefix(source), kNavigationInstrumentNames[i], c, std(c)));
      }
    }
    r_var_[i] = std.cwiseMax(options.measurement_std_floor).cwiseAbs2();
  }
  qc_ = options.force_noise_intensity;
  P0_ = options.initial_std.cwiseAbs2().asDiagonal();
  P_ = P0_;
}

void NavigationFilter::Reset(const Vec12& x0_estimate) { Reset(x0_estimate, P0_); }

void NavigationFilter::Reset(const Vec12& x0_estimate, const Mat12& P0) {
  if (!x0_estimate.allFinite()) throw InputError(source_ + ": initial estimate contains a non-finite number");
  if (!P0.allFinite() || !P0.isApprox(P0.transpose(), 1e-12) ||
      Eigen::LLT<Mat12>(P0).info() != Eigen::Success) {
    throw InputError(source_ + ": initial covariance must be finite, symmetric and positive definite");
  }
  x_ = x0_estimate;
  P_ = P0;
  Symmetrize(&P_);
  t_ = 0.0;
}

void NavigationFilter::CheckFinite(const char* stage) const {
  if (x_.allFinite() && P_.allFinite()) return;
  throw RunError(fmt::format("{}: the {} became non-finite after the {} at t = {} s", source_,
                             x_.allFinite() ? "covariance" : "state estimate", stage, t_));
}

void NavigationFilter::CheckEulerMargin() const {
  if (std::abs(std::cos(x_(4))) < model_.euler_margin_cos) {
    throw RunError(
        fmt::format("{}: estimated pitch theta = {} rad is within {} rad of +-90 deg at t = {} s "
                    "(Euler-angle singularity)",
                    source_, x_(4), kEulerMarginRad, t_));
  }
}

void NavigationFilter::Predict(double dt, const Vec6& tau_body) {
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw std::invalid_argument(fmt::format("NavigationFilter::Predict: dt must be positive, got {}", dt));
  }
  if (!tau_body.allFinite()) {
    throw RunError(fmt::format("{}: non-finite wrench given to the prediction at t = {} s", source_, t_));
  }
  CheckEulerMargin();
  const Vec3& current = options_.current_ned;
  // Covariance first: A is evaluated at the posterior x^+, the start of the interval.
  const Mat12 A = StateJacobian(model_, x_, tau_body, current, options_.jacobian);
  const Mat12 B = A * dt;
  const Mat12 B2 = B * B;
  const Mat12 B3 = B2 * B;
  const Mat12 I = Mat12::Identity();
  const Mat12 F = I + B + 0.5 * B2 + (1.0 / 6.0) * B3;
  // int_0^dt expm(A s) ds = dt (I + B/2 + B^2/6 + B^3/24); only its velocity columns meet the noise.
  const Mat12 Psi = dt * (I + 0.5 * B + (1.0 / 6.0) * B2 + (1.0 / 24.0) * B3);
  const Eigen::Matrix<double, 12, 6> Gamma = Psi.rightCols<6>() * model_.M_inv;
  // The held force has covariance Qc / dt, so Qd = Gamma (Qc / dt) Gamma'.
  const Vec6 w_var = qc_ / dt;
  P_ = F * P_ * F.transpose() + Gamma * w_var.asDiagonal() * Gamma.transpose();
  Symmetrize(&P_);

  const int n = options_.prediction_substeps;
  const double h = dt / n;
  for (int s = 0; s < n; ++s) x_ = Rk4Step(model_, x_, tau_body, current, h);
  t_ += dt;
  CheckFinite("prediction");
  CheckEulerMargin();
}

template <int M>
void NavigationFilter::UpdateBlock(NavigationInstrument which, const Vec3& y) {
  const int i = static_cast<int>(which);
  const int* idx = kNavigationInstrumentStates[i];
  // Zero-initialised although every entry is set below: GCC 12 cannot see that for M = 1 and
  // warns (-Wmaybe-uninitialized); the 26 stores cost nothing next to the 12x12 products.
  Eigen::Matrix<double, 12, M> PHt = Eigen::Matrix<double, 12, M>::Zero();  // P H'
  Eigen::Matrix<double, M, M> S = Eigen::Matrix<double, M, M>::Zero();      // H P H' + R
  Eigen::Matrix<double, M, 1> innovation = Eigen::Matrix<double, M, 1>::Zero();
  for (int a = 0; a < M; ++a) {
    PHt.col(a) = P_.col(idx[a]);
    for (int b = 0; b < M; ++b) S(a, b) = P_(idx[a], idx[b]);
    S(a, a) += r_var_[i](a);
    innovation(a) = y(a) - x_(idx[a]);
    // An angle and its estimate may sit on either side of the +-pi seam: compare them on the circle.
    if (which == NavigationInstrument::kAttitude) innovation(a) = WrapAngle(innovation(a));
  }
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) {
    throw RunError(
        fmt::format("{}: innovation covariance of the {} update is not positive definite at t = {} s",
                    source_, kNavigationInstrumentNames[i], t_));
  }
  const Eigen::Matrix<double, 12, M> K = llt.solve(PHt.transpose()).transpose();
  x_ += K * innovation;
  // Joseph form: stays symmetric positive semi-definite under rounding, unlike P - K H P.
  Mat12 IKH = Mat12::Identity();
  for (int a = 0; a < M; ++a) IKH.col(idx[a]) -= K.col(a);
  const Eigen::Matrix<double, M, 1> r = r_var_[i].template head<M>();
  P_ = IKH * P_ * IKH.transpose() + K * r.asDiagonal() * K.transpose();
  Symmetrize(&P_);
}

void NavigationFilter::Update(const Measurements& m) {
  for (int i = 0; i < kNavigationInstrumentCount; ++i) {
    const auto which = static_cast<NavigationInstrument>(i);
    if (!m.Has(which)) continue;
    const Vec3 y = m.Value(which);
    if (!y.head(kNavigationInstrumentSize[i]).allFinite()) {
      throw RunError(
          fmt::format("{}: non-finite {} reading at t = {} s", source_, kNavigationInstrumentNames[i], t_));
    }
    if (kNavigationInstrumentSize[i] == 3) {
      UpdateBlock<3>(which, y);
    } else {
      UpdateBlock<1>(which, y);
    }
    CheckFinite(kUpdateNames[i]);
  }
}

double NavigationFilter::Nees(const Vec12& truth) const {
  const Eigen::LLT<Mat12> llt(P_);
  if (llt.info() != Eigen::Success) {
    throw RunError(fmt::format("{}: covariance not positive definite at t = {} s", source_, t_));
  }
  const Vec12 e = NavigationError(truth, x_);
  return e.dot(llt.solve(e));
}

}  // namespace rovbench
