// J(eta) and J(eta)^-1 for the controllers (private to src/control).
#pragma once

#include <cmath>

#include "rovbench/model/dynamics.h"

namespace rovbench::control_detail {

/// T_theta^-1 (Eq. 4.13) in closed form: defined at every pitch, unlike T_theta itself.
template <typename S>
Mat3T<S> EulerRateInverse(const Vec3T<S>& e) {
  using std::cos;
  using std::sin;
  const S cf = cos(e(0)), sf = sin(e(0)), ct = cos(e(1)), st = sin(e(1));
  Mat3T<S> m;
  m << S(1), S(0), -st,   //
      S(0), cf, ct * sf,  //
      S(0), -sf, ct * cf;
  return m;
}

/// J(eta)^-1 = diag(R(Theta)^T, T_theta^-1) (6 x 6): earth-frame rates to body velocities.
template <typename S>
Mat6T<S> KinematicsInverse(const Vec6T<S>& eta) {
  const Vec3T<S> e = eta.template tail<3>();
  Mat6T<S> j = Mat6T<S>::Zero();
  j.template topLeftCorner<3, 3>() = RotationBodyToNed<S>(e).transpose();
  j.template bottomRightCorner<3, 3>() = EulerRateInverse<S>(e);
  return j;
}

/// The sines and cosines of the Euler angles, taken once per controller update and shared by J and
/// J^-1 (the PID-P cascade needs both; building the two 6 x 6 matrices took 3 sincos each and a
/// dense product: 216 ns per update against ~90 ns this way, BM_ControllerUpdate/pid-p).
struct Attitude {
  double cf, sf, ct, st, cp, sp;  // phi, theta, psi
  explicit Attitude(const Vec6& eta)
      : cf(std::cos(eta(3))),
        sf(std::sin(eta(3))),
        ct(std::cos(eta(4))),
        st(std::sin(eta(4))),
        cp(std::cos(eta(5))),
        sp(std::sin(eta(5))) {}
  /// J1 = R_zyx(phi, theta, psi) of Eq. 1.25 as corrected (erratum 2), body to NED.
  Mat3 R() const {
    Mat3 r;
    r << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
        sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,   //
        -st, ct * sf, ct * cf;
    return r;
  }
};

/// eta_dot = J(eta) nu (Eq. 1.25); singular at cos(theta) = 0,
/// which the harness stops at before a controller sees it.
inline Vec6 EarthRates(const Attitude& a, const Mat3& R, const Vec6& nu) {
  Vec6 out;
  out.head<3>() = R * nu.head<3>();
  const double p = nu(3), q = nu(4), r = nu(5);
  const double inv_ct = 1.0 / a.ct;
  out(3) = p + (a.sf * q + a.cf * r) * a.st * inv_ct;
  out(4) = a.cf * q - a.sf * r;
  out(5) = (a.sf * q + a.cf * r) * inv_ct;
  return out;
}

/// nu = J(eta)^-1 eta_dot, with T_theta^-1 of Eq. 4.13.
inline Vec6 BodyRates(const Attitude& a, const Mat3& R, const Vec6& eta_dot) {
  Vec6 out;
  out.head<3>() = R.transpose() * eta_dot.head<3>();
  const double fd = eta_dot(3), td = eta_dot(4), pd = eta_dot(5);
  out(3) = fd - a.st * pd;
  out(4) = a.cf * td + a.ct * a.sf * pd;
  out(5) = -a.sf * td + a.ct * a.cf * pd;
  return out;
}

}  // namespace rovbench::control_detail
