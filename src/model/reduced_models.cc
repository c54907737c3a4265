#include "rovbench/model/reduced_models.h"

#include <fmt/format.h>
#include <Eigen/LU>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>

#include "rovbench/common/errors.h"

namespace rovbench {

ReducedModel MakeReducedModel(const Model& full, Plane plane) {
  ReducedModel rm;
  rm.plane = plane;
  rm.full = &full;
  switch (plane) {
    case Plane::StationKeeping:
      rm.name = "station-keeping";
      rm.dofs = {0, 1, 2, 5};
      break;
    case Plane::Horizontal:
      rm.name = "horizontal";
      rm.dofs = {0, 1, 5};
      break;
    case Plane::Vertical:
      rm.name = "vertical";
      rm.dofs = {0, 2, 4};
      break;
  }
  const int k = rm.dof_count();
  for (int i : rm.dofs) rm.state_names.emplace_back(kStateNames[i]);
  for (int i : rm.dofs) rm.state_names.emplace_back(kStateNames[6 + i]);
  rm.M.resize(k, k);
  rm.thrust_map.resize(k, full.thrust_map.cols());
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) rm.M(a, b) = full.M(rm.dofs[a], rm.dofs[b]);
    rm.thrust_map.row(a) = full.thrust_map.row(rm.dofs[a]);
  }
  rm.M_inv = rm.M.inverse();
  return rm;
}

Plane ParsePlane(const std::string& name) {
  if (name == "station-keeping") return Plane::StationKeeping;
  if (name == "horizontal") return Plane::Horizontal;
  if (name == "vertical") return Plane::Vertical;
  throw InputError(fmt::format("'{}' is not a reduced model (station-keeping, horizontal, vertical)", name));
}

Vec12 EmbedState(const ReducedModel& rm, const VecX& xr) {
  const int k = rm.dof_count();
  Vec12 x = Vec12::Zero();
  for (int a = 0; a < k; ++a) {
    x(rm.dofs[a]) = xr(a);
    x(6 + rm.dofs[a]) = xr(k + a);
  }
  return x;
}

VecX RestrictState(const ReducedModel& rm, const Vec12& x) {
  const int k = rm.dof_count();
  VecX xr(2 * k);
  for (int a = 0; a < k; ++a) {
    xr(a) = x(rm.dofs[a]);
    xr(k + a) = x(6 + rm.dofs[a]);
  }
  return xr;
}

std::vector<int> FullStateIndex(const ReducedModel& rm) {
  std::vector<int> index;
  for (int d : rm.dofs) index.push_back(d);
  for (int d : rm.dofs) index.push_back(6 + d);
  return index;
}

void RequireReducedStates(const ReducedModel& rm, const std::set<std::string>& names,
                          const std::string& context) {
  for (const std::string& name : names) {
    if (std::find(rm.state_names.begin(), rm.state_names.end(), name) == rm.state_names.end()) {
      throw InputError(fmt::format("{}: '{}' is not a state of the {} model ({})", context, name, rm.name,
                                   fmt::join(rm.state_names, ", ")));
    }
  }
}

namespace {
// A zero of the same kind as `like`: for AutoDiff, with a zero derivative vector of the same
// size, because Eigen's AutoDiffScalar cannot add derivative vectors of different sizes.
inline double ZeroLike(double) { return 0.0; }
template <typename D>
Eigen::AutoDiffScalar<D> ZeroLike(const Eigen::AutoDiffScalar<D>& like) {
  return Eigen::AutoDiffScalar<D>(0.0, D::Zero(like.derivatives().size()));
}
}  // namespace

template <typename S>
Eigen::Matrix<S, Eigen::Dynamic, 1> ReducedDerivative(const ReducedModel& rm,
                                                      const Eigen::Matrix<S, Eigen::Dynamic, 1>& xr,
                                                      const Eigen::Matrix<S, Eigen::Dynamic, 1>& tau_r) {
  using VecS = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int k = rm.dof_count();
  const S zero = ZeroLike(xr(0));
  Vec12T<S> x = Vec12T<S>::Constant(zero);
  Vec6T<S> tau = Vec6T<S>::Constant(zero);
  for (int a = 0; a < k; ++a) {
    x(rm.dofs[a]) = xr(a);
    x(6 + rm.dofs[a]) = xr(k + a);
    tau(rm.dofs[a]) = tau_r(a);
  }
  const Vec6T<S> f = GeneralizedForces<S>(*rm.full, x, tau, Vec3::Zero());
  const Vec6T<S> eta_dot = KinematicsMatrix<S>(Vec6T<S>(x.template head<6>())) * x.template tail<6>();
  VecS fr(k), xdot(2 * k);
  for (int a = 0; a < k; ++a) {
    fr(a) = f(rm.dofs[a]);
    xdot(a) = eta_dot(rm.dofs[a]);
  }
  xdot.tail(k) = rm.M_inv.cast<S>() * fr;
  return xdot;
}

template VecX ReducedDerivative<double>(const ReducedModel&, const VecX&, const VecX&);
using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
template Eigen::Matrix<AD, Eigen::Dynamic, 1> ReducedDerivative<AD>(
    const ReducedModel&, const Eigen::Matrix<AD, Eigen::Dynamic, 1>&,
    const Eigen::Matrix<AD, Eigen::Dynamic, 1>&);

}  // namespace rovbench
