#include "rovbench/sim/plant.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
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

const char* FaultKindName(ThrusterFault::Kind k) {
  switch (k) {
    case ThrusterFault::Kind::Lost:
      return "lost";
    case ThrusterFault::Kind::Stuck:
      return "stuck";
    case ThrusterFault::Kind::Degraded:
      return "degraded";
  }
  return "?";
}

void ValidateFaults(const std::vector<ThrusterFault>& faults, int n, const std::string& source) {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const ThrusterFault& f = faults[i];
    const std::string at = fmt::format("{}: faults[{}]", source, i + 1);
    if (f.thruster < 0 || f.thruster >= n) {
      throw InputError(fmt::format("{}.thruster: must be from 1 to {} (the vehicle's thrusters), got {}", at,
                                   n, f.thruster + 1));
    }
    if (!std::isfinite(f.at_s) || f.at_s < 0.0)
      throw InputError(fmt::format("{}.at_s: must be finite and >= 0, got {} [s]", at, f.at_s));
    if (f.kind == ThrusterFault::Kind::Degraded && !(f.factor >= 0.0 && f.factor <= 1.0))
      throw InputError(fmt::format("{}.factor: must be in [0, 1], got {}", at, f.factor));
  }
}

Plant::Plant(const Model& model, const Environment& environment)
    : model_(model),
      env_(environment),
      fixed_disturbance_(environment.disturbance.FixedInBody()),
      command_(VecX::Zero(model.vehicle.thruster_count())),
      saturated_(VecX::Zero(model.vehicle.thruster_count())),
      current_(environment.current_ned_m_s, environment.current_variation) {
  if (environment.tether) {
    tether_.emplace(*environment.tether, "scenario");
    layout_.tether = tether_->state_size();
    node_current_.assign(static_cast<std::size_t>(tether_->nodes()), Vec3::Zero());
  }
  ideal_ = model.ideal_thrusters && !environment.current_variation.Active() && !tether_;
  // The book's plant allocates nothing beyond its commands (BM_Rk4Step builds a plant per step);
  // the general path's per-thruster workspace is made when it is first needed.
  if (!ideal_ || !model.vehicle.thruster_models.empty()) MakeGeneralWorkspace();
  HoldCommands(command_);
}

void Plant::MakeGeneralWorkspace() {
  if (!state_index_.empty()) return;
  const int n = model_.vehicle.thruster_count();
  state_index_.assign(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n && !model_.vehicle.thruster_models.empty(); ++i) {
    if (model_.vehicle.thruster_models[static_cast<std::size_t>(i)].HasState()) {
      state_index_[static_cast<std::size_t>(i)] = layout_.thruster_offset() + layout_.thrusters++;
    }
  }
  steady_ = VecX::Zero(n);
  fault_gain_ = VecX::Ones(n);
  stuck_.assign(static_cast<std::size_t>(n), 0);
  stuck_thrust_ = VecX::Zero(n);
  thrust_scratch_ = VecX::Zero(n);
}

OdeState Plant::InitialState(const Vec12& rigid_body) const {
  OdeState x(static_cast<std::size_t>(layout_.size()), 0.0);
  Eigen::Map<Vec12>(x.data()) = rigid_body;
  for (std::size_t i = 0; i < state_index_.size(); ++i) {
    if (state_index_[i] < 0) continue;
    const ThrusterModel& m = model_.vehicle.thruster_models[i];
    x[static_cast<std::size_t>(state_index_[i])] =
        ThrusterStateForThrust(m, SteadyThrust(m, model_.vehicle.thruster_gain, 0.0));
  }
  if (tether_) {
    const Mat3 R = RotationBodyToNed<double>(Vec3(rigid_body.segment<3>(3)));
    const Vec3 attach = rigid_body.head<3>() + R * env_.tether->attachment_body_m;
    tether_->InitialState(0.0, attach, x.data() + layout_.tether_offset());
  }
  return x;
}

double Plant::StableStep() const {
  return tether_ ? tether_->StableStep() : std::numeric_limits<double>::infinity();
}

