// The app layer: what a user asks for, from the command line or from Python, turned into a validated
// vehicle, model and scenario. Both front ends fill the same request structs and call the same
// Build* functions, so the rules (a scenario file first, then the arguments over it; the book's task
// by default; which controller a name means) are written once. Errors are InputError naming the file,
// line, key or argument as the front end spells it (ArgNames).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rovbench/analysis/linearize.h"
#include "rovbench/control/factory.h"
#include "rovbench/control/reference.h"
#include "rovbench/identification/experiments.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/sim/control_scenario.h"
#include "rovbench/sim/scenario.h"
#include "rovbench/study/montecarlo.h"

namespace rovbench {

/// How a front end names a request's fields in messages: the CLI maps "initial_state" to
/// "--initial", the Python module to "simulate: initial_state". `Where()` names the request as a
/// whole ("command line", "simulate").
struct ArgNames {
  std::function<std::string(const std::string& field)> name;
  std::string where;

  std::string operator()(const std::string& field) const { return name ? name(field) : field; }
  /// "FIELD: " + `what` as an InputError.
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const;
};

/// The vehicle of a run: a file (YAML or MAT), a vehicle given whole (Python), or the built-in
/// benchmark ROV.
struct VehicleRequest {
  std::string file;                ///< "" = not from a file
  std::optional<Vehicle> vehicle;  ///< given whole; `source` names it in messages
  std::string source = "vehicle";
};

/// The vehicle and its model; the model validates the vehicle (InputError naming the source).
struct VehicleSetup {
  std::string source;  ///< the file, the given source, or "built-in vehicle"
  Model model;
  std::vector<std::string> warnings;  ///< VehicleWarnings: the front end shows them
};
VehicleSetup BuildVehicle(const VehicleRequest& request);

// ---- Open loop (rovbench simulate, rovbench.simulate) ----------------------------------------------

struct SimulateRequest {
  VehicleRequest vehicle;
  std::string scenario_file;            ///< "" = the defaults of Scenario
  std::optional<VecX> voltages;         ///< constant commands [V] (n); replaces the file's inputs
  std::optional<InputSchedule> inputs;  ///< a whole schedule; not with `voltages`
  std::optional<double> duration_s, sample_time_s;
  std::optional<SolverKind> solver;
  std::optional<double> rtol, atol, rk4_step_s;
  std::optional<Vec12> initial_state;
  std::optional<Vec3> current_ned_m_s;
};

struct SimulateSetup {
  std::string vehicle_source;
  Model model;
  std::vector<std::string> warnings;  ///< about the vehicle (VehicleWarnings)
  Scenario scenario;  ///< validated; zero commands when neither the file nor the request gave any
};
/// The file's scenario with the request's fields over it, validated.
SimulateSetup BuildSimulation(const SimulateRequest& request, const ArgNames& names);

// ---- Closed loop (rovbench control/compare/montecarlo, rovbench.run_closed_loop) -----------------

struct ClosedLoopRequest {
  VehicleRequest vehicle;
  std::string scenario_file;  ///< "" = the book's task (BookTaskScenario)
  /// A set-point pose [m, rad] (6), reached by a step or, with `decoupled`, by Fig. 1.3's manoeuvre.
  /// `decoupled` alone applies the manoeuvre to the scenario's own final pose.
  std::optional<Vec6> target;
  bool decoupled = false;
  std::optional<std::vector<Waypoint>> waypoints;  ///< a waypoint path; not with a target
  std::optional<PathLimits> path_limits;           ///< of waypoints and the decoupled manoeuvre
  std::optional<double> duration_s, control_period_s;
  std::optional<int> plant_substeps;
  std::optional<SolverKind> plant_solver;
  std::optional<Vec12> initial_state;
  std::optional<Vec3> current_ned_m_s;
  std::optional<AllocationMethod> allocation;  ///< drops the file's weights
  std::optional<VecX> allocation_weights;      ///< (n)
  std::optional<Vec12> noise_std;
  std::optional<std::uint64_t> noise_seed;
};

/// Everything a closed-loop run needs. Held by pointer: the allocator and the controllers built
/// from it keep pointers to `model`.
struct ClosedLoopSetup {
  std::string vehicle_source;
  Model model;
  std::vector<std::string> warnings;  ///< about the vehicle (VehicleWarnings)
  ControlScenario file;               ///< the scenario file's contents with the request applied, validated
  std::string task;                   ///< one line on the reference, for titles
};
std::unique_ptr<ClosedLoopSetup> BuildClosedLoopSetup(const ClosedLoopRequest& request,
                                                      const ArgNames& names);

/// The spec a name means: the label of one of the scenario's `controllers:`, which sets its own preset
/// (InputError if `preset` is also given), else a controller type with `preset` ("" = its default).
/// InputError naming names("controller") for an unknown type or preset.
ControllerSpec ResolveController(const ControlScenario& file, const std::string& name,
                                 const std::string& preset, const ArgNames& names);
/// Sets one gain of `spec` (replacing one of that name), checked for the spec's type.
void SetControllerGain(ControllerSpec* spec, const std::string& gain, const VecX& value);

// ---- Names -------------------------------------------------------------------------------------

/// "previous" or "linear" (InputSchedule::Interpolation); InputError naming `what` otherwise.
InputSchedule::Interpolation ParseInterpolation(const std::string& name, const std::string& what);

/// The sensors of an identification experiment by name: "none" (the book's instruments, noise-free)
/// or "book" (NoisyBookSensors, every noise level times `scale` >= 0). InputError naming `what`.
SensorSuite ParseSensorNoise(const std::string& name, double scale, const std::string& what);

/// What a Monte Carlo study designs its controllers on: "nominal" or "drawn" (ControllerDesign).
/// InputError naming `what` otherwise.
ControllerDesign ParseControllerDesign(const std::string& name, const std::string& what);

/// The plane of the book's frozen-coefficient models: "vertical" (Eq. 1.98) or "horizontal"
/// (Eq. 1.103) (BookPlane). InputError naming `what` otherwise.
BookPlane ParseBookPlane(const std::string& name, const std::string& what);

}  // namespace rovbench
