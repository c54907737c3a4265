#include "rovbench/model/dynamics.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace {
// Scalar helpers that also resolve for AutoDiffScalar through ADL.
using std::abs;
using std::cos;
using std::sin;
using std::tan;
}  // namespace

Model MakeModel(const Vehicle& v, const std::string& source) {
  ValidateVehicle(v, source);
  Model m;
  m.vehicle = v;
  m.M_rb = RigidBodyMass(v);
  m.M_a = 0.5 * (v.added_mass + v.added_mass.transpose());
  m.M = m.M_rb + m.M_a;
  m.M_inv = m.M.inverse();
  m.thrust_map = v.thruster_gain * v.thruster_matrix;
  m.euler_margin_cos = std::sin(kEulerMarginRad);
  auto is_diag = [](const Mat6& d) { return Mat6(d - Mat6(d.diagonal().asDiagonal())).isZero(0.0); };
  m.diagonal_damping = is_diag(v.linear_damping) && is_diag(v.quadratic_damping);
  m.linear_damping_diag = v.linear_damping.diagonal();
  m.quadratic_damping_diag = v.quadratic_damping.diagonal();
  for (const ThrusterModel& t : v.thruster_models) m.ideal_thrusters = m.ideal_thrusters && t.IsIdeal();
  return m;
}

template <typename S>
Mat3T<S> Skew(const Vec3T<S>& a) {
  Mat3T<S> s;
  s << S(0), -a(2), a(1), a(2), S(0), -a(0), -a(1), a(0), S(0);
  return s;
}

template <typename S>
Mat6T<S> CoriolisMatrix(const Mat6& Mp, const Vec6T<S>& nu) {
  const Vec3T<S> nu1 = nu.template head<3>();
  const Vec3T<S> nu2 = nu.template tail<3>();
  const Vec3T<S> a = Mp.topLeftCorner<3, 3>().cast<S>() * nu1 + Mp.topRightCorner<3, 3>().cast<S>() * nu2;
  const Vec3T<S> b =
      Mp.bottomLeftCorner<3, 3>().cast<S>() * nu1 + Mp.bottomRightCorner<3, 3>().cast<S>() * nu2;
  Mat6T<S> c = Mat6T<S>::Zero();
  c.template topRightCorner<3, 3>() = -Skew<S>(a);
  c.template bottomLeftCorner<3, 3>() = -Skew<S>(a);
  c.template bottomRightCorner<3, 3>() = -Skew<S>(b);
  return c;
}

template <typename S>
Vec6T<S> CoriolisForce(const Mat6& Mp, const Vec6T<S>& nu) {
  const Vec3T<S> nu1 = nu.template head<3>();
  const Vec3T<S> nu2 = nu.template tail<3>();
  const Vec6T<S> mnu = Mp.cast<S>() * nu;
  const Vec3T<S> a = mnu.template head<3>();
  const Vec3T<S> b = mnu.template tail<3>();
  Vec6T<S> f;
  f.template head<3>() = nu2.cross(a);
  f.template tail<3>() = nu1.cross(a) + nu2.cross(b);
  return f;
}

template <typename S>
Mat6T<S> DampingMatrix(const Vehicle& v, const Vec6T<S>& nu) {
  Vec6T<S> absnu;
  for (int i = 0; i < 6; ++i) absnu(i) = abs(nu(i));
  return v.linear_damping.cast<S>() + v.quadratic_damping.cast<S>() * absnu.asDiagonal();
}

template <typename S>
Vec6T<S> DampingForce(const Vehicle& v, const Vec6T<S>& nu) {
  Vec6T<S> q;
  for (int i = 0; i < 6; ++i) q(i) = abs(nu(i)) * nu(i);
  return v.linear_damping.cast<S>() * nu + v.quadratic_damping.cast<S>() * q;
}

