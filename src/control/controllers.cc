#include "rovbench/control/controllers.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unsupported/Eigen/AutoDiff>

#include "kinematics.h"
#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

using control_detail::KinematicsInverse;

}  // namespace

VecX Controller::UpdateCommands(double, double, const Vec12&, const Reference&) {
  throw std::logic_error("controller '" + name() + "' returns a wrench, not thruster commands");
}

Vec6 PoseError(const Vec6& eta_d, const Vec6& eta) {
  Vec6 e = eta_d - eta;
  for (int i = 3; i < 6; ++i) e(i) = WrapAngle(e(i));
  return e;
}

void ProjectOutWindup(const Vec6& a, Vec6* dI) {
  const double along = a.dot(*dI), norm2 = a.squaredNorm();
  if (along > 0.0 && norm2 > 0.0) *dI -= (along / norm2) * a;
}

// ---------------------------------------------------------------- PD with gravity compensation

PdGravityController::PdGravityController(const Model& model, const PdGravityGains& gains)
    : model_(&model), gains_(gains) {}

Vec6 PdGravityController::Update(double, double, const Vec12& x, const Reference& ref) {
  const Vec6 eta = x.head<6>(), nu = x.tail<6>();
  const Mat6 J = KinematicsMatrix<double>(eta);
  const Vec6 e = PoseError(ref.eta, eta);
  return J.transpose() * gains_.kp.cwiseProduct(e) - J.transpose() * gains_.kd.cwiseProduct(J * nu) +
         Restoring<double>(model_->vehicle, eta);
}

double PdGravityController::Lyapunov(const Vec12& x, const Vec6& eta_d) const {
  const Vec6 nu = x.tail<6>();
  const Vec6 e = PoseError(eta_d, x.head<6>());
  return 0.5 * (nu.dot(model_->M * nu) + e.dot(gains_.kp.cwiseProduct(e)));
}

// ---------------------------------------------------------------- PID-P cascade

PidPGains PidPGains::Book() {
  PidPGains g;
  g.outer_kp << 2, 2, 3, 3, 3, 2;
  g.outer_kd << 0.5, 0.5, 0.5, 0.5, 0.5, 0.5;
  g.outer_ki << 6, 6, 6, 3, 3, 6;
  g.inner_kp << 5, 11, 12, 12, 12, 11;
  g.integral_limit = std::numeric_limits<double>::infinity();  // the book's diagram has no anti-windup
  return g;
}

PidPGains PidPGains::Tuned(const Model& model) {
  // Rule (docs/control.md): the inner P loop makes each body degree of freedom a first-order lag
  // with time constant T_in = M_ii / Kv = 1 s (inertia plus added mass over the gain); the outer
  // loop closes at Kp = 1 / (2 T_in), the integral zero a factor 8 lower (Ki = Kp^2 / 8), no
  // derivative (the inner loop damps). Chosen from a sweep of T_in in {1, 2} s, Kp T_in in
  // {0.25, 0.5} and Ki in {Kp^2/2, /4, /8}: the fastest set that settles x_d = y_d = 2 m in still
  // water and against a 0.2 m/s current with under 20 % overshoot and no saturation.
  constexpr double kTin = 1.0;
  PidPGains g;
  g.inner_kp = model.M.diagonal() / kTin;
  g.outer_kp = Vec6::Constant(1.0 / (2.0 * kTin));
  g.outer_ki = g.outer_kp.cwiseProduct(g.outer_kp) / 8.0;
  g.outer_kd = Vec6::Zero();
  return g;
}

PidPController::PidPController(const Model& model, const PidPGains& gains) : model_(&model), gains_(gains) {}

void PidPController::Reset() {
  integral_.setZero();
  hold_integral_ = false;
  unreachable_.setZero();
}

void PidPController::OnSaturation(const Vec6& unmet) { hold_integral_ = unmet.squaredNorm() > 1e-18; }

void PidPController::OnAllocation(const AllocationResult& a) {
  // What the limits withheld stops the integrator as before; what a fault made unreachable only
  // stops it along that direction (Update).
  OnSaturation(a.unmet - a.unreachable);
  unreachable_ = a.unreachable;
}

