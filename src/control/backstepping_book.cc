#include "rovbench/control/backstepping_book.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>

#include "kinematics.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/allocation.h"

namespace rovbench {

namespace {

// Degree-of-freedom indices in nu (and eta).
constexpr int kU = 0, kV = 1, kW = 2, kQ = 4, kR = 5;

std::array<bool, 6> ControlledDofs(BacksteppingBookPlane plane) {
  switch (plane) {
    case BacksteppingBookPlane::StationKeeping:
      return {true, true, true, false, false, true};
    case BacksteppingBookPlane::Horizontal:
      return {true, true, false, false, false, true};
    case BacksteppingBookPlane::Vertical:
      return {true, false, true, false, true, false};
  }
  return {};
}

// Largest t >= 0 with lo <= t d <= hi (every entry). 0 if d is zero (nothing is actuated) or if zero
// itself is outside the limits.
double LargestScale(const VecX& d, const VecX& lo, const VecX& hi) {
  if (!(d.cwiseAbs().maxCoeff() > 0.0)) return 0.0;
  double t = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < d.size(); ++j) {
    if (lo(j) > 0.0 || hi(j) < 0.0) return 0.0;
    if (d(j) > 0.0) t = std::min(t, hi(j) / d(j));
    if (d(j) < 0.0) t = std::min(t, lo(j) / d(j));
  }
  return t;
}

}  // namespace

const char* BacksteppingBookPlaneName(BacksteppingBookPlane plane) {
  switch (plane) {
    case BacksteppingBookPlane::StationKeeping:
      return "station-keeping";
    case BacksteppingBookPlane::Horizontal:
      return "horizontal";
    case BacksteppingBookPlane::Vertical:
      return "vertical";
  }
  return "?";
}

BacksteppingBookGains BacksteppingBookGains::Book() { return BacksteppingBookGains{}; }

BacksteppingBookController::BacksteppingBookController(const Model& model, const BacksteppingBookGains& gains)
    : model_(&model), gains_(gains), controlled_(ControlledDofs(gains.plane)) {
  if (!std::isfinite(gains.epsilon) || gains.epsilon <= 0.0) {
    throw InputError(
        fmt::format("backstepping-book: epsilon must be positive and finite, got {}", gains.epsilon));
  }
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(gains.lambda(i)) || gains.lambda(i) < 0.0) {
      throw InputError(fmt::format("backstepping-book: lambda({}) must be finite and non-negative, got {}", i,
                                   gains.lambda(i)));
    }
    if (!std::isfinite(gains.k(i)) || gains.k(i) < 0.0) {
      throw InputError(
          fmt::format("backstepping-book: k({}) must be finite and non-negative, got {}", i, gains.k(i)));
    }
  }
  m_ = model.vehicle.mass_kg;
  x_udot_ = -model.M_a(0, 0);  // the book's derivatives are negative; M_A = -diag(X_udot, ...)
  y_vdot_ = -model.M_a(1, 1);
  z_wdot_ = -model.M_a(2, 2);
  m_diag_ = model.M.diagonal();  // m - X_udot, m - Y_vdot, m - Z_wdot, ., I_y - M_qdot, I_z - N_rdot

  // The bounds against the allocation the harness uses by default: a pure wrench t e_i is delivered
  // exactly (for a full-rank T) as long as t T^+ e_i stays inside the limits.
  pinv_ = Allocator(model, AllocationMethod::PseudoInverse).inverse();
  const VecX& lo = model.vehicle.command_min_V;
  const VecX& hi = model.vehicle.command_max_V;
  for (int i = 0; i < 6; ++i) {
    const VecX d = pinv_.col(i);
    upper_(i) = LargestScale(d, lo, hi);
    lower_(i) = -LargestScale(-d, lo, hi);
  }
}

double BacksteppingBookController::MinimumUnsaturatedEpsilon() const {
  Vec6 amplitude = Vec6::Zero();  // relay amplitude times epsilon, per degree of freedom
  for (int i = 0; i < 6; ++i) {
    const double k = gains_.k(i);
    if (controlled_[static_cast<std::size_t>(i)]) {
      amplitude(i) = m_diag_(i) / (m_diag_(i) + 1.0 - 2.0 * k + k * k);
    }
  }
  const VecX& lo = model_->vehicle.command_min_V;
  const VecX& hi = model_->vehicle.command_max_V;
  double eps = 0.0;
  for (Eigen::Index j = 0; j < pinv_.rows(); ++j) {
    const double worst = pinv_.row(j).cwiseAbs().dot(amplitude.transpose());  // [V] per 1/epsilon
    const double room = std::min(hi(j), -lo(j));
    if (worst == 0.0) continue;
    if (room <= 0.0) return std::numeric_limits<double>::infinity();
    eps = std::max(eps, worst / room);
  }
  return eps;
}

