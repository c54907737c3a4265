// A vectorised environment for learning controllers (docs/learning.md): num_envs benchmark-ROV
// episodes stepped in lock step on the SIMD lanes of sim/batch_plant.h, one fixed-step RK4 step per
// control period, with Gymnasium's conventions (observations, actions in [-1, 1], rewards,
// terminated / truncated, same-step autoreset) so that reinforcement-learning and black-box tuning
// code (CEM, evolution strategies) can drive thousands of vehicles per call.
//
// Why a separate layer over BatchPlant: an episode is more than a lane. It has a task (a pose to
// reach or hold, a course of waypoints), a per-episode random vehicle and start, an action mapping
// to thruster commands through the thrust allocation, a reward and termination rules; and the hot
// loop must add little to the batched RK4 (about 75 ns per vehicle-step on AVX-512 at B = 1024), so
// everything here works in caller-owned buffers without allocating per step.
//
// Units: SI (m, rad, s, N, N m, V). State x = [x y z phi theta psi u v w p q r]: NED position [m],
// zyx Euler angles [rad], body velocities [m/s, rad/s] (model/types.h).
//
// Determinism: env i's episode k depends only on (seed, i, k): its vehicle, start and noise are drawn
// from generators seeded with EpisodeSeed(seed, i, k), and a BatchPlant lane is the same bit for bit
// in any batch size and lane position. So the same seed gives the same observations bit for bit,
// and env i's episodes do not depend on num_envs (for a given instruction set,
// BatchPlant::InstructionSet()).
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rovbench/common/random.h"
#include "rovbench/control/allocation.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/batch_plant.h"
#include "rovbench/sim/scenario.h"
#include "rovbench/study/uncertainty.h"