Vec6 PidPController::Update(double, double dt, const Vec12& x, const Reference& ref) {
  const Vec6 eta = x.head<6>(), nu = x.tail<6>();
  const Vec6 e = PoseError(ref.eta, eta);
  if (!hold_integral_) {
    if (unreachable_.isZero(0.0)) {
      integral_ += dt * e;
    } else {
      // d tau / d int(e) = Kv J^-1 Ki, so a = G' w = Ki J^-T (Kv w) with J^-T = blockdiag(R, T^-T).
      const control_detail::Attitude a0(eta);
      const Vec6 kw = gains_.inner_kp.cwiseProduct(unreachable_);
      Vec6 jt;
      jt.head<3>() = a0.R() * kw.head<3>();
      jt(3) = kw(3);
      jt(4) = a0.cf * kw(4) - a0.sf * kw(5);
      jt(5) = -a0.st * kw(3) + a0.ct * a0.sf * kw(4) + a0.ct * a0.cf * kw(5);
      Vec6 inc = dt * e;
      ProjectOutWindup(gains_.outer_ki.cwiseProduct(jt), &inc);
      integral_ += inc;
    }
    for (int i = 0; i < 6; ++i) {
      if (gains_.outer_ki(i) > 0.0) {
        const double bound = gains_.integral_limit / gains_.outer_ki(i);
        integral_(i) = std::clamp(integral_(i), -bound, bound);
      }
    }
  }
  const control_detail::Attitude att(eta);
  const Mat3 R = att.R();
  const Vec6 eta_dot = control_detail::EarthRates(att, R, nu);
  const Vec6 eta_dot_c = ref.eta_dot + gains_.outer_kp.cwiseProduct(e) +
                         gains_.outer_ki.cwiseProduct(integral_) -
                         gains_.outer_kd.cwiseProduct(eta_dot - ref.eta_dot);
  const Vec6 nu_c = control_detail::BodyRates(att, R, eta_dot_c);
  return gains_.inner_kp.cwiseProduct(nu_c - nu);
}

// ---------------------------------------------------------------- vectorial backstepping

BacksteppingController::BacksteppingController(const Model& model, const BacksteppingGains& gains)
    : model_(&model), gains_(gains) {}

Vec6 BacksteppingController::Alpha(const Vec12& x, const Reference& ref) const {
  const Vec6 eta = x.head<6>();
  Vec6 z1 = -PoseError(ref.eta, eta);
  return KinematicsInverse<double>(eta) * (ref.eta_dot - gains_.k1.cwiseProduct(z1));
}

Vec6 BacksteppingController::Update(double, double, const Vec12& x, const Reference& ref) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
  using D1 = Eigen::Matrix<double, 1, 1>;
  const Vec6 eta = x.head<6>(), nu = x.tail<6>();
  const Mat6 J = KinematicsMatrix<double>(eta);
  const Vec6 z1 = -PoseError(ref.eta, eta);
  const Vec6 eta_dot = J * nu;
  // alpha_dot along the motion: one derivative direction, d/dt, seeded with eta_dot and the
  // reference's derivatives. Exact, so the Lyapunov argument holds without a numerical lag.
  Vec6T<AD> eta_ad, z1_ad, ref_dot_ad;
  for (int i = 0; i < 6; ++i) {
    eta_ad(i) = AD(eta(i), D1::Constant(eta_dot(i)));
    z1_ad(i) = AD(z1(i), D1::Constant(eta_dot(i) - ref.eta_dot(i)));
    ref_dot_ad(i) = AD(ref.eta_dot(i), D1::Constant(ref.eta_ddot(i)));
  }
  Vec6T<AD> rhs;
  for (int i = 0; i < 6; ++i) rhs(i) = ref_dot_ad(i) - gains_.k1(i) * z1_ad(i);
  const Vec6T<AD> alpha_ad = KinematicsInverse<AD>(eta_ad) * rhs;
  Vec6 alpha, alpha_dot;
  for (int i = 0; i < 6; ++i) {
    alpha(i) = alpha_ad(i).value();
    alpha_dot(i) = alpha_ad(i).derivatives()(0);
  }
  const Vec6 z2 = nu - alpha;
  const Model& m = *model_;
  return m.M * alpha_dot + CoriolisMatrix<double>(m.M, nu) * alpha +
         DampingMatrix<double>(m.vehicle, nu) * alpha + Restoring<double>(m.vehicle, eta) -
         J.transpose() * z1 - gains_.k2.cwiseProduct(z2);
}

double BacksteppingController::Lyapunov(const Vec12& x, const Reference& ref) const {
  const Vec6 z1 = -PoseError(ref.eta, x.head<6>());
  const Vec6 z2 = x.tail<6>() - Alpha(x, ref);
  return 0.5 * z1.dot(z1) + 0.5 * z2.dot(model_->M * z2);
}

}  // namespace rovbench
