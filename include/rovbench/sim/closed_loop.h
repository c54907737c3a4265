// The closed-loop harness (book Chapter 4): a controller sampled at its own period with zero-order
// hold, thrust allocation and saturation between controller and plant (sim/plant.h), the plant
// integrated between samples by fixed-step RK4 (the default) or adaptive DOPRI5 (sim/integrator.h),
// with the environment's current and disturbance and optional seeded measurement noise.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "rovbench/control/allocation.h"
#include "rovbench/control/controller.h"
#include "rovbench/control/reference.h"
#include "rovbench/navigation/ekf.h"
#include "rovbench/navigation/sensors.h"
#include "rovbench/sim/plant.h"
#include "rovbench/sim/scenario.h"

namespace rovbench {

/// The most RK4 substeps per control period a scenario may ask for.
inline constexpr int kMaxPlantSubsteps = 1000;

/// What the controller sees (docs/navigation.md): the true state; the true state plus white noise
/// (noise_std); or the estimate of the navigation filter fed by the sensors.
enum class Observation { State, NoisyState, SensorsEkf };
const char* ObservationName(Observation o);  ///< "state", "noisy_state", "sensors+ekf"

struct ClosedLoopScenario {
  std::string name;                ///< told to the controller (ControllerRunInfo); "" = unnamed
  double duration_s = 300.0;       ///< simulated time [s]
  double control_period_s = 0.01;  ///< controller sample time [s] (100 Hz)
  int plant_substeps = 1;          ///< RK4 steps of the plant per control period (1..kMaxPlantSubsteps)
  /// The plant's integrator between samples: RK4 in plant_substeps equal steps (rk4_step_s is not
  /// used), or DOPRI5 to rtol/atol, restarted at each sample because the held commands jump there.
  SolverOptions plant_solver = {.kind = SolverKind::Rk4, .rtol = 1e-6, .atol = 1e-9};
  Vec12 initial_state = Vec12::Zero();
  /// eta_d(t): a set-point (the book's task: x_d = y_d = 2 m), waypoints or Fig. 1.3's manoeuvre.
  ReferenceTrajectory reference;
  Environment environment;  ///< current and disturbance, as in open loop
  /// State: the true state, or with noise when noise_std is not zero (as before observation
  /// existed); NoisyState: the true state plus noise_std white noise; SensorsEkf: the estimate.
  Observation observation = Observation::State;
  Vec12 noise_std = Vec12::Zero();  ///< measurement noise standard deviation per state
  /// Seed of the noise generator (common/random.h NormalGenerator), and of the sensors' noise.
  std::uint64_t noise_seed = 1;
  NavigationSensors sensors = NavigationSensors::Book();  ///< SensorsEkf: the instruments
  NavigationFilterOptions filter;                         ///< SensorsEkf: the EKF's tuning
  /// SensorsEkf: the filter's estimate at t = 0; absent: the true initial state.
  std::optional<Vec12> initial_estimate;
  /// Thruster faults (sim/plant.h); each acts from the first controller sample at or after its
  /// at_s (the plant's commands change only at samples).
  std::vector<ThrusterFault> faults;
  /// Fault-aware allocation: from the first sample at or after at_s + detection_delay_s the
  /// allocator knows each fault and allocates over the thrusters that remain (Allocator with
  /// ThrusterHealth); off, it goes on as if every thruster worked.
  bool fault_aware = false;
  double detection_delay_s = 0.0;  ///< [s], >= 0
  /// The fault-aware allocator's residual weights [X Y Z K M N] (Allocator): which degree of
  /// freedom gives way first when the remaining thrusters cannot give every wrench.
  Vec6 fault_priorities = Allocator::DefaultFaultPriorities();
};

/// One row per controller sample, t_k = k * control_period (k = 0..N-1).
struct ClosedLoopResult {
  VecX t;           ///< [s] (N)
  MatX states;      ///< 12 x N, true (noise-free) state at t_k
  MatX commands;    ///< n x N, saturated thruster commands held over [t_k, t_k+1) [V]
  MatX reference;   ///< 6 x N, eta_d at t_k
  MatX tau_demand;  ///< 6 x N, the controller's wrench [N, N m]
  MatX tau_unmet;   ///< 6 x N, what the allocation could not deliver
  /// n x N, each thruster's thrust at t_k [N] (after its dynamics and faults); filled only when
  /// the plant is not the book's (thruster models or faults), else empty.
  MatX thrust;
  MatX estimate;   ///< 12 x N, the navigation filter's estimate at t_k (SensorsEkf only, else empty)
  VecX nees;       ///< N, its normalised estimation error squared against the truth (SensorsEkf only)
  MatX extension;  ///< the plant's extension states at t_k (rows x N)
  std::vector<std::string> extension_names;  ///< their names (Plant::ExtensionStateNames)
  /// One line per fault applied and per fault the allocator learnt of, with the time and (for the
  /// latter) the remaining configuration's capability (AllocationCapability::Describe).
  std::vector<std::string> events;
  long saturated_samples = 0;  ///< samples with a command on a limit
  double wall_time_s = 0.0;

  int samples() const { return static_cast<int>(t.size()); }
};

/// InputError (messages prefixed with `source` when given) for a non-positive duration or period,
/// plant_substeps outside [1, kMaxPlantSubsteps], bad plant tolerances, non-finite states, targets,
/// current or disturbance, or negative noise.
void ValidateClosedLoopScenario(const ClosedLoopScenario& scenario, const std::string& source = "");

/// One line naming what the scenario and vehicle add to the book's plant ("first-order thrusters;
/// T5 lost at 20 s; fault-aware allocation, 0.5 s detection; Gauss-Markov current; tether 30 m,
/// 20 nodes; observation sensors+ekf"), for reports; empty for the book's plant.
std::string DescribePlantOptions(const Model& model, const ClosedLoopScenario& scenario);

/// Runs the loop: Reset, Start, then per sample Update (or UpdateCommands for a controller whose
/// output() is Commands: the commands are saturated by the vehicle's limits, and the wrench they
/// ask for is logged as tau_demand), and Stop however the run ends. Throws RunError naming the
/// time when the controller returns a non-finite wrench or command, or the wrong number of
/// commands (none reaches the thrusters), the state becomes non-finite or the Euler kinematics
/// are singular; InputError for an inconsistent scenario.
ClosedLoopResult RunClosedLoop(const Model& model, Controller& controller, const Allocator& allocator,
                               const ClosedLoopScenario& scenario);
/// The same into `out`, reusing its storage when it already has the run's size (Monte Carlo loops:
/// first-touch page faults on a fresh 300 s log cost as much as the simulation).
void RunClosedLoop(const Model& model, Controller& controller, const Allocator& allocator,
                   const ClosedLoopScenario& scenario, ClosedLoopResult* out);

}  // namespace rovbench
