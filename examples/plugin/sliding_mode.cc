// An example plugin: a sliding-mode controller (Fossen 2011, Sect. 12.5 style, in the earth frame)
// registered as the controller type "example-sliding-mode", with two presets and three gains.
//
//   s = e_dot + lambda e,            e = eta_d - eta (angles wrapped),
//   tau = J(eta)' [ K s + K_d tanh(s / phi) ] + g(eta)
//
// J maps body velocities to earth-frame rates (Eq. 1.25); its transpose takes an earth-frame force
// to the body; g(eta) cancels weight and buoyancy (Eq. 1.34). tanh instead of sign keeps the
// switching term smooth inside the boundary layer phi (chattering would excite the thrusters).
#include <cmath>
#include <memory>

#include "rovbench/bridge/plugin.h"
#include "rovbench/control/controller.h"
#include "rovbench/model/dynamics.h"

namespace {

using rovbench::Vec6;

struct Gains {
  Vec6 lambda = Vec6::Constant(0.5);                          // [1/s]
  Vec6 k = (Vec6() << 100, 100, 100, 50, 50, 50).finished();  // [N s/m, N m s/rad]
  Vec6 k_switch = Vec6::Constant(5.0);                        // [N, N m]
  double boundary = 0.1;                                      // phi [m/s, rad/s]
};

class SlidingMode : public rovbench::Controller {
 public:
  SlidingMode(const rovbench::Model& model, Gains g) : model_(model), g_(g) {}
  std::string name() const override { return "example-sliding-mode"; }
  void Reset() override {}
  Vec6 Update(double, double, const rovbench::Vec12& x, const rovbench::Reference& ref) override {
    const Vec6 eta = x.head<6>(), nu = x.tail<6>();
    const rovbench::Mat6 J = rovbench::KinematicsMatrix<double>(eta);
    const Vec6 e = rovbench::PoseError(ref.eta, eta);
    const Vec6 e_dot = ref.eta_dot - J * nu;
    const Vec6 s = e_dot + g_.lambda.cwiseProduct(e);
    const Vec6 smooth = (s / g_.boundary).array().tanh().matrix();
    const Vec6 f_earth = g_.k.cwiseProduct(s) + g_.k_switch.cwiseProduct(smooth);
    return J.transpose() * f_earth + rovbench::Restoring<double>(model_.vehicle, eta);
  }

 private:
  const rovbench::Model& model_;
  Gains g_;
};

Vec6 Gain(const rovbench::ControllerSpec& spec, const std::string& name, const Vec6& preset) {
  for (const auto& [gain, value] : spec.gains) {
    if (gain == name) return value.size() == 1 ? Vec6::Constant(value(0)) : Vec6(value);
  }
  return preset;
}

void Register(rovbench::ControllerRegistrar& r) {
  rovbench::ControllerType t;
  t.name = "example-sliding-mode";
  t.presets = {"default", "soft"};
  t.gains = {{"lambda", "1/s", 6}, {"k", "N s/m, N m s/rad", 6}, {"k_switch", "N, N m", 6}};
  t.make = [](const rovbench::ControllerSpec& spec, const rovbench::Model& model) {
    Gains g;
    if (spec.preset == "soft") {
      g.lambda *= 0.5;
      g.k *= 0.5;
    }
    g.lambda = Gain(spec, "lambda", g.lambda);
    g.k = Gain(spec, "k", g.k);
    g.k_switch = Gain(spec, "k_switch", g.k_switch);
    return std::make_unique<SlidingMode>(model, g);
  };
  r.Add(std::move(t));
}

}  // namespace

ROVBENCH_PLUGIN(Register);
