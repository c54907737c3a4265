// A controller plugin for plugin_test.cc, built as a MODULE library the way a user builds one out
// of tree: it links rovbench::control and defines its entry points with ROVBENCH_PLUGIN.
// It registers "test-hold", and with ROVBENCH_TEST_PLUGIN_DUPLICATE set also "pid-p", a built-in's
// name, so that the test sees a registration fail.
#include <cstdlib>
#include <memory>

#include "rovbench/bridge/plugin.h"
#include "rovbench/model/dynamics.h"

namespace {

// Holds the reference pose: tau = Kp R^T e_pos (body frame) and Kp e_angles, minus Kd nu.
class HoldController : public rovbench::Controller {
 public:
  HoldController(const rovbench::Vec6& kp, const rovbench::Vec6& kd) : kp_(kp), kd_(kd) {}
  std::string name() const override { return "test-hold"; }
  void Reset() override {}
  rovbench::Vec6 Update(double, double, const rovbench::Vec12& x, const rovbench::Reference& ref) override {
    const rovbench::Vec6 e = rovbench::PoseError(ref.eta, x.head<6>());
    const rovbench::Vec3 euler = x.segment<3>(3);
    rovbench::Vec6 e_body;
    e_body << rovbench::RotationBodyToNed(euler).transpose() * e.head<3>(), e.tail<3>();
    return kp_.cwiseProduct(e_body) - kd_.cwiseProduct(x.tail<6>());
  }

 private:
  rovbench::Vec6 kp_, kd_;
};

rovbench::ControllerType HoldType() {
  rovbench::ControllerType t;
  t.name = "test-hold";
  t.presets = {"default"};
  t.gains = {{"kp", "N/m, N m/rad", 6}, {"kd", "N s/m, N m s/rad", 6}};
  t.make = [](const rovbench::ControllerSpec& spec, const rovbench::Model&) {
    rovbench::Vec6 kp, kd;
    kp << 40, 40, 40, 20, 20, 20;
    kd << 120, 120, 120, 20, 20, 20;
    // The factory has checked names and sizes: a value is 1 entry (every axis) or 6.
    for (const auto& [gain, value] : spec.gains) {
      rovbench::Vec6& g = gain == "kp" ? kp : kd;
      g = value.size() == 1 ? rovbench::Vec6::Constant(value(0)) : rovbench::Vec6(value);
    }
    return std::make_unique<HoldController>(kp, kd);
  };
  return t;
}

void Register(rovbench::ControllerRegistrar& registrar) {
  registrar.Add(HoldType());
  if (std::getenv("ROVBENCH_TEST_PLUGIN_DUPLICATE") != nullptr) {
    rovbench::ControllerType dup = HoldType();
    dup.name = "pid-p";
    registrar.Add(std::move(dup));
  }
}

}  // namespace

ROVBENCH_PLUGIN(Register);