namespace {

// sin and cos of the three Euler angles, computed once per right-hand side: R, T_theta and
// g(eta) share them (the trigonometry was half the cost of BM_Rhs before sharing).
template <typename S>
struct EulerTrig {
  S sf, cf, st, ct, sp, cp;
  explicit EulerTrig(const Vec3T<S>& e)
      : sf(sin(e(0))), cf(cos(e(0))), st(sin(e(1))), ct(cos(e(1))), sp(sin(e(2))), cp(cos(e(2))) {}
};

template <typename S>
Vec6T<S> RestoringFromTrig(const Vehicle& v, const EulerTrig<S>& t) {
  const double W = v.weight_N, B = v.buoyancy_N;
  const Vec3& rg = v.r_g_m;
  const Vec3& rb = v.r_b_m;
  const double xm = rg.x() * W - rb.x() * B;
  const double ym = rg.y() * W - rb.y() * B;
  const double zm = rg.z() * W - rb.z() * B;
  Vec6T<S> g;
  g(0) = (W - B) * t.st;
  g(1) = -(W - B) * t.ct * t.sf;
  g(2) = -(W - B) * t.ct * t.cf;
  g(3) = -ym * t.ct * t.cf + zm * t.ct * t.sf;
  g(4) = zm * t.st + xm * t.ct * t.cf;
  g(5) = -xm * t.ct * t.sf - ym * t.st;
  return g;
}

template <typename S>
Mat3T<S> RotationFromTrig(const EulerTrig<S>& t) {
  Mat3T<S> r;
  r << t.cp * t.ct, -t.sp * t.cf + t.cp * t.st * t.sf, t.sp * t.sf + t.cp * t.cf * t.st,  //
      t.sp * t.ct, t.cp * t.cf + t.sf * t.st * t.sp, -t.cp * t.sf + t.st * t.sp * t.cf,   // erratum 2: c(phi)
      -t.st, t.ct * t.sf, t.ct * t.cf;
  return r;
}

template <typename S>
Mat3T<S> EulerRateFromTrig(const EulerTrig<S>& t) {
  const S tt = t.st / t.ct;
  Mat3T<S> m;
  m << S(1), t.sf * tt, t.cf * tt,  //
      S(0), t.cf, -t.sf,            //
      S(0), t.sf / t.ct, t.cf / t.ct;
  return m;
}

}  // namespace

template <typename S>
Vec6T<S> Restoring(const Vehicle& v, const Vec6T<S>& eta) {
  return RestoringFromTrig<S>(v, EulerTrig<S>(Vec3T<S>(eta.template tail<3>())));
}

template <typename S>
Mat3T<S> RotationBodyToNed(const Vec3T<S>& e) {
  return RotationFromTrig<S>(EulerTrig<S>(e));
}

template <typename S>
Mat3T<S> EulerRateTransform(const Vec3T<S>& e) {
  return EulerRateFromTrig<S>(EulerTrig<S>(e));
}

template <typename S>
Mat6T<S> KinematicsMatrix(const Vec6T<S>& eta) {
  const EulerTrig<S> t(Vec3T<S>(eta.template tail<3>()));
  Mat6T<S> j = Mat6T<S>::Zero();
  j.template topLeftCorner<3, 3>() = RotationFromTrig<S>(t);
  j.template bottomRightCorner<3, 3>() = EulerRateFromTrig<S>(t);
  return j;
}

namespace {
template <typename S>
Vec6T<S> ModelDamping(const Model& m, const Vec6T<S>& nu) {
  if (!m.diagonal_damping) return DampingForce<S>(m.vehicle, nu);
  Vec6T<S> f;
  for (int i = 0; i < 6; ++i)
    f(i) = (m.linear_damping_diag(i) + m.quadratic_damping_diag(i) * abs(nu(i))) * nu(i);
  return f;
}
}  // namespace

namespace {
// f of M nu_dot = f, from precomputed trigonometry and rotation (shared by StateDerivative).
template <typename S>
Vec6T<S> ForcesFromTrig(const Model& model, const Vec6T<S>& nu, const Vec6T<S>& tau, const Vec3& current_ned,
                        const Vec3& current_rate_ned, const EulerTrig<S>& trig, const Mat3T<S>& R) {
  Vec6T<S> forces = tau - RestoringFromTrig<S>(model.vehicle, trig);
  const bool steady = current_rate_ned.isZero();
  if (current_ned.isZero() && steady) {
    // C(nu) is linear in the inertia matrix, so C_RB(nu) nu + C_A(nu) nu = C_M(nu) nu: one
    // product with M instead of two.
    forces -= CoriolisForce<S>(model.M, nu) + ModelDamping<S>(model, nu);
    return forces;
  }
  // nu_c = [R^T v_c; 0]; d/dt(R^T v_c) = -w x (R^T v_c) + R^T dv_c/dt, the last term zero for a
  // current fixed in NED; M_A nu_r_dot = M_A nu_dot - M_A nu_c_dot moves M_A nu_c_dot to the force
  // side.
  const Vec3T<S> w = nu.template tail<3>();
  const Vec3T<S> vc_body = R.transpose() * current_ned.cast<S>();
  Vec6T<S> nu_r = nu;
  nu_r.template head<3>() -= vc_body;
  Vec6T<S> nuc_dot = Vec6T<S>::Zero();
  nuc_dot.template head<3>() = -w.cross(vc_body);
  // Branch rather than add R^T 0: the constant current's results stay bit for bit what they were.
  if (!steady) nuc_dot.template head<3>() += R.transpose() * current_rate_ned.cast<S>();
  forces -=
      CoriolisForce<S>(model.M_rb, nu) + CoriolisForce<S>(model.M_a, nu_r) + ModelDamping<S>(model, nu_r);
  forces += model.M_a.cast<S>() * nuc_dot;
  return forces;
}
}  // namespace

