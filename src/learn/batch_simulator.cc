#include "rovbench/learn/batch_simulator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"
#include "rovbench/model/dynamics.h"

namespace rovbench {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kWrenchNames[6] = {"X (surge)", "Y (sway)",  "Z (heave)",
                                         "K (roll)",  "M (pitch)", "N (yaw)"};
// A normal draw below a physical bound rejects the whole draw (study/uncertainty.h); an episode
// draws again from the same generator, so a description that rejects nearly everything still ends.
constexpr int kMaxDraws = 100;

// std::clamp for finite x, written as min/max, which GCC may compile to minsd/maxsd.
inline double Clip(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

[[noreturn]] void Bad(const std::string& what) { throw InputError("batch simulator: " + what); }

void CheckFinite(double v, const std::string& name) {
  if (!std::isfinite(v)) Bad(fmt::format("{}: must be finite, got {}", name, v));
}
void CheckNonNegative(double v, const std::string& name) {
  if (!std::isfinite(v) || v < 0.0) Bad(fmt::format("{}: must be finite and >= 0, got {}", name, v));
}
template <typename Derived>
void CheckFinite(const Eigen::MatrixBase<Derived>& v, const std::string& name) {
  for (Eigen::Index i = 0; i < v.size(); ++i) CheckFinite(v(i), fmt::format("{}[{}]", name, i));
}
template <typename Derived>
void CheckNonNegative(const Eigen::MatrixBase<Derived>& v, const std::string& name) {
  for (Eigen::Index i = 0; i < v.size(); ++i) CheckNonNegative(v(i), fmt::format("{}[{}]", name, i));
}

// The options checked before anything is built from them (the vehicle is MakeModel's to check).
const BatchSimulatorOptions& Checked(const BatchSimulatorOptions& o) {
  if (o.num_envs < 1) Bad(fmt::format("num_envs: must be at least 1, got {}", o.num_envs));
  CheckNonNegative(o.noise_std, "noise_std");
  if (!std::isfinite(o.control_period_s) || o.control_period_s <= 0.0)
    Bad(fmt::format("control_period_s: must be positive and finite, got {}", o.control_period_s));
  if (o.max_episode_steps < 1)
    Bad(fmt::format("max_episode_steps: must be at least 1, got {}", o.max_episode_steps));
  if (!(o.tilt_limit_rad > 0.0 && o.tilt_limit_rad < std::numbers::pi / 2.0))
    Bad(fmt::format("tilt_limit_rad: must be in (0, pi/2), got {}", o.tilt_limit_rad));
  if (!(o.distance_limit_m > 0.0))  // +inf allowed: no limit
    Bad(fmt::format("distance_limit_m: must be positive (inf for none), got {}", o.distance_limit_m));
  CheckNonNegative(o.reward.position, "reward.position");
  CheckNonNegative(o.reward.attitude, "reward.attitude");
  CheckNonNegative(o.reward.velocity, "reward.velocity");
  CheckNonNegative(o.reward.action, "reward.action");
  CheckNonNegative(o.reward.termination_penalty, "reward.termination_penalty");
  CheckFinite(o.setpoint, "setpoint");
  CheckFinite(o.station_keeping.pose, "station_keeping.pose");
  CheckNonNegative(o.station_keeping.initial_offset, "station_keeping.initial_offset");
  if (o.task == LearningTask::Waypoints) {
    if (o.waypoints.poses.empty()) Bad("waypoints: the course needs at least one waypoint");
    for (std::size_t k = 0; k < o.waypoints.poses.size(); ++k)
      CheckFinite(o.waypoints.poses[k], fmt::format("waypoints[{}]", k));
  }
  if (!std::isfinite(o.waypoints.acceptance_radius_m) || o.waypoints.acceptance_radius_m <= 0.0) {
    Bad(fmt::format("waypoints.acceptance_radius_m: must be positive and finite, got {}",
                    o.waypoints.acceptance_radius_m));
  }
  ValidateEnvironment(o.environment, "batch simulator: environment");
  return o;
}

Model NominalModel(const BatchSimulatorOptions& o) {
  Model m = MakeModel(o.vehicle, "batch simulator: vehicle");
  const std::string why = UnbatchableOption(m, o.environment);
  if (!why.empty()) Bad(fmt::format("vehicle / environment: {} does not batch on SIMD lanes", why));
  // The actions set the thrust directly (BatchPlant::HoldWrench), which thruster dynamics would bypass.
  if (!m.ideal_thrusters)
    Bad("vehicle: thruster dynamics: the environments take ideal thrusters (the action is the thrust)");
  return m;
}

// Where the uncertainty is resolved and drawn: the task's nominal start and the environment.
ClosedLoopScenario NominalScenario(const BatchSimulatorOptions& o) {
  ClosedLoopScenario s;
  s.name = LearningTaskName(o.task);
  s.control_period_s = o.control_period_s;
  s.duration_s = o.control_period_s * o.max_episode_steps;
  s.environment = o.environment;
  s.initial_state.setZero();
  switch (o.task) {
    case LearningTask::StationKeeping:
      s.initial_state.head<6>() = o.station_keeping.pose;
      s.reference = ReferenceTrajectory::Setpoint(o.station_keeping.pose);
      break;
    case LearningTask::Setpoint:
      s.reference = ReferenceTrajectory::Setpoint(o.setpoint);
      break;
    case LearningTask::Waypoints:
      s.reference = ReferenceTrajectory::Setpoint(o.waypoints.poses.back());
      break;
  }
  return s;
}

}  // namespace

const char* LearningTaskName(LearningTask t) {
  switch (t) {
    case LearningTask::StationKeeping:
      return "station-keeping";
    case LearningTask::Setpoint:
      return "setpoint";
    case LearningTask::Waypoints:
      return "waypoints";
  }
  return "?";
}

LearningTask ParseLearningTask(const std::string& name, const std::string& what) {
  for (LearningTask t : {LearningTask::StationKeeping, LearningTask::Setpoint, LearningTask::Waypoints})
    if (name == LearningTaskName(t)) return t;
  throw InputError(fmt::format("{}: '{}': expected station-keeping, setpoint or waypoints", what, name));
}

const char* ObservationKindName(ObservationKind k) {
  switch (k) {
    case ObservationKind::State:
      return "state";
    case ObservationKind::NoisyState:
      return "noisy_state";
    case ObservationKind::Error:
      return "error";
  }
  return "?";
}

ObservationKind ParseObservationKind(const std::string& name, const std::string& what) {
  for (ObservationKind k : {ObservationKind::State, ObservationKind::NoisyState, ObservationKind::Error})
    if (name == ObservationKindName(k)) return k;
  throw InputError(fmt::format("{}: '{}': expected state, noisy_state or error", what, name));
}

const char* ActionKindName(ActionKind k) { return k == ActionKind::Wrench ? "wrench" : "thrusters"; }

ActionKind ParseActionKind(const std::string& name, const std::string& what) {
  if (name == "wrench") return ActionKind::Wrench;
  if (name == "thrusters") return ActionKind::Thrusters;
  throw InputError(fmt::format("{}: '{}': expected wrench or thrusters", what, name));
}

const char* TerminationName(Termination t) {
  switch (t) {
    case Termination::None:
      return "";
    case Termination::Tilt:
      return "tilt";
    case Termination::Distance:
      return "distance";
    case Termination::PlantFailure:
      return "plant_failure";
  }
  return "?";
}

WaypointTask WaypointTask::Default() {
  WaypointTask w;
  w.poses = {(Vec6() << 0, 0, 1, 0, 0, 0).finished(), (Vec6() << 4, 0, 1, 0, 0, 0).finished(),
             (Vec6() << 4, 2, 1, 0, 0, 0).finished(), (Vec6() << 0, 2, 1, 0, 0, 0).finished()};
  return w;
}

std::uint64_t BatchSimulator::EpisodeSeed(std::uint64_t seed, int env, long episode) {
  return SampleSeed(SampleSeed(seed, static_cast<std::uint64_t>(env)), static_cast<std::uint64_t>(episode));
}

BatchSimulator::BatchSimulator(BatchSimulatorOptions options)
    : options_(Checked(options)),
      nominal_(NominalModel(options_)),
      allocator_(nominal_, AllocationMethod::PseudoInverse),
      plant_(std::vector<Model>(static_cast<std::size_t>(options_.num_envs), nominal_),
             std::vector<Environment>(static_cast<std::size_t>(options_.num_envs), options_.environment)),
      nominal_scenario_(NominalScenario(options_)) {
  if (!options_.uncertainty.parameters.empty()) {
    parameters_ = ResolveUncertainty(options_.uncertainty, options_.vehicle, nominal_scenario_);
  }
  const int n = nominal_.vehicle.thruster_count();
  obs_dim_ =
      options_.observation == ObservationKind::Error && options_.task == LearningTask::Waypoints ? 13 : 12;
  act_dim_ = options_.action == ActionKind::Wrench ? 6 : n;
  obs_low_ = VecX::Constant(obs_dim_, -kInf);
  obs_high_ = VecX::Constant(obs_dim_, kInf);
  act_low_ = VecX::Constant(act_dim_, -1.0);
  act_high_ = VecX::Constant(act_dim_, 1.0);

  // For DOF j the pseudo-inverse commands s A^+ e_j for the pure wrench s e_j; the largest |s| whose
  // commands stay within the limits in both directions is what an action of +-1 asks for, so that a
  // single-DOF action is delivered as asked and the saturation only meets combined ones.
  const MatX& inv = allocator_.inverse();  // n x 6
  const VecX& lo = nominal_.vehicle.command_min_V;
  const VecX& hi = nominal_.vehicle.command_max_V;
  for (int j = 0; j < 6; ++j) {
    double s = kInf;
    for (int i = 0; i < n; ++i) {
      const double c = inv(i, j);
      if (c > 0.0) s = std::min({s, hi(i) / c, -lo(i) / c});
      if (c < 0.0) s = std::min({s, lo(i) / c, -hi(i) / c});
    }
    wrench_scale_(j) = std::isfinite(s) ? std::max(s, 0.0) : 0.0;
  }
  command_scale_pos_.resize(n);
  command_scale_neg_.resize(n);
  command_offset_.resize(n);
  for (int i = 0; i < n; ++i) {
    if (lo(i) <= 0.0 && hi(i) >= 0.0) {
      command_offset_(i) = 0.0;
      command_scale_pos_(i) = hi(i);
      command_scale_neg_(i) = -lo(i);
    } else {
      command_offset_(i) = 0.5 * (lo(i) + hi(i));
      command_scale_pos_(i) = command_scale_neg_(i) = 0.5 * (hi(i) - lo(i));
    }
  }
  if (options_.task == LearningTask::Waypoints) {
    const std::vector<Vec6>& w = options_.waypoints.poses;
    leg_remaining_.assign(w.size(), 0.0);
    for (std::size_t k = w.size() - 1; k-- > 0;)
      leg_remaining_[k] = leg_remaining_[k + 1] + (w[k + 1].head<3>() - w[k].head<3>()).norm();
  }
  const auto N = static_cast<std::size_t>(options_.num_envs);
  episode_.assign(N, 0);
  steps_.assign(N, 0);
  waypoint_.assign(N, 0);
  return_.assign(N, 0.0);
  action_cost_.assign(N, 0.0);
  done_.assign(N, 0);
  last_failure_.assign(N, "");
  drawn_.assign(N, {});
  if (options_.observation == ObservationKind::NoisyState) noise_.assign(N, NormalGenerator(0));
  command_.resize(n);
  command_min_ = lo;
  command_max_ = hi;
  inverse_rows_.resize(static_cast<std::size_t>(6 * n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 6; ++j) inverse_rows_[static_cast<std::size_t>(6 * i + j)] = inv(i, j);
}

Vec6 BatchSimulator::target(int env) const {
  switch (options_.task) {
    case LearningTask::StationKeeping:
      return options_.station_keeping.pose;
    case LearningTask::Setpoint:
      return options_.setpoint;
    case LearningTask::Waypoints:
      return options_.waypoints.poses[static_cast<std::size_t>(waypoint_[static_cast<std::size_t>(env)])];
  }
  return Vec6::Zero();
}

void BatchSimulator::StartEpisode(int env) {
  const auto e = static_cast<std::size_t>(env);
  const std::uint64_t seed = EpisodeSeed(options_.seed, env, episode_[e]);
  Vec12 x0 = nominal_scenario_.initial_state;
  if (!parameters_.empty()) {
    std::mt19937_64 rng(seed);
    DrawnSample d = Draw(parameters_, options_.vehicle, nominal_scenario_, rng);
    for (int draws = 1; !d.rejection.empty(); ++draws) {
      if (draws == kMaxDraws) {
        throw RunError(
            fmt::format("batch simulator: env {} episode {}: {} draws of the uncertainty rejected; last: {}",
                        env, episode_[e], kMaxDraws, d.rejection));
      }
      d = Draw(parameters_, options_.vehicle, nominal_scenario_, rng);  // the same generator, on
    }
    plant_.Replace(env,
                   MakeModel(d.vehicle, fmt::format("batch simulator: env {} episode {}: drawn vehicle", env,
                                                    episode_[e])),
                   d.scenario.environment);
    x0 = d.scenario.initial_state;
    drawn_[e] = std::move(d.values);
  }
  if (options_.task == LearningTask::StationKeeping) {
    std::mt19937_64 rng(SampleSeed(seed, 1));
    for (int i = 0; i < 6; ++i)
      x0(i) += options_.station_keeping.initial_offset(i) * (2.0 * OpenUnitInterval(rng()) - 1.0);
  }
  if (options_.observation == ObservationKind::NoisyState) noise_[e] = NormalGenerator(SampleSeed(seed, 2));
  plant_.Restart(env, x0);
  steps_[e] = 0;
  waypoint_[e] = 0;
  return_[e] = 0.0;
  done_[e] = 0;
}

void BatchSimulator::Reset(std::optional<std::uint64_t> seed, double* observation) {
  if (seed) {
    options_.seed = *seed;
    std::fill(episode_.begin(), episode_.end(), 0L);
  } else if (started_) {
    for (long& k : episode_) ++k;
  }
  for (int e = 0; e < options_.num_envs; ++e) StartEpisode(e);
  started_ = true;
  time_ = 0.0;
  if (observation != nullptr) {
    for (int e = 0; e < options_.num_envs; ++e) {
      const Vec12 x = plant_.State(e);
      Observe(e, x, Errors(e, x), observation + static_cast<std::ptrdiff_t>(e) * obs_dim_);
    }
  }
}

BatchSimulator::PoseErrors BatchSimulator::Errors(int env, const Vec12& x) const {
  const Vec6 t = target(env);
  PoseErrors p;
  p.position = t.head<3>() - x.head<3>();
  p.distance = p.position.norm();
  p.to_go = p.distance;
  if (options_.task == LearningTask::Waypoints)
    p.to_go += leg_remaining_[static_cast<std::size_t>(waypoint_[static_cast<std::size_t>(env)])];
  for (int i = 0; i < 3; ++i) p.attitude(i) = WrapAngle(t(3 + i) - x(3 + i));
  return p;
}

void BatchSimulator::Observe(int env, const Vec12& x, const PoseErrors& p, double* obs) {
  switch (options_.observation) {
    case ObservationKind::State:
      for (int i = 0; i < 12; ++i) obs[i] = x(i);
      break;
    case ObservationKind::NoisyState: {
      // One draw per state with a nonzero deviation, in state order.
      NormalGenerator& g = noise_[static_cast<std::size_t>(env)];
      for (int i = 0; i < 12; ++i)
        obs[i] = options_.noise_std(i) > 0.0 ? x(i) + options_.noise_std(i) * g() : x(i);
      break;
    }
    case ObservationKind::Error: {
      const Mat3 R = RotationBodyToNed<double>(x.segment<3>(3));
      const Vec3 body = R.transpose() * p.position;
      for (int i = 0; i < 3; ++i) {
        obs[i] = body(i);
        obs[3 + i] = p.attitude(i);
      }
      for (int i = 6; i < 12; ++i) obs[i] = x(i);
      if (obs_dim_ == 13) obs[12] = p.to_go;
      break;
    }
  }
}

double BatchSimulator::CostRate(const Vec12& x, const PoseErrors& p) const {
  const RewardWeights& w = options_.reward;
  double c = w.position * p.to_go * p.to_go;
  for (int i = 0; i < 3; ++i) c += w.attitude(i) * p.attitude(i) * p.attitude(i);
  for (int j = 0; j < 6; ++j) c += w.velocity(j) * x(6 + j) * x(6 + j);
  return c;
}

void BatchSimulator::MapAction(int env, const double* a) {
  double sq = 0.0;
  const int n = static_cast<int>(command_.size());
  if (options_.action == ActionKind::Wrench) {
    double tau[6];
    for (int j = 0; j < 6; ++j) {
      const double c = Clip(a[j], -1.0, 1.0);
      sq += c * c;
      tau[j] = c * wrench_scale_(j);
    }
    // Allocator::Allocate's pseudo-inverse rule (u = clip(T^+ tau) within the limits, delivered
    // T F_T u) on the allocator's own inverse, in plain loops: the general call costs about 25 ns
    // a lane in dynamic-size products and checks that cannot fire here (tau is finite and bounded).
    const double* inv = inverse_rows_.data();  // n x 6, row-major
    for (int i = 0; i < n; ++i) {
      double u = 0.0;
      for (int j = 0; j < 6; ++j) u += inv[6 * i + j] * tau[j];
      command_(i) = Clip(u, command_min_(i), command_max_(i));
    }
  } else {
    for (int i = 0; i < n; ++i) {
      const double c = Clip(a[i], -1.0, 1.0);
      sq += c * c;
      // max(c, 0) and min(c, 0) by |c| (exact: c + |c| is 2c or 0): GCC compiles std::max here to
      // a branch, which a policy's random signs mispredict at about 15 ns a lane.
      const double ac = std::abs(c);
      command_(i) = command_offset_(i) + 0.5 * (c + ac) * command_scale_pos_(i) +
                    0.5 * (c - ac) * command_scale_neg_(i);
    }
  }
  // T F_T u for commands within the limits, column by column as a plain loop: Eigen's product with
  // a dynamic-size vector would take heap scratch here.
  const double* map = nominal_.thrust_map.data();  // 6 x n, column-major
  Vec6 wrench = Vec6::Zero();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 6; ++j) wrench(j) += map[6 * i + j] * command_(i);
  // HoldWrench, not HoldCommands: the commands are already within the limits, and HoldCommands's
  // T F_T sat(u) product of dynamic size allocates a temporary per call.
  plant_.HoldWrench(env, wrench);
  action_cost_[static_cast<std::size_t>(env)] = options_.reward.action * sq;
}

void BatchSimulator::Step(const double* actions, const StepOutput& out) {
  if (!started_) Bad("Step before Reset: call Reset first");
  if (actions == nullptr || out.observation == nullptr || out.reward == nullptr ||
      out.terminated == nullptr || out.truncated == nullptr) {
    Bad("Step: actions, observation, reward, terminated and truncated must not be null");
  }
  const int N = options_.num_envs, A = act_dim_;
  for (int e = 0; e < N; ++e) {
    if (!options_.autoreset && done_[static_cast<std::size_t>(e)])
      Bad(fmt::format("env {}: its episode has ended; call Reset (autoreset is off)", e));
    for (int k = 0; k < A; ++k) {
      const double v = actions[static_cast<std::ptrdiff_t>(e) * A + k];
      if (!std::isfinite(v)) {
        Bad(fmt::format("actions[{}][{}] is not finite ({}): env {}, {}; nothing was stepped", e, k, v, e,
                        options_.action == ActionKind::Wrench ? fmt::format("wrench {}", kWrenchNames[k])
                                                              : fmt::format("thruster T{}", k + 1)));
      }
    }
  }
  for (int e = 0; e < N; ++e) MapAction(e, actions + static_cast<std::ptrdiff_t>(e) * A);
  const double dt = options_.control_period_s;
  plant_.Step(time_, dt, 1);
  time_ += dt;
  const double tilt = options_.tilt_limit_rad;
  for (int e = 0; e < N; ++e) {
    const auto i = static_cast<std::size_t>(e);
    const Vec12 x = plant_.State(e);
    ++steps_[i];
    PoseErrors p = Errors(e, x);
    if (options_.task == LearningTask::Waypoints && p.distance < options_.waypoints.acceptance_radius_m &&
        waypoint_[i] + 1 < static_cast<int>(options_.waypoints.poses.size())) {
      ++waypoint_[i];
      p = Errors(e, x);
    }
    Termination why = Termination::None;
    if (plant_.failed(e)) {
      why = Termination::PlantFailure;
      last_failure_[i] = plant_.failure(e);  // Restart clears the plant's copy
    } else if (std::abs(WrapAngle(x(3))) > tilt || std::abs(WrapAngle(x(4))) > tilt) {
      why = Termination::Tilt;
    } else if (p.distance > options_.distance_limit_m) {
      why = Termination::Distance;
    }
    const bool terminated = why != Termination::None;
    const bool truncated = steps_[i] >= options_.max_episode_steps;
    const double r =
        -dt * (CostRate(x, p) + action_cost_[i]) - (terminated ? options_.reward.termination_penalty : 0.0);
    return_[i] += r;
    double* obs = out.observation + static_cast<std::ptrdiff_t>(e) * obs_dim_;
    Observe(e, x, p, obs);
    out.reward[e] = r;
    out.terminated[e] = terminated;
    out.truncated[e] = truncated;
    if (out.termination != nullptr) out.termination[e] = static_cast<std::uint8_t>(why);
    if (!terminated && !truncated) continue;
    if (out.final_observation != nullptr)
      std::copy(obs, obs + obs_dim_, out.final_observation + static_cast<std::ptrdiff_t>(e) * obs_dim_);
    if (out.episode_return != nullptr) out.episode_return[e] = return_[i];
    if (out.episode_length != nullptr) out.episode_length[e] = steps_[i];
    if (options_.autoreset) {
      ++episode_[i];
      StartEpisode(e);
      const Vec12 x0 = plant_.State(e);
      Observe(e, x0, Errors(e, x0), obs);
    } else {
      done_[i] = 1;
    }
  }
}

}  // namespace rovbench