namespace rovbench {

/// What an episode asks of the vehicle (docs/learning.md#tasks).
enum class LearningTask {
  StationKeeping,  ///< hold `station_keeping.pose` from a random offset, against the current
  Setpoint,        ///< the book's task: from rest at the origin to `setpoint` (x_d = y_d = 2 m)
  Waypoints,       ///< visit `waypoints` in order, each reached within its acceptance radius
};
const char* LearningTaskName(LearningTask t);  ///< "station-keeping", "setpoint", "waypoints"
/// The inverse of LearningTaskName; InputError "WHAT: 'NAME': expected ..." otherwise.
LearningTask ParseLearningTask(const std::string& name, const std::string& what = "task");

/// What the policy sees (docs/learning.md#observations).
enum class ObservationKind {
  State,       ///< the 12 true states (12)
  NoisyState,  ///< the 12 states plus white noise of noise_std per state (12)
  /// Error coordinates (12, 13 for waypoints): R(eta)^T (p_d - p) [m] (the position error in the
  /// body frame), wrap(Theta_d - Theta) [rad] (roll, pitch, yaw error), nu [m/s, rad/s]; waypoints
  /// add the distance to go along the course [m] (to the current waypoint, then along the legs).
  Error,
};
const char* ObservationKindName(ObservationKind k);  ///< "state", "noisy_state", "error"
ObservationKind ParseObservationKind(const std::string& name, const std::string& what = "observation");

/// What the policy outputs (docs/learning.md#actions); every entry in [-1, 1], clipped there.
enum class ActionKind {
  /// 6 numbers [X Y Z K M N] scaled per degree of freedom by wrench_scale() (the largest pure wrench
  /// the pseudo-inverse allocation delivers unclipped along that DOF), allocated by the
  /// pseudo-inverse Allocator's rule, u = clip((T F_T)^+ tau) to the command limits (with its
  /// inverse): the plant gets the delivered wrench T F_T u.
  Wrench,
  /// n numbers, one per thruster: a >= 0 -> a * command_max_V, a < 0 -> -a * command_min_V (so 0 is
  /// 0 V and +-1 the limits, for asymmetric limits too); a thruster whose limits do not straddle
  /// 0 V maps [-1, 1] linearly onto [min, max].
  Thrusters,
};
const char* ActionKindName(ActionKind k);  ///< "wrench", "thrusters"
ActionKind ParseActionKind(const std::string& name, const std::string& what = "action");

/// Why an episode ended early (StepOutput::termination).
enum class Termination : std::uint8_t {
  None = 0,
  Tilt = 1,          ///< |roll| or |pitch| above tilt_limit_rad
  Distance = 2,      ///< the position more than distance_limit_m from the current target
  PlantFailure = 3,  ///< the lane's state turned non-finite or reached the Euler singularity
};
const char* TerminationName(Termination t);  ///< "", "tilt", "distance", "plant_failure"

/// The weights of the cost rate that the reward integrates over the step (docs/learning.md#reward):
///   reward = -dt (position d^2 + sum_i attitude_i e_i^2 + sum_j velocity_j nu_j^2
///                 + action |a|^2) - termination_penalty [terminated],
/// with d the distance to go [m] (to the target; for waypoints plus the legs after the current
/// one), e the wrapped roll, pitch and yaw errors [rad], nu the body velocity after the step and a
/// the clipped action.
struct RewardWeights {
  double position = 1.0;                ///< [1/(m^2 s)]
  Vec3 attitude = Vec3::Constant(1.0);  ///< roll, pitch, yaw [1/(rad^2 s)]
  Vec6 velocity = Vec6::Constant(0.1);  ///< u v w [s/m^2], p q r [s/rad^2]
  double action = 0.01;                 ///< per squared action entry [1/s]
  double termination_penalty = 1000.0;  ///< subtracted once at a termination
};

/// The station-keeping task: hold `pose` [m, rad]; each episode starts at rest at pose + o, o_i
/// uniform in [-initial_offset_i, initial_offset_i].
struct StationKeepingTask {
  Vec6 pose = Vec6::Zero();
  Vec6 initial_offset = (Vec6() << 1.0, 1.0, 0.5, 0.0, 0.0, 0.5).finished();  ///< [m, rad], >= 0
};

/// The waypoint task: from rest at the origin, visit `poses` in order. The target advances to the
/// next pose after a step that ends within acceptance_radius_m of the current one (position only);
/// the last is then held until the episode is truncated.
struct WaypointTask {
  std::vector<Vec6> poses;           ///< [x y z phi theta psi] [m, rad], at least one
  double acceptance_radius_m = 0.3;  ///< > 0
  /// A 4 m x 2 m box at 1 m depth, heading north throughout: (0, 0, 1), (4, 0, 1), (4, 2, 1),
  /// (0, 2, 1) [m]: 10 m of legs after the 1 m descent.
  static WaypointTask Default();
};

struct BatchSimulatorOptions {
  int num_envs = 1;  ///< lanes, >= 1
  LearningTask task = LearningTask::Setpoint;
  Vehicle vehicle = BenchmarkVehicle();  ///< the nominal vehicle (ideal thrusters: it must batch)
  /// Drawn per episode (study/uncertainty.h Draw): the vehicle's added mass and damping, the
  /// current, the initial state. Empty: every episode has the nominal vehicle and environment.
  UncertaintySpec uncertainty;
  /// The nominal current and disturbance: constant in NED / in the body frame (what batches).
  Environment environment;
  ObservationKind observation = ObservationKind::State;
  /// NoisyState: the standard deviation of each state's noise [m, rad, m/s, rad/s] (12, >= 0).
  Vec12 noise_std =
      (Vec12() << 0.02, 0.02, 0.02, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01).finished();
  ActionKind action = ActionKind::Wrench;
  double control_period_s = 0.01;  ///< dt: one RK4 step of the plant per env-step [s], > 0
  int max_episode_steps = 6000;    ///< truncation (60 s at the default dt), >= 1
  double tilt_limit_rad = 0.8;     ///< termination on |roll| or |pitch| above it [rad], in (0, pi/2)
  /// Termination on a position farther than this from the current target [m], > 0 (inf: never).
  double distance_limit_m = 10.0;
  RewardWeights reward;
  Vec6 setpoint = (Vec6() << 2.0, 2.0, 0.0, 0.0, 0.0, 0.0).finished();  ///< the Setpoint task's [m, rad]
  StationKeepingTask station_keeping;
  WaypointTask waypoints = WaypointTask::Default();
  /// On: a finished env starts its next episode within the same Step (Gymnasium's same-step mode).
  /// Off (a single Env): a finished env must be Reset before it is stepped again.
  bool autoreset = true;
  std::uint64_t seed = 0;
};

/// Where Step writes, caller-owned, row-major. Required: observation, reward, terminated, truncated.
/// The rest may be null. final_observation, episode_return and episode_length are written only in the
/// rows of envs whose episode ended in this step (terminated or truncated), the other rows are left
/// as they were; termination is written in every row.
struct StepOutput {
  /// num_envs x observation_dim(); for an env whose episode ended, the next episode's first.
  double* observation = nullptr;
  double* reward = nullptr;    ///< num_envs
  bool* terminated = nullptr;  ///< num_envs
  bool* truncated = nullptr;   ///< num_envs: the episode reached max_episode_steps
  /// num_envs x observation_dim(): the ended episode's last observation.
  double* final_observation = nullptr;
  double* episode_return = nullptr;     ///< num_envs: its undiscounted return (sum of rewards)
  int* episode_length = nullptr;        ///< num_envs: its steps
  std::uint8_t* termination = nullptr;  ///< num_envs: Termination code (None unless terminated)
};

class BatchSimulator {
 public:
  /// InputError naming the option for a bad value (sizes, signs, non-finite numbers), a vehicle or
  /// environment that does not batch, or an uncertainty description the vehicle rejects. The envs
  /// are not started: call Reset first.
  explicit BatchSimulator(BatchSimulatorOptions options);
  // The allocator keeps a pointer to the nominal model held here.
  BatchSimulator(const BatchSimulator&) = delete;
  BatchSimulator& operator=(const BatchSimulator&) = delete;

