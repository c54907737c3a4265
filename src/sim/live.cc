#include "rovbench/sim/live.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"

namespace rovbench {

LiveSimulation::LiveSimulation(const Model& model, std::unique_ptr<Controller> controller,
                               const LiveOptions& options)
    : model_(&model),
      controller_(std::move(controller)),
      options_(options),
      allocator_(model, options.allocation, options.allocation_weights),
      plant_(model, options_.environment),
      x_(options.initial_state),
      command_(VecX::Zero(model.vehicle.thruster_count())) {
  if (!(options.control_period_s > 0.0) || !std::isfinite(options.control_period_s)) {
    throw InputError(fmt::format("control period: must be positive, got {}", options.control_period_s));
  }
  if (!(options.deadman_s > 0.0))
    throw InputError(fmt::format("dead-man time: must be positive, got {}", options.deadman_s));
  if (!options.initial_state.allFinite()) throw InputError("initial state: contains a non-finite number");
  if (options.initial_setpoint && !options.initial_setpoint->allFinite()) {
    throw InputError("initial set-point: contains a non-finite number");
  }
  if (!options.setpoint_speed.allFinite() || (options.setpoint_speed.array() < 0.0).any()) {
    throw InputError("set-point speed: must be finite and non-negative");
  }
  // Full axis in DOF i: the pure wrench along e_i scaled until the first thruster reaches its limit.
  const Vehicle& v = model.vehicle;
  for (int i = 0; i < 6; ++i) {
    const VecX u = allocator_.inverse().col(i);
    double scale = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < u.size(); ++j) {
      if (u(j) > 1e-12) scale = std::min(scale, v.command_max_V(j) / u(j));
      if (u(j) < -1e-12) scale = std::min(scale, v.command_min_V(j) / u(j));
    }
    // Only a DOF the thrusters cannot act on leaves the scale infinite; it gets no stick.
    full_axis_(i) = std::isfinite(scale) ? scale : 0.0;
  }
  Reset();
}

LiveSimulation::~LiveSimulation() = default;

std::string LiveSimulation::controller_name() const {
  return controller_ ? controller_->name() : std::string();
}

void LiveSimulation::SetAxes(const Vec6& axes) {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(axes(i)) || std::abs(axes(i)) > 1.0) {
      throw InputError(fmt::format("axes: entry {} is {}, expected a number in [-1, 1]", i + 1, axes(i)));
    }
  }
  axes_ = axes;
  direct_.resize(0);
  last_command_t_ = t_;
}

void LiveSimulation::SetThrusters(const VecX& command_V) {
  if (!manual()) throw InputError("thrusters: a controller is in charge; send axes or a set-point");
  const Vehicle& v = model_->vehicle;
  if (command_V.size() != v.thruster_count()) {
    throw InputError(
        fmt::format("thrusters: {} commands for {} thrusters", command_V.size(), v.thruster_count()));
  }
  for (Eigen::Index j = 0; j < command_V.size(); ++j) {
    if (!std::isfinite(command_V(j)))
      throw InputError(fmt::format("thrusters: command {} is not finite", j + 1));
  }
  direct_ = command_V.cwiseMax(v.command_min_V).cwiseMin(v.command_max_V);
  axes_.setZero();
  last_command_t_ = t_;
}

void LiveSimulation::SetSetpoint(const Vec6& eta_d) {
  if (manual()) throw InputError("setpoint: no controller is running (start with --controller)");
  if (!eta_d.allFinite()) throw InputError("setpoint: contains a non-finite number");
  setpoint_ = eta_d;
  for (int i = 3; i < 6; ++i) setpoint_(i) = WrapAngle(setpoint_(i));
}

void LiveSimulation::Reset() {
  t_ = 0.0;
  pending_ = 0.0;
  x_ = options_.initial_state;
  xs_ = plant_.InitialState(x_);
  command_.setZero();
  axes_.setZero();
  direct_.resize(0);
  last_command_t_ = 0.0;
  setpoint_ = options_.initial_setpoint.value_or(Vec6(options_.initial_state.head<6>()));
  last_update_t_ = -1.0;
  if (controller_) controller_->Reset();
}

VecX LiveSimulation::thrust() const { return model_->vehicle.thruster_gain * command_; }

std::optional<Vec6> LiveSimulation::setpoint() const {
  if (manual()) return std::nullopt;
  return setpoint_;
}

void LiveSimulation::Advance(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) {
    throw InputError(fmt::format("advance: {} s is not a non-negative time", seconds));
  }
  pending_ += seconds;
  const double h = options_.control_period_s;
  // A hair of slack so that round-off in the sum of many short calls does not drop a step.
  while (pending_ >= h * (1.0 - 1e-9)) {
    Step();
    pending_ -= h;
  }
}

void LiveSimulation::Step() {
  const double h = options_.control_period_s;
  if (t_ - last_command_t_ > options_.deadman_s + 1e-12) {
    axes_.setZero();
    direct_.resize(0);
  }
  Vec6 tau;
  if (controller_) {
    // The axes fly the set-point: surge and sway along its heading, heave down, yaw right.
    const double psi = setpoint_(5);
    const Vec6 rate = axes_.cwiseProduct(options_.setpoint_speed);
    setpoint_(0) += h * (std::cos(psi) * rate(0) - std::sin(psi) * rate(1));
    setpoint_(1) += h * (std::sin(psi) * rate(0) + std::cos(psi) * rate(1));
    setpoint_(2) += h * rate(2);
    for (int i = 3; i < 6; ++i) setpoint_(i) = WrapAngle(setpoint_(i) + h * rate(i));
    Reference ref;
    ref.eta = setpoint_;
    tau = controller_->Update(t_, last_update_t_ < 0.0 ? 0.0 : t_ - last_update_t_, x_, ref);
    last_update_t_ = t_;
    for (int i = 0; i < 6; ++i) {
      if (!std::isfinite(tau(i))) {
        throw RunError(
            fmt::format("controller '{}' returned a non-finite wrench at t = {:.6g} s; it was not "
                        "sent to the thrusters",
                        controller_->name(), t_));
      }
    }
  } else {
    tau = axes_.cwiseProduct(full_axis_);
  }
  if (direct_.size() > 0) {
    command_ = direct_;
  } else {
    allocator_.Allocate(tau, &allocation_);
    if (controller_) controller_->OnAllocation(allocation_);
    command_ = allocation_.command_V;
  }
  plant_.HoldCommands(command_);
  next_ = xs_;  // same size: no allocation
  if (std::isfinite(plant_.StableStep())) {
    // A tethered plant is stiff: substeps below its stable step (docs/tether.md).
    const int sub = static_cast<int>(std::ceil(h / (0.95 * plant_.StableStep())));
    rk4_.Steps(plant_, next_, t_, h / sub, sub);
  } else {
    rk4_.Step(plant_, next_, t_, h);
  }
  for (double v : next_) {
    if (!std::isfinite(v)) {
      throw RunError(
          fmt::format("the state became non-finite at t = {:.6g} s; the simulation stopped", t_ + h));
    }
  }
  xs_.swap(next_);
  x_ = Eigen::Map<const Vec12>(xs_.data());
  t_ += h;
}

}  // namespace rovbench
