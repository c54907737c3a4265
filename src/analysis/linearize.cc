#include "rovbench/analysis/linearize.h"

#include <fmt/format.h>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
using VecAD = Eigen::Matrix<AD, Eigen::Dynamic, 1>;

std::vector<std::string> InputNames(int n) {
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) names.push_back(fmt::format("u{}", i + 1));
  return names;
}

void FillIdentityOutputs(StateSpace* ss) {
  ss->C = MatX::Identity(ss->A.rows(), ss->A.rows());
  ss->D = MatX::Zero(ss->A.rows(), ss->B.cols());
  ss->outputs = ss->states;
}

// Restoring forces linearised at phi = theta = 0 (Eq. 1.99 in general form): columns phi, theta.
Mat6 RestoringJacobianUpright(const Vehicle& v) {
  const double W = v.weight_N, B = v.buoyancy_N;
  const double xm = v.r_g_m.x() * W - v.r_b_m.x() * B;
  const double ym = v.r_g_m.y() * W - v.r_b_m.y() * B;
  const double zm = v.r_g_m.z() * W - v.r_b_m.z() * B;
  Mat6 g = Mat6::Zero();
  g(0, 4) = W - B;
  g(1, 3) = -(W - B);
  g(3, 3) = zm;
  g(4, 4) = zm;
  g(5, 3) = -xm;
  g(5, 4) = -ym;
  // d/dtheta of -ym c(theta) c(phi) and xm c(theta) c(phi) vanish at the upright attitude.
  return g;
}

// The derivative vector of an AutoDiff result; empty when the value did not depend on any input.
Eigen::RowVectorXd Gradient(const AD& a, int nz) {
  if (a.derivatives().size() == 0) return Eigen::RowVectorXd::Zero(nz);
  return a.derivatives().transpose();
}

void RequireSize(const VecX& v, Eigen::Index n, const char* what) {
  if (v.size() != n) throw InputError(fmt::format("{}: expected {} values, got {}", what, n, v.size()));
  if (!v.allFinite()) throw InputError(fmt::format("{}: contains a non-finite value", what));
}

}  // namespace

Mat6 BookFrozenCoriolis(const Model& model, BookPlane plane, const BookOperatingPoint& op) {
  Vec6 nu = Vec6::Zero();
  nu(0) = op.u_o;
  if (plane == BookPlane::Vertical) {
    nu(2) = op.w_o;
  } else {
    nu(1) = op.v_o;
    nu(5) = op.r_o;
  }
  return CoriolisMatrix<double>(model.M, nu);
}

StateSpace BookVelocityModel(const Model& model, BookPlane plane, const BookOperatingPoint& op) {
  StateSpace ss;
  ss.A = -model.M_inv * (BookFrozenCoriolis(model, plane, op) + model.vehicle.linear_damping);
  ss.B = model.M_inv * model.thrust_map;
  ss.states = {"u", "v", "w", "p", "q", "r"};
  ss.inputs = InputNames(static_cast<int>(ss.B.cols()));
  FillIdentityOutputs(&ss);
  return ss;
}

StateSpace BookPlaneModel(const Model& model, BookPlane plane, const BookOperatingPoint& op) {
  const StateSpace vel = BookVelocityModel(model, plane, op);
  const auto n = vel.B.cols();
  StateSpace ss;
  ss.A = MatX::Zero(12, 12);
  ss.A.topLeftCorner(6, 6) = vel.A;
  ss.A.topRightCorner(6, 6) = -model.M_inv * RestoringJacobianUpright(model.vehicle);
  Vec6 eta_o = Vec6::Zero();
  eta_o(5) = op.psi_o;
  ss.A.bottomLeftCorner(6, 6) = KinematicsMatrix<double>(eta_o);  // Eq. 1.100; J* = 0
  ss.B = MatX::Zero(12, n);
  ss.B.topRows(6) = vel.B;
  ss.states.assign(kVelocityNames, kVelocityNames + 6);  // nu first here (Eq. 1.98), then eta
  ss.states.insert(ss.states.end(), kPoseNames, kPoseNames + 6);
  ss.inputs = vel.inputs;
  FillIdentityOutputs(&ss);
  return ss;
}

StateSpace LinearizeFull(const Model& model, const Vec12& x0, const VecX& u0, const Vec3& current_ned) {
  const int n = model.vehicle.thruster_count();
  RequireSize(u0, n, "inputs");
  if (!x0.allFinite()) throw InputError("operating point: contains a non-finite value");
  if (std::abs(std::cos(x0(4))) < model.euler_margin_cos) {
    throw InputError(fmt::format("operating point: theta = {} rad is at the Euler-angle singularity", x0(4)));
  }
  const int nz = 12 + n;  // derivative directions: the states, then the inputs
  Vec12T<AD> x;
  for (int i = 0; i < 12; ++i) x(i) = AD(x0(i), nz, i);
  VecAD u(n);
  for (int j = 0; j < n; ++j) u(j) = AD(u0(j), nz, 12 + j);
  const Vec6T<AD> tau = model.thrust_map.cast<AD>() * u;
  const Vec12T<AD> f = StateDerivative<AD>(model, x, tau, current_ned);
  StateSpace ss;
  ss.A.resize(12, 12);
  ss.B.resize(12, n);
  for (int i = 0; i < 12; ++i) {
    const Eigen::RowVectorXd g = Gradient(f(i), nz);
    ss.A.row(i) = g.head(12);
    ss.B.row(i) = g.tail(n);
  }
  ss.states.assign(std::begin(kStateNames), std::end(kStateNames));
  ss.inputs = InputNames(n);
  FillIdentityOutputs(&ss);
  return ss;
}

StateSpace LinearizeReduced(const ReducedModel& rm, const VecX& x0, const VecX& u0) {
  const int k = rm.dof_count();
  const int n = static_cast<int>(rm.thrust_map.cols());
  RequireSize(x0, 2 * k, "operating point");
  RequireSize(u0, n, "inputs");
  const int nz = 2 * k + n;
  VecAD x(2 * k), u(n);
  for (int i = 0; i < 2 * k; ++i) x(i) = AD(x0(i), nz, i);
  for (int j = 0; j < n; ++j) u(j) = AD(u0(j), nz, 2 * k + j);
  const VecAD tau = rm.thrust_map.cast<AD>() * u;
  const VecAD f = ReducedDerivative<AD>(rm, x, tau);
  StateSpace ss;
  ss.A.resize(2 * k, 2 * k);
  ss.B.resize(2 * k, n);
  for (int i = 0; i < 2 * k; ++i) {
    const Eigen::RowVectorXd g = Gradient(f(i), nz);
    ss.A.row(i) = g.head(2 * k);
    ss.B.row(i) = g.tail(n);
  }
  ss.states = rm.state_names;
  ss.inputs = InputNames(n);
  FillIdentityOutputs(&ss);
  return ss;
}

}  // namespace rovbench