  int num_envs() const { return options_.num_envs; }
  int observation_dim() const { return obs_dim_; }
  int action_dim() const { return act_dim_; }
  /// Bounds of one env's observation: -inf / +inf for every entry (obs_dim).
  const VecX& observation_low() const { return obs_low_; }
  const VecX& observation_high() const { return obs_high_; }
  /// Bounds of one env's action: -1 / +1 (action_dim).
  const VecX& action_low() const { return act_low_; }
  const VecX& action_high() const { return act_high_; }
  /// The wrench an action entry of 1 asks for, per DOF [N, N m] (6): for DOF j, the largest s such
  /// that the pseudo-inverse allocation of +-s e_j stays within the command limits. 0 for a DOF the
  /// thrusters do not reach.
  const Vec6& wrench_scale() const { return wrench_scale_; }
  const BatchSimulatorOptions& options() const { return options_; }
  double dt() const { return options_.control_period_s; }
  /// The canonical list of uncertain parameters (empty without uncertainty).
  const std::vector<ResolvedParameter>& uncertain_parameters() const { return parameters_; }

  /// Starts an episode in every env and writes their first observations (num_envs x
  /// observation_dim, may be null). With a seed: the simulator's seed becomes it and every env
  /// starts its episode 0, as a new simulator with that seed would; without: every env starts its
  /// next episode (episode 0 after construction).
  void Reset(std::optional<std::uint64_t> seed = std::nullopt, double* observation = nullptr);

  /// One control period for every env. `actions` is num_envs x action_dim(), row-major; entries are
  /// clipped to [-1, 1]. A non-finite entry throws InputError naming the env and the entry, before
  /// anything is stepped. InputError before the first Reset, and (autoreset off) for an env whose
  /// episode has ended. Allocates nothing, except when an episode with uncertainty starts (its
  /// vehicle is drawn and built) or a lane's plant fails (its message is kept).
  void Step(const double* actions, const StepOutput& out);

