// The runs: simulate (open loop) and run_closed_loop fill the app layer's requests
// (rovbench/app/requests.h), as `rovbench simulate` and `rovbench control` do, and run what it
// builds; result files; the controllers by name; the closed-loop metrics of a log.
#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "python_controller.h"
#include "rovbench/app/requests.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/allocation.h"
#include "rovbench/control/factory.h"
#include "rovbench/control/reference.h"
#include "rovbench/io/mat_interchange.h"
#include "rovbench/io/results.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"
#include "rovbench/sim/simulator.h"
#include "rovbench/sim/solver.h"

namespace rovbench::python {

using namespace pybind11::literals;
namespace fs = std::filesystem;

namespace {

constexpr const char* kSimulateDoc = R"doc(
Open-loop run of the full nonlinear 6-DOF model (Eqs. 1.43-1.45), what `rovbench simulate` does.

Arguments (all optional; keywords override the scenario file, as the CLI's flags do):
  vehicle          rovbench.Vehicle, a vehicle file path (.yaml or .mat), or None (benchmark ROV)
  voltages         constant thruster commands [V], one per thruster (default: the scenario's inputs, else 0)
  input_times, input_commands
                   a schedule instead: times [s] (K, strictly increasing) and commands [V] (K x n)
  interpolation    'previous' (steps, default) or 'linear', for the schedule
  duration_s       simulated time [s] (300)
  sample_time_s    spacing of the result rows [s] (0.1); samples are exact, not solver steps
  solver           'dopri5' (adaptive Dormand-Prince 5(4), the book's ode45) or 'rk4'
  rtol, atol       dopri5 tolerances (1e-3, 1e-6)
  step_s           rk4 step [s] (0.01)
  initial_state    12 values [m, rad, m/s, rad/s] (rest at the origin)
  current_ned_m_s  constant ocean current in NED [m/s] (3)
  scenario         a scenario file (YAML, docs/file-formats.md)

Returns a dict: t (N,) [s], states (N x 12), commands (N x n) saturated [V], steps,
rhs_evaluations, wall_time_s. Commands pass the per-thruster saturation and the gain f_T.
Releases the GIL while integrating. RunError naming the time for a non-finite state or the Euler
singularity (theta within 0.01 rad of +-90 deg).
)doc";

constexpr const char* kClosedLoopDoc = R"doc(
One closed-loop run (book Chapter 4), what `rovbench control` does: the controller sampled every
control period on the measured state, thrust allocation, saturation, zero-order hold, the plant
integrated by RK4.

Arguments (all optional; keywords override the scenario file):
  controller        a type ('pid-p', 'pd-gravity', 'backstepping', 'backstepping-book', 'mpc',
                    'mpc-central', 'fuzzy': controller_types()), a label of the scenario's controllers,
                    or a controller written in Python: a rovbench.Controller subclass (a fresh
                    instance per run), an instance (used as it is) or a factory taking no arguments
                    (then no preset or gains; the label defaults to its `name`)
  preset            a gain preset of the type (controller_presets(type)); '' for the default
  gains             {gain name: value or 6 values} replacing the preset's (controller_gain_names(type))
  label             the run's name ('' : type, or type:preset)
  vehicle           rovbench.Vehicle, a file path, or None (benchmark ROV)
  scenario          a closed-loop scenario file (YAML)
  target            set-point pose: 6 numbers [m, rad] or a dict like {'x': 2, 'y': 2} (default x = y = 2 m)
  decoupled         reach the target by the decoupled manoeuvre of Fig. 1.3
  waypoints         [{'pose': ..., 'hold_s': s}, ...] from the initial pose (instead of a set-point)
  path_limits       {'speed_m_s', 'acceleration_m_s2', 'angular_rate_rad_s', 'angular_accel_rad_s2'}
  duration_s        simulated time [s] (300)
  control_period_s  controller sample time [s] (0.01)
  plant_substeps    RK4 steps of the plant per control period (1)
  initial_state     12 values (rest at the origin)
  current_ned_m_s   ocean current in NED [m/s] (3)
  allocation        'pseudoinverse' (default), 'weighted' or 'constrained'
  allocation_weights  n positive weights for 'weighted'
  noise_std, noise_seed  measurement noise standard deviations (12) and the generator's seed

Returns a dict: label, t (N,) [s], states (N x 12) true state, commands (N x n) [V] held over
[t_k, t_k+1), reference (N x 6) eta_d, tau_demand and tau_unmet (N x 6) [N, N m],
saturated_samples, control_period_s, wall_time_s, diagnostics (the controller's own report),
metrics (closed_loop_metrics' dict), observation ('state', 'noisy_state', 'sensors+ekf'), thrust
(N x n each thruster's thrust [N], or N x 0 for the book's ideal thrusters without faults),
extension_names and extension (N x e: thruster states and tether nodes), estimate (N x 12, the
navigation filter's estimate with sensors+ekf, else N x 0), nees (N, or empty) and events (one line
per fault and per fault the allocator learnt of). The scenario file carries faults, fault-aware
allocation, the current's variation, a tether and the observation (docs/file-formats.md); the
vehicle file the thruster models. Releases the GIL while running.
)doc";

constexpr const char* kMetricsDoc = R"doc(
Performance metrics of a closed-loop run (control/metrics.h), from its log:
  t (N,) [s], states (N x 12), commands (N x n) [V], reference (N x 6) eta_d [m, rad],
  control_period_s [s], saturated_samples (samples with a command on a limit).
Returns a dict as `rovbench compare --format json` prints it: position_error_2norm [m s^0.5],
position_iae [m s], position_error_final [m], effort_abs [V s], effort_sq [V^2 s],
time_saturated_s [s], max_abs_roll, max_abs_pitch [rad], and dof: {x, y, z, phi, theta, psi:
{iae, ise, itae, error_2norm, steady_state_error, has_step, overshoot_pct, settling_time_s}};
errors are eta_d - eta with angles wrapped; settling is inf when the run ends outside the 2 % band.
)doc";

py::dict SimulatePy(const py::object& vehicle_arg, const std::optional<VecX>& voltages,
                    const std::optional<VecX>& input_times, const std::optional<MatX>& input_commands,
                    const std::string& interpolation, const std::optional<double>& duration_s,
                    const std::optional<double>& sample_time_s, const std::optional<std::string>& solver,
                    const std::optional<double>& rtol, const std::optional<double>& atol,
                    const std::optional<double>& step_s, const std::optional<VecX>& initial_state,
                    const std::optional<VecX>& current_ned_m_s, const std::optional<fs::path>& scenario) {
  const ArgNames names = PyNames("simulate");
  SimulateRequest r;
  r.vehicle = VehicleArg(vehicle_arg);
  if (scenario) r.scenario_file = Str(*scenario);
  r.voltages = voltages;
  const InputSchedule::Interpolation interp = ParseInterpolation(interpolation, names.where);
  if (input_times || input_commands) {
    if (!input_times || !input_commands) Bad("simulate: input_times and input_commands go together");
    if (input_commands->rows() != input_times->size()) {
      Bad(fmt::format(
          "simulate: input_commands is {}x{}, expected {}x{} (one row per time, one column per thruster)",
          input_commands->rows(), input_commands->cols(), input_times->size(), input_commands->cols()));
    }
    InputSchedule s;
    for (Eigen::Index k = 0; k < input_times->size(); ++k) {
      s.times_s.push_back((*input_times)(k));
      s.commands_V.push_back(input_commands->row(k).transpose());
    }
    s.interpolation = interp;
    r.inputs = std::move(s);
  }
  if (initial_state) r.initial_state = SizedVector(*initial_state, 12, "simulate: initial_state");
  if (current_ned_m_s) r.current_ned_m_s = SizedVector(*current_ned_m_s, 3, "simulate: current_ned_m_s");
  r.duration_s = duration_s;
  r.sample_time_s = sample_time_s;
  if (solver) r.solver = ParseSolverKind(*solver, names.where);
  r.rtol = rtol;
  r.atol = atol;
  r.rk4_step_s = step_s;
  const SimulateSetup setup = BuildSimulation(r, names);
  ShowWarnings(setup.warnings);
  SimulationResult result;
  {
    py::gil_scoped_release release;
    result = Simulate(setup.model, setup.scenario);
  }
  return SimulationDict(result);
}

// path_limits: {'speed_m_s', 'acceleration_m_s2', 'angular_rate_rad_s', 'angular_accel_rad_s2'}.
PathLimits PathLimitsArg(const py::dict& d) {
  PathLimits limits;
  for (const auto& [key, value] : d) {
    const std::string k = py::str(key);
    const double x = value.cast<double>();
    if (k == "speed_m_s") {
      limits.speed_m_s = x;
    } else if (k == "acceleration_m_s2") {
      limits.acceleration_m_s2 = x;
    } else if (k == "angular_rate_rad_s") {
      limits.angular_rate_rad_s = x;
    } else if (k == "angular_accel_rad_s2") {
      limits.angular_accel_rad_s2 = x;
    } else {
      Bad(fmt::format(
          "run_closed_loop: path_limits: unknown key '{}' (allowed: speed_m_s, acceleration_m_s2, "
          "angular_rate_rad_s, angular_accel_rad_s2)",
          k));
    }
  }
  return limits;
}

// waypoints: [{'pose': 6 numbers or {name: value}, 'hold_s': s}, ...].
std::vector<Waypoint> WaypointsArg(const py::list& list) {
  std::vector<Waypoint> wps;
  for (const auto& item : list) {
    if (!py::isinstance<py::dict>(item))
      Bad("run_closed_loop: waypoints: each is a dict {'pose': ..., 'hold_s': s}");
    const py::dict d = item.cast<py::dict>();
    if (!d.contains("pose")) Bad("run_closed_loop: waypoints: each needs a 'pose'");
    Waypoint w;
    w.pose = PoseArg(d["pose"], "run_closed_loop: waypoints: pose");
    if (d.contains("hold_s")) w.hold_s = d["hold_s"].cast<double>();
    for (const auto& [key, value] : d) {
      const std::string k = py::str(key);
      if (k != "pose" && k != "hold_s") Bad(fmt::format("run_closed_loop: waypoints: unknown key '{}'", k));
    }
    wps.push_back(w);
  }
  return wps;
}

py::dict RunClosedLoopPy(const py::object& controller, const std::string& preset,
                         const std::optional<py::dict>& gains, const std::string& label,
                         const py::object& vehicle_arg, const std::optional<fs::path>& scenario,
                         const py::object& target, bool decoupled, const std::optional<py::list>& waypoints,
                         const std::optional<py::dict>& path_limits, const std::optional<double>& duration_s,
                         const std::optional<double>& control_period_s,
                         const std::optional<int>& plant_substeps, const std::optional<VecX>& initial_state,
                         const std::optional<VecX>& current_ned_m_s,
                         const std::optional<std::string>& allocation,
                         const std::optional<VecX>& allocation_weights, const std::optional<VecX>& noise_std,
                         const std::optional<std::uint64_t>& noise_seed) {
  const ArgNames names = PyNames("run_closed_loop");
  ClosedLoopRequest r;
  r.vehicle = VehicleArg(vehicle_arg);
  if (scenario) r.scenario_file = Str(*scenario);
  if (!target.is_none()) r.target = PoseArg(target, "run_closed_loop: target");
  r.decoupled = decoupled;
  if (waypoints) r.waypoints = WaypointsArg(*waypoints);
  if (path_limits) r.path_limits = PathLimitsArg(*path_limits);
  r.duration_s = duration_s;
  r.control_period_s = control_period_s;
  r.plant_substeps = plant_substeps;
  if (initial_state) r.initial_state = SizedVector(*initial_state, 12, "run_closed_loop: initial_state");
  if (current_ned_m_s) {
    r.current_ned_m_s = SizedVector(*current_ned_m_s, 3, "run_closed_loop: current_ned_m_s");
  }
  if (allocation) {
    try {
      r.allocation = ParseAllocation(*allocation);
    } catch (const InputError& e) {
      names.Fail("allocation", e.what());
    }
  }
  r.allocation_weights = allocation_weights;
  if (noise_std) r.noise_std = SizedVector(*noise_std, 12, "run_closed_loop: noise_std");
  r.noise_seed = noise_seed;
  const auto setup = BuildClosedLoopSetup(r, names);
  ShowWarnings(setup->warnings);

  ControllerSpec spec;
  if (!py::isinstance<py::str>(controller)) {
    // Its parameters are its constructor's: the presets and gains are the built-in types'.
    if (!preset.empty())
      names.Fail("preset", "applies to the built-in controller types, not a Python controller");
    if (gains) names.Fail("gains", "apply to the built-in controller types, not a Python controller");
    spec = PythonControllerSpec(controller, label, true, names("controller"));
  } else {
    spec = ResolveController(setup->file, controller.cast<std::string>(), preset, names);
    if (!label.empty()) spec.label = label;
  }
  if (gains) {
    for (const auto& [key, value] : *gains) {
      // One number (also a numpy scalar) for every degree of freedom, or a sequence of 1 or 6.
      const VecX v =
          py::hasattr(value, "__len__") ? value.cast<VecX>() : VecX(VecX::Constant(1, value.cast<double>()));
      SetControllerGain(&spec, py::str(key), v);
    }
  }
  const Model& model = setup->model;
  const ClosedLoopScenario& sc = setup->file.scenario;
  const auto ctrl = MakeController(spec, model);
  const Allocator allocator(model, setup->file.allocation, setup->file.allocation_weights);
  ClosedLoopResult result;
  {
    py::gil_scoped_release release;
    result = RunClosedLoop(model, *ctrl, allocator, sc);
  }
  py::dict d;
  d["label"] = ControllerLabel(spec);
  d["t"] = ReadOnly(result.t);
  d["states"] = Rows(result.states);
  d["commands"] = Rows(result.commands);
  d["reference"] = Rows(result.reference);
  d["tau_demand"] = Rows(result.tau_demand);
  d["tau_unmet"] = Rows(result.tau_unmet);
  d["saturated_samples"] = result.saturated_samples;
  d["control_period_s"] = sc.control_period_s;
  d["wall_time_s"] = result.wall_time_s;
  d["diagnostics"] = ctrl->Diagnostics();
  d["metrics"] = MetricsDict(ComputeMetrics(result, sc.control_period_s));
  d["observation"] = ObservationName(sc.observation);
  d["thrust"] = Rows(result.thrust);
  d["extension_names"] = result.extension_names;
  d["extension"] = Rows(result.extension);
  d["estimate"] = Rows(result.estimate);
  d["nees"] = ReadOnly(result.nees);
  d["events"] = result.events;
  return d;
}

}  // namespace

void BindRuns(py::module_& m) {
  m.def("simulate", &SimulatePy, kSimulateDoc, "vehicle"_a = py::none(), "voltages"_a = py::none(),
        "input_times"_a = py::none(), "input_commands"_a = py::none(), "interpolation"_a = "previous",
        "duration_s"_a = py::none(), "sample_time_s"_a = py::none(), "solver"_a = py::none(),
        "rtol"_a = py::none(), "atol"_a = py::none(), "step_s"_a = py::none(), "initial_state"_a = py::none(),
        "current_ned_m_s"_a = py::none(), "scenario"_a = py::none());

  m.def(
      "write_result",
      [](const py::dict& result, const fs::path& path) {
        WriteResult(SimulationFromDict(result), Str(path));
      },
      "result"_a, "path"_a,
      "Writes a run's t, states, commands (a dict as simulate returns) as CSV (.csv: t, x..r, u1..un) or MAT "
      "(.mat: t, eout, bout, u as the book's scripts name them), atomically. RunError for a non-finite "
      "value.");
  m.def(
      "read_result",
      [](const fs::path& path) {
        const std::string p = Str(path);
        return SimulationDict(HasMatExtension(p) ? ReadResultMat(p) : ReadResultCsv(p));
      },
      "path"_a,
      "Reads a result file (.csv or .mat as write_result writes them): {t, states, commands, ...}.");

  m.def("controller_types", &ControllerTypes,
        "The controller types, in the order `rovbench compare` runs them.");
  m.def("controller_presets", &ControllerPresets, "type"_a, "The gain presets of a type, its default first.");
  m.def("controller_gain_names", &ControllerGainNames, "type"_a,
        "The gains a type takes, with units and sizes, e.g. 'kp [N/m, N m/rad] (6)'.");
  m.def("run_closed_loop", &RunClosedLoopPy, kClosedLoopDoc, "controller"_a = "pid-p", "preset"_a = "",
        "gains"_a = py::none(), "label"_a = "", "vehicle"_a = py::none(), "scenario"_a = py::none(),
        "target"_a = py::none(), "decoupled"_a = false, "waypoints"_a = py::none(),
        "path_limits"_a = py::none(), "duration_s"_a = py::none(), "control_period_s"_a = py::none(),
        "plant_substeps"_a = py::none(), "initial_state"_a = py::none(), "current_ned_m_s"_a = py::none(),
        "allocation"_a = py::none(), "allocation_weights"_a = py::none(), "noise_std"_a = py::none(),
        "noise_seed"_a = py::none());
  m.def(
      "closed_loop_metrics",
      [](const VecX& t, const MatX& states, const MatX& commands, const MatX& reference,
         double control_period_s, long saturated_samples) {
        const Eigen::Index N = t.size();
        if (states.rows() != N || states.cols() != 12) {
          Bad(fmt::format("closed_loop_metrics: states is {}x{}, expected {}x12", states.rows(),
                          states.cols(), N));
        }
        if (commands.rows() != N) {
          Bad(fmt::format("closed_loop_metrics: commands has {} rows, expected {}", commands.rows(), N));
        }
        if (reference.rows() != N || reference.cols() != 6) {
          Bad(fmt::format("closed_loop_metrics: reference is {}x{}, expected {}x6", reference.rows(),
                          reference.cols(), N));
        }
        ClosedLoopResult r;
        r.t = t;
        r.states = states.transpose();
        r.commands = commands.transpose();
        r.reference = reference.transpose();
        r.saturated_samples = saturated_samples;
        return MetricsDict(ComputeMetrics(r, control_period_s));
      },
      kMetricsDoc, "t"_a, "states"_a, "commands"_a, "reference"_a, "control_period_s"_a,
      "saturated_samples"_a = 0);
}

}  // namespace rovbench::python