Vec6 BacksteppingBookController::DesiredVelocity(const Vec12& x, const Reference& ref) const {
  const Vec6 eta = x.head<6>();
  const Vec6 e = PoseError(ref.eta, eta);
  Vec6 eta_dot_d = Vec6::Zero();
  for (int i = 0; i < 6; ++i) {
    if (controlled_[static_cast<std::size_t>(i)]) eta_dot_d(i) = ref.eta_dot(i) + gains_.lambda(i) * e(i);
  }
  Vec6 nu_d = control_detail::KinematicsInverse<double>(eta) * eta_dot_d;
  for (int i = 0; i < 6; ++i) {
    if (!controlled_[static_cast<std::size_t>(i)]) nu_d(i) = 0.0;
  }
  return nu_d;
}

Vec6 BacksteppingBookController::Law(const Vec6& nu_error) const {
  const Vec6& e = nu_error;
  const Vec6& k = gains_.k;
  // numerator(i) / [e(i) denominator(i)], e(i) regularised. The denominators are M_ii + (1 - K)^2 > 0
  // (M is positive definite), written term by term as printed.
  auto fraction = [&](int i, double numerator, double denominator) {
    const double ei = e(i);
    const double sign = ei > 0.0 ? 1.0 : (ei < 0.0 ? -1.0 : 0.0);  // sign(0) = 0, NaN -> 0
    if (sign == 0.0) return 0.0;
    const double value = numerator * sign / (std::max(std::abs(ei), gains_.epsilon) * denominator);
    return std::isnan(value) ? 0.0 : value;  // an infinite error over an infinite numerator
  };
  auto positive_denominator = [&](int i) { return m_diag_(i) + 1.0 - 2.0 * k(i) + k(i) * k(i); };
  const double mu = m_diag_(kU), mv = m_diag_(kV), mw = m_diag_(kW), mq = m_diag_(kQ), mr = m_diag_(kR);

  Vec6 tau = Vec6::Zero();
  switch (gains_.plane) {
    case BacksteppingBookPlane::StationKeeping:
      tau(kU) = fraction(kU, mu * (1.0 + y_vdot_ * e(kV) * e(kR)), positive_denominator(kU));  // (4.23)
      tau(kV) = fraction(kV, mv * (1.0 + m_ * e(kU) * e(kR)), positive_denominator(kV));       // (4.25)
      tau(kW) = fraction(kW, mw, positive_denominator(kW));                                    // (4.26)
      tau(kR) = fraction(kR, mr * (1.0 + x_udot_ * e(kU) * e(kV)), positive_denominator(kR));  // (4.27)
      break;
    case BacksteppingBookPlane::Horizontal:
      tau(kU) = fraction(kU, mu * (1.0 + y_vdot_ * e(kV) * e(kR)), positive_denominator(kU));  // (4.28)
      tau(kV) = fraction(kV, mv * (1.0 + m_ * e(kU) * e(kV)), positive_denominator(kV));       // (4.29)
      tau(kR) = fraction(kR, mr * (1.0 + x_udot_ * e(kU) * e(kV)), positive_denominator(kR));  // (4.30)
      break;
    case BacksteppingBookPlane::Vertical:
      tau(kU) = fraction(kU, mu * (1.0 + e(kW) * e(kQ) * m_), positive_denominator(kU));  // (4.31)
      tau(kW) = fraction(kW, (-m_ + z_wdot_) * (1.0 + e(kU) * e(kQ) * x_udot_),
                         -m_ + z_wdot_ - 1.0 + 2.0 * k(kW) - k(kW) * k(kW));                   // (4.32)
      tau(kQ) = fraction(kQ, mq * (1.0 + e(kU) * e(kW) * z_wdot_), positive_denominator(kQ));  // (4.33)
      break;
  }
  return tau;
}

Vec6 BacksteppingBookController::BoundedLaw(const Vec6& nu_error) const {
  Vec6 tau = Law(nu_error);
  for (int i = 0; i < 6; ++i) tau(i) = std::clamp(tau(i), lower_(i), upper_(i));
  return tau;
}

Vec6 BacksteppingBookController::Update(double, double, const Vec12& x, const Reference& ref) {
  return BoundedLaw(DesiredVelocity(x, ref) - x.tail<6>());
}

}  // namespace rovbench