namespace {
// The attachment point's position and velocity in NED: p + R r_a and R (v + w x r_a).
void Attachment(const Vec12& x, const Vec3& r_a, const Mat3& R, Vec3* pos, Vec3* vel) {
  *pos = x.head<3>() + R * r_a;
  *vel = R * (x.segment<3>(6) + x.segment<3>(9).cross(r_a));
}
}  // namespace

Vec3 Plant::TetherForce(const OdeState& xs, double t) const {
  if (!tether_) return Vec3::Zero();
  const Vec12 x = Eigen::Map<const Vec12>(xs.data());
  const Mat3 R = RotationBodyToNed<double>(Vec3(x.segment<3>(3)));
  Vec3 pos, vel, force;
  Attachment(x, env_.tether->attachment_body_m, R, &pos, &vel);
  std::vector<double> scratch(static_cast<std::size_t>(tether_->state_size()));
  tether_->Derivative(t, xs.data() + layout_.tether_offset(), scratch.data(), pos, vel, nullptr, &force);
  force.z() += tether_->VehicleEndHalfWeight();
  return force;
}

void Plant::SteadyFromSaturated() {
  const Vehicle& v = model_.vehicle;
  if (v.thruster_models.empty()) {
    steady_ = v.thruster_gain * saturated_;
    return;
  }
  for (Eigen::Index i = 0; i < saturated_.size(); ++i)
    steady_(i) = SteadyThrust(v.thruster_models[static_cast<std::size_t>(i)], v.thruster_gain, saturated_(i));
}

void Plant::HoldCommands(const VecX& command_V) {
  schedule_ = nullptr;
  thrust_ = ThrusterWrench(model_, command_V, &saturated_);
  if (!ideal_) SteadyFromSaturated();
  // A fixed disturbance does not depend on t or eta; any time gives it.
  if (fixed_disturbance_) held_ = thrust_ + env_.disturbance.At(0.0);
}

void Plant::FollowSchedule(const InputSchedule& schedule, double start, double end) {
  schedule_ = &schedule;
  segment_start_ = start;
  segment_end_ = end;
}

void Plant::ApplyFault(const ThrusterFault& f, const OdeState& x) {
  MakeGeneralWorkspace();
  const auto i = static_cast<std::size_t>(f.thruster);
  if (f.kind == ThrusterFault::Kind::Stuck) {
    ThrustInto(x.data(), &thrust_scratch_);
    stuck_thrust_(f.thruster) = thrust_scratch_(f.thruster);
  }
  stuck_[i] = f.kind == ThrusterFault::Kind::Stuck ? 1 : 0;
  fault_gain_(f.thruster) = f.kind == ThrusterFault::Kind::Lost       ? 0.0
                            : f.kind == ThrusterFault::Kind::Degraded ? f.factor
                                                                      : 1.0;
  if (ideal_) {
    ideal_ = false;
    SteadyFromSaturated();
  }
}

void Plant::ThrustInto(const double* x, VecX* out) const {
  const auto n = static_cast<Eigen::Index>(state_index_.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (stuck_[s]) {
      (*out)(i) = stuck_thrust_(i);
      continue;
    }
    const double f = state_index_[s] < 0
                         ? steady_(i)
                         : ThrustFromState(model_.vehicle.thruster_models[s], x[state_index_[s]]);
    (*out)(i) = fault_gain_(i) * f;
  }
}

void Plant::Thrust(const OdeState& x, VecX* thrust_N) const {
  thrust_N->resize(model_.vehicle.thruster_count());
  if (ideal_) {
    *thrust_N = model_.vehicle.thruster_gain * saturated_;
    return;
  }
  ThrustInto(x.data(), thrust_N);
}

std::vector<std::string> Plant::ExtensionStateNames() const {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < state_index_.size(); ++i) {
    if (state_index_[i] < 0) continue;
    const bool prop = model_.vehicle.thruster_models[i].kind == ThrusterModel::Kind::Propeller;
    names.push_back(prop ? fmt::format("n{}_rad_s", i + 1) : fmt::format("thrust{}_N", i + 1));
  }
  for (int k = 0; tether_ && k < tether_->nodes(); ++k) {
    for (const char* c : {"x", "y", "z", "vx", "vy", "vz"})
      names.push_back(fmt::format("tether{}_{}", k + 1, c));
  }
  return names;
}

