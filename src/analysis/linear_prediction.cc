#include "rovbench/analysis/linear_prediction.h"

#include <fmt/format.h>

#include <cstddef>
#include <limits>

#include "rovbench/analysis/time_response.h"
#include "rovbench/common/errors.h"

namespace rovbench {

void RequireBookOperatingPointStates(const std::set<std::string>& names, const std::string& context) {
  for (const std::string& name : names) {
    if (name != "u" && name != "v" && name != "w" && name != "r" && name != "psi") {
      throw InputError(
          fmt::format("{}: the book's frozen model takes u, v, w, r and psi, not '{}'", context, name));
    }
  }
}

std::vector<std::string> StatesOutsideBookPlane(BookPlane plane, const std::set<std::string>& names) {
  std::vector<std::string> outside;
  for (const std::string& name : names) {
    const bool seen = plane == BookPlane::Vertical ? name != "v" && name != "r" : name != "w";
    if (!seen) outside.push_back(name);
  }
  return outside;
}

BookOperatingPoint BookOperatingPointOf(const Vec12& x0) { return {x0(6), x0(7), x0(8), x0(11), x0(5)}; }

LinearPrediction BookLinearPrediction(const Model& model, BookPlane plane, int states, const Vec12& x0) {
  if (states != 6 && states != 12) {
    throw InputError(fmt::format("the book's frozen models have 6 or 12 states, not {}", states));
  }
  const BookOperatingPoint op = BookOperatingPointOf(x0);
  LinearPrediction p;
  p.x0 = x0;
  if (states == 6) {
    p.ss = BookVelocityModel(model, plane, op);
    for (int i = 0; i < 6; ++i) p.full_index.push_back(6 + i);
    p.x_lin0 = x0.tail<6>();
  } else {
    // The book orders Eq. 1.102's state velocities first.
    p.ss = BookPlaneModel(model, plane, op);
    for (int i = 0; i < 6; ++i) p.full_index.push_back(6 + i);
    for (int i = 0; i < 6; ++i) p.full_index.push_back(i);
    p.x_lin0.resize(12);
    p.x_lin0 << x0.tail<6>(), x0.head<6>();
  }
  p.affine = VecX::Zero(p.ss.state_count());
  p.u0 = VecX::Zero(model.thrust_map.cols());
  return p;
}

LinearPrediction ExactLinearPrediction(const Model& model, const Vec12& x0, const VecX& u0) {
  LinearPrediction p;
  p.ss = LinearizeFull(model, x0, u0);
  for (int i = 0; i < 12; ++i) p.full_index.push_back(i);
  p.affine = StateDerivative<double>(model, x0, Vec6(model.thrust_map * u0), Vec3::Zero());
  p.deviation = true;
  p.x0 = x0;
  p.x_lin0 = VecX::Zero(p.ss.state_count());
  p.u0 = u0;
  return p;
}

LinearPrediction ExactLinearPrediction(const ReducedModel& rm, const Vec12& x0, const VecX& u0) {
  const VecX xr = RestrictState(rm, x0);
  LinearPrediction p;
  p.ss = LinearizeReduced(rm, xr, u0);
  p.full_index = FullStateIndex(rm);
  p.affine = ReducedDerivative(rm, xr, VecX(rm.thrust_map * u0));
  p.deviation = true;
  p.x0 = x0;
  p.x_lin0 = VecX::Zero(p.ss.state_count());
  p.u0 = u0;
  return p;
}

MatX PredictFullState(const LinearPrediction& p, const VecX& u, const VecX& t) {
  if (u.size() != p.ss.input_count()) {
    throw InputError(
        fmt::format("linear prediction: {} commands for a model of {} inputs", u.size(), p.ss.input_count()));
  }
  const MatX lin = LinearStateResponse(p.ss, p.x_lin0, p.deviation ? VecX(u - p.u0) : u, p.affine, t);
  MatX full = MatX::Constant(12, t.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < p.full_index.size(); ++i) {
    full.row(p.full_index[i]) = lin.row(static_cast<Eigen::Index>(i));
    if (p.deviation) full.row(p.full_index[i]).array() += p.x0(p.full_index[i]);
  }
  return full;
}

}  // namespace rovbench