template <typename S>
Vec6T<S> GeneralizedForces(const Model& model, const Vec12T<S>& x, const Vec6T<S>& tau,
                           const Vec3& current_ned, const Vec3& current_rate_ned) {
  const EulerTrig<S> trig(Vec3T<S>(x.template segment<3>(3)));
  return ForcesFromTrig<S>(model, Vec6T<S>(x.template tail<6>()), tau, current_ned, current_rate_ned, trig,
                           RotationFromTrig<S>(trig));
}

template <typename S>
Vec12T<S> StateDerivative(const Model& model, const Vec12T<S>& x, const Vec6T<S>& tau,
                          const Vec3& current_ned, const Vec3& current_rate_ned) {
  const Vec6T<S> nu = x.template tail<6>();
  const EulerTrig<S> trig(Vec3T<S>(x.template segment<3>(3)));
  const Mat3T<S> R = RotationFromTrig<S>(trig);
  Vec12T<S> xdot;
  xdot.template head<3>() = R * nu.template head<3>();
  xdot.template segment<3>(3) = EulerRateFromTrig<S>(trig) * nu.template tail<3>();
  xdot.template tail<6>() =
      model.M_inv.cast<S>() * ForcesFromTrig<S>(model, nu, tau, current_ned, current_rate_ned, trig, R);
  return xdot;
}

Vec6 ThrusterWrench(const Model& model, const VecX& command_V, VecX* saturated) {
  const Vehicle& v = model.vehicle;
  if (saturated == nullptr)
    return model.thrust_map * command_V.cwiseMax(v.command_min_V).cwiseMin(v.command_max_V);
  *saturated = command_V.cwiseMax(v.command_min_V).cwiseMin(v.command_max_V);  // no allocation once sized
  return model.thrust_map * *saturated;
}

double KineticEnergy(const Model& model, const Vec6& nu) { return 0.5 * nu.dot(model.M * nu); }

double RestoringPotential(const Vehicle& v, const Vec6& eta) {
  const Mat3 R = RotationBodyToNed<double>(eta.tail<3>());
  const double zg = R.row(2).dot(v.r_g_m);
  const double zb = R.row(2).dot(v.r_b_m);
  return (v.buoyancy_N - v.weight_N) * eta(2) + v.buoyancy_N * zb - v.weight_N * zg;
}

#define ROVBENCH_INSTANTIATE(S)                                                                        \
  template Mat3T<S> Skew<S>(const Vec3T<S>&);                                                          \
  template Mat6T<S> CoriolisMatrix<S>(const Mat6&, const Vec6T<S>&);                                   \
  template Vec6T<S> CoriolisForce<S>(const Mat6&, const Vec6T<S>&);                                    \
  template Mat6T<S> DampingMatrix<S>(const Vehicle&, const Vec6T<S>&);                                 \
  template Vec6T<S> DampingForce<S>(const Vehicle&, const Vec6T<S>&);                                  \
  template Vec6T<S> Restoring<S>(const Vehicle&, const Vec6T<S>&);                                     \
  template Mat3T<S> RotationBodyToNed<S>(const Vec3T<S>&);                                             \
  template Mat3T<S> EulerRateTransform<S>(const Vec3T<S>&);                                            \
  template Mat6T<S> KinematicsMatrix<S>(const Vec6T<S>&);                                              \
  template Vec12T<S> StateDerivative<S>(const Model&, const Vec12T<S>&, const Vec6T<S>&, const Vec3&,  \
                                        const Vec3&);                                                  \
  template Vec6T<S> GeneralizedForces<S>(const Model&, const Vec12T<S>&, const Vec6T<S>&, const Vec3&, \
                                         const Vec3&);

ROVBENCH_INSTANTIATE(double)
using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
ROVBENCH_INSTANTIATE(AD)
// Time derivatives along a trajectory (one direction, fixed size: no heap, and no GCC 12
// -Warray-bounds false positive on one-element dynamic vectors) for the controllers.
using AD1 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
template Mat3T<AD1> RotationBodyToNed<AD1>(const Vec3T<AD1>&);
#undef ROVBENCH_INSTANTIATE

}  // namespace rovbench