void Plant::operator()(const OdeState& xs, OdeState& dxdt, double t) {
  ++evaluations_;
  const Eigen::Map<const Vec12> x(xs.data());
  CheckEulerSingularity(model_, t, x(4));
  if (ideal_) {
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
    return;
  }
  // The general plant: thruster models, faults, a varying current.
  const double td = schedule_ != nullptr ? std::clamp(t, segment_start_, segment_end_) : t;
  if (schedule_ != nullptr) {
    schedule_->AtInSegment(t, segment_start_, segment_end_, &command_);
    saturated_ = command_.cwiseMax(model_.vehicle.command_min_V).cwiseMin(model_.vehicle.command_max_V);
    SteadyFromSaturated();
  }
  ThrustInto(xs.data(), &thrust_scratch_);
  for (std::size_t i = 0; i < state_index_.size(); ++i) {
    const int k = state_index_[i];
    if (k < 0) continue;
    // A stuck or lost thruster's state stops where it is; a degraded one runs on (its output is
    // scaled, not its drive).
    const bool frozen = stuck_[i] || fault_gain_(static_cast<Eigen::Index>(i)) == 0.0;
    dxdt[static_cast<std::size_t>(k)] =
        frozen ? 0.0
               : ThrusterStateRate(model_.vehicle.thruster_models[i], xs[static_cast<std::size_t>(k)],
                                   steady_(static_cast<Eigen::Index>(i)));
  }
  Vec6 tau = model_.vehicle.thruster_matrix * thrust_scratch_;
  tau += fixed_disturbance_ ? env_.disturbance.At(0.0)
                            : DisturbanceBodyWrench(env_.disturbance, td, x.head<6>());
  Vec3 vc = env_.current_ned_m_s, vc_dot = Vec3::Zero();
  if (env_.current_variation.Active()) {
    // z_dot = third row of R(eta) nu_1.
    const double ph = x(3), th = x(4);
    const double z_dot =
        -std::sin(th) * x(6) + std::cos(th) * std::sin(ph) * x(7) + std::cos(th) * std::cos(ph) * x(8);
    current_.At(t, x(2), z_dot, &vc, &vc_dot);
  }
  if (tether_) {
    // The cable's nodes see the current at their own depth (its rate is neglected there,
    // docs/tether.md); the tension at the attachment point enters as a body wrench
    // [R' F; r_a x R' F], with the wet weight of the half segment that hangs on the vehicle.
    const Vec12 xr(x);
    const Mat3 R = RotationBodyToNed<double>(Vec3(xr.segment<3>(3)));
    const Vec3& r_a = env_.tether->attachment_body_m;
    Vec3 pos, vel, force;
    Attachment(xr, r_a, R, &pos, &vel);
    const double* nodes = xs.data() + layout_.tether_offset();
    for (int k = 0; k < tether_->nodes(); ++k) {
      Vec3& c = node_current_[static_cast<std::size_t>(k)];
      if (env_.current_variation.Active()) {
        Vec3 rate;
        current_.At(t, nodes[6 * k + 2], 0.0, &c, &rate);
      } else {
        c = env_.current_ned_m_s;
      }
    }
    tether_->Derivative(t, nodes, dxdt.data() + layout_.tether_offset(), pos, vel, node_current_.data(),
                        &force);
    force.z() += tether_->VehicleEndHalfWeight();
    const Vec3 f_body = R.transpose() * force;
    tau.head<3>() += f_body;
    tau.tail<3>() += r_a.cross(f_body);
  }
  Eigen::Map<Vec12>(dxdt.data()) = StateDerivative<double>(model_, Vec12(x), tau, vc, vc_dot);
}

void Plant::CheckFinite(const OdeState& x, double t) const {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      std::string name;
      if (i < 12) {
        name = kStateNames[i];
      } else {
        const auto names = ExtensionStateNames();
        name = i - 12 < names.size() ? names[i - 12] : fmt::format("extension state {}", i - 12 + 1);
      }
      throw RunError(fmt::format("the state became non-finite at t = {:.6g} s ({} = {})", t, name, x[i]));
    }
  }
}

}  // namespace rovbench
