#include "rovbench/sim/plant.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "rovbench/common/errors.h"

namespace rovbench {

void CheckEulerSingularity(const Model& model, double t, double theta) {
  // |theta| below pi/2 - margin settles the common case with one compare; only beyond it is the
  // cosine needed (theta may have wrapped past +-pi).
  constexpr double kThetaSafe = std::numbers::pi / 2.0 - kEulerMarginRad;
  if (std::abs(theta) >= kThetaSafe && std::abs(std::cos(theta)) < model.euler_margin_cos) {
    throw RunError(fmt::format(
        "Euler kinematics singular at t = {:.6g} s: theta = {:.6g} rad ({:.4g} deg) is within {:g} rad of "
        "+-90 deg",
        t, theta, theta * 180.0 / std::numbers::pi, kEulerMarginRad));
  }
}

Vec6 DisturbanceBodyWrench(const Disturbance& d, double t, const Vec6& eta) {
  const Vec6 w = d.At(t);
  if (d.frame == Disturbance::Frame::Body || d.kind == Disturbance::Kind::None) return w;
  const Mat3 Rt = RotationBodyToNed<double>(eta.tail<3>()).transpose();
  Vec6 b;
  b.head<3>() = Rt * w.head<3>();
  b.tail<3>() = Rt * w.tail<3>();
  return b;
}

Plant::Plant(const Model& model, const Environment& environment)
    : model_(model),
      env_(environment),
      fixed_disturbance_(environment.disturbance.FixedInBody()),
      command_(VecX::Zero(model.vehicle.thruster_count())),
      saturated_(VecX::Zero(model.vehicle.thruster_count())) {
  HoldCommands(command_);
}

OdeState Plant::InitialState(const Vec12& rigid_body) const {
  OdeState x(static_cast<std::size_t>(layout_.size()), 0.0);
  Eigen::Map<Vec12>(x.data()) = rigid_body;
  return x;
}

void Plant::HoldCommands(const VecX& command_V) {
  schedule_ = nullptr;
  thrust_ = ThrusterWrench(model_, command_V, &saturated_);
  // A fixed disturbance does not depend on t or eta; any time gives it.
  if (fixed_disturbance_) held_ = thrust_ + env_.disturbance.At(0.0);
}

void Plant::FollowSchedule(const InputSchedule& schedule, double start, double end) {
  schedule_ = &schedule;
  segment_start_ = start;
  segment_end_ = end;
}

void Plant::operator()(const OdeState& xs, OdeState& dxdt, double t) {
  ++evaluations_;
  const Eigen::Map<const Vec12> x(xs.data());
  CheckEulerSingularity(model_, t, x(4));
  Vec6 tau;
  if (schedule_ != nullptr) {
    schedule_->AtInSegment(t, segment_start_, segment_end_, &command_);
    tau = ThrusterWrench(model_, command_, &saturated_) +
          DisturbanceBodyWrench(env_.disturbance, std::clamp(t, segment_start_, segment_end_), x.head<6>());
  } else if (fixed_disturbance_) {
    tau = held_;
  } else {
    tau = thrust_ + DisturbanceBodyWrench(env_.disturbance, t, x.head<6>());
  }
  Eigen::Map<Vec12>(dxdt.data()) = StateDerivative<double>(model_, Vec12(x), tau, env_.current_ned_m_s);
}

void Plant::CheckFinite(const OdeState& x, double t) const {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      const std::string name =
          i < 12 ? std::string(kStateNames[i]) : fmt::format("extension state {}", i - 12 + 1);
      throw RunError(fmt::format("the state became non-finite at t = {:.6g} s ({} = {})", t, name, x[i]));
    }
  }
}

}  // namespace rovbench
