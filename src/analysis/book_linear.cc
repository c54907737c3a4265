#include "rovbench/analysis/book_linear.h"

namespace rovbench {

Mat6 BookCoriolisLinear(const Model& model, double u_o, double w_o) {
  const double mu = model.M(0, 0);  // m - X_udot
  const double mw = model.M(2, 2);  // m - Z_wdot
  Mat6 c = Mat6::Zero();
  c(0, 4) = mw * w_o;
  c(1, 3) = -mw * w_o;
  c(1, 5) = mu * u_o;
  c(2, 4) = -mu * u_o;
  c(3, 1) = mw * w_o;
  c(4, 0) = -mw * w_o;
  c(4, 2) = mu * u_o;
  c(5, 1) = -mu * u_o;
  return c;
}

StateSpace BookVelocityModel(const Model& model, double u_o, double w_o) {
  StateSpace ss;
  ss.A = -model.M_inv * (BookCoriolisLinear(model, u_o, w_o) + model.vehicle.linear_damping);
  ss.B = model.M_inv * model.thrust_map;
  ss.C = MatX::Identity(6, 6);
  ss.D = MatX::Zero(6, ss.B.cols());
  ss.states = {"u", "v", "w", "p", "q", "r"};
  ss.outputs = ss.states;
  for (Eigen::Index i = 0; i < ss.B.cols(); ++i) ss.inputs.push_back("u" + std::to_string(i + 1));
  return ss;
}

}  // namespace rovbench