  // ---- Per env (0 <= env < num_envs) -------------------------------------------------------
  Vec12 state(int env) const { return plant_.State(env); }  ///< the true state [m, rad, m/s, rad/s]
  Vec6 target(int env) const;                               ///< the current target pose [m, rad]
  int waypoint_index(int env) const { return waypoint_[static_cast<std::size_t>(env)]; }
  long episode_index(int env) const { return episode_[static_cast<std::size_t>(env)]; }
  int episode_step(int env) const { return steps_[static_cast<std::size_t>(env)]; }
  /// The drawn uncertain parameters of env's current episode, in uncertain_parameters() order.
  const std::vector<double>& drawn_values(int env) const { return drawn_[static_cast<std::size_t>(env)]; }
  /// The lane's vehicle and environment (the episode's draw).
  const Model& model(int env) const { return plant_.model(env); }
  const Environment& environment(int env) const { return plant_.environment(env); }
  /// Why the plant stopped env's last episode that ended in Termination::PlantFailure ("" if none
  /// did): the lane's failure as BatchPlant::failure says it, kept past the autoreset.
  const std::string& last_failure(int env) const { return last_failure_[static_cast<std::size_t>(env)]; }

  /// The seed of env's episode k of a simulator with `seed`: SampleSeed(SampleSeed(seed, env), k)
  /// (study/uncertainty.h). The vehicle is drawn from std::mt19937_64(EpisodeSeed), the start offset
  /// from std::mt19937_64(SampleSeed(EpisodeSeed, 1)), the observation noise from
  /// NormalGenerator(SampleSeed(EpisodeSeed, 2)).
  static std::uint64_t EpisodeSeed(std::uint64_t seed, int env, long episode);

 private:
  // The errors of a state against the env's current target.
  struct PoseErrors {
    Vec3 position;    // p_d - p, NED [m]
    double distance;  // |p_d - p| [m]
    double to_go;     // distance, plus the course after the current waypoint [m]
    Vec3 attitude;    // wrap(Theta_d - Theta) [rad]
  };
  void StartEpisode(int env);
  void MapAction(int env, const double* a);
  PoseErrors Errors(int env, const Vec12& x) const;
  double CostRate(const Vec12& x, const PoseErrors& p) const;  // the state's part of the cost [1/s]
  void Observe(int env, const Vec12& x, const PoseErrors& p, double* obs);

  BatchSimulatorOptions options_;
  Model nominal_;
  Allocator allocator_;
  BatchPlant plant_;
  ClosedLoopScenario nominal_scenario_;  // what the uncertainty is resolved and drawn against
  std::vector<ResolvedParameter> parameters_;
  int obs_dim_ = 12, act_dim_ = 6;
  VecX obs_low_, obs_high_, act_low_, act_high_;
  Vec6 wrench_scale_ = Vec6::Zero();
  VecX command_scale_pos_, command_scale_neg_, command_offset_;  // Thrusters: u = offset + a * scale
  std::vector<double> leg_remaining_;  // waypoints: course length after waypoint k [m]
  bool started_ = false;
  double time_ = 0.0;  // simulated time since Reset [s]; names failures only

  // Per env.
  std::vector<long> episode_;              // index of the current episode
  std::vector<int> steps_;                 // steps into it
  std::vector<int> waypoint_;              // current waypoint
  std::vector<double> return_;             // reward so far
  std::vector<char> done_;                 // ended, waiting for Reset (autoreset off)
  std::vector<double> action_cost_;        // this step's action cost rate [1/s]
  std::vector<std::string> last_failure_;  // the plant's message of the last PlantFailure
  std::vector<std::vector<double>> drawn_;
  std::vector<NormalGenerator> noise_;

  std::vector<double> inverse_rows_;  // the allocator's n x 6 pseudo-inverse, row-major
  VecX command_min_, command_max_;    // the limits [V] (n)

  // Scratch, sized once.
  VecX command_;  // [V] (n)
};

}  // namespace rovbench
