// J(eta)^-1 for the controllers (private to src/control).
#pragma once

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

}  // namespace rovbench::control_detail
