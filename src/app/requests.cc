#include "rovbench/app/requests.h"

#include <fmt/format.h>

#include <cmath>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/io/vehicle_yaml.h"

namespace rovbench {

void ArgNames::Fail(const std::string& field, const std::string& what) const {
  throw InputError(fmt::format("{}: {}", (*this)(field), what));
}

VehicleSetup BuildVehicle(const VehicleRequest& r) {
  VehicleSetup s;
  if (!r.file.empty()) {
    s.source = r.file;
    s.model = MakeModel(LoadVehicle(r.file), r.file);
  } else if (r.vehicle) {
    s.source = r.source;
    s.model = MakeModel(*r.vehicle, r.source);
  } else {
    s.source = "built-in vehicle";
    s.model = MakeModel(BenchmarkVehicle(), s.source);
  }
  s.warnings = VehicleWarnings(s.model.vehicle, s.source);
  return s;
}

SimulateSetup BuildSimulation(const SimulateRequest& r, const ArgNames& names) {
  VehicleSetup v = BuildVehicle(r.vehicle);
  const int n = v.model.vehicle.thruster_count();
  Scenario sc = r.scenario_file.empty() ? Scenario{} : LoadScenario(r.scenario_file, n);
  if (r.voltages && r.inputs)
    names.Fail("voltages", "give constant voltages or a schedule of inputs, not both");
  if (r.voltages) {
    if (r.voltages->size() != n) {
      names.Fail("voltages", fmt::format("{} values given, the vehicle '{}' has {} thrusters",
                                         r.voltages->size(), v.model.vehicle.name, n));
    }
    sc.inputs = InputSchedule::Constant(*r.voltages);
  }
  if (r.inputs) sc.inputs = *r.inputs;
  if (sc.inputs.times_s.empty()) sc.inputs = InputSchedule::Constant(VecX::Zero(n));
  if (r.initial_state) sc.initial_state = *r.initial_state;
  if (r.current_ned_m_s) sc.environment.current_ned_m_s = *r.current_ned_m_s;
  if (r.duration_s) sc.duration_s = *r.duration_s;
  if (r.sample_time_s) sc.sample_time_s = *r.sample_time_s;
  if (r.solver) sc.solver.kind = *r.solver;
  if (r.rtol) sc.solver.rtol = *r.rtol;
  if (r.atol) sc.solver.atol = *r.atol;
  if (r.rk4_step_s) sc.solver.rk4_step_s = *r.rk4_step_s;
  ValidateScenario(sc, n, r.scenario_file.empty() ? names.where : r.scenario_file);
  return {std::move(v.source), std::move(v.model), std::move(v.warnings), std::move(sc)};
}

std::unique_ptr<ClosedLoopSetup> BuildClosedLoopSetup(const ClosedLoopRequest& r, const ArgNames& names) {
  VehicleSetup v = BuildVehicle(r.vehicle);
  auto s = std::make_unique<ClosedLoopSetup>(
      ClosedLoopSetup{std::move(v.source), std::move(v.model), std::move(v.warnings), {}, {}});
  const int n = s->model.vehicle.thruster_count();
  ControlScenario& file = s->file;
  if (!r.scenario_file.empty()) {
    file = LoadControlScenario(r.scenario_file, n);
  } else {
    file.scenario = BookTaskScenario();
  }
  ClosedLoopScenario& sc = file.scenario;
  if (r.duration_s) sc.duration_s = *r.duration_s;
  if (r.control_period_s) sc.control_period_s = *r.control_period_s;
  if (r.plant_substeps) sc.plant_substeps = *r.plant_substeps;
  if (r.plant_solver) sc.plant_solver.kind = *r.plant_solver;
  if (r.initial_state) sc.initial_state = *r.initial_state;
  if (r.current_ned_m_s) sc.environment.current_ned_m_s = *r.current_ned_m_s;
  if (r.allocation) {
    file.allocation = *r.allocation;
    file.allocation_weights.resize(0);
  }
  if (r.allocation_weights) {
    if (r.allocation_weights->size() != n) {
      names.Fail("allocation_weights", fmt::format("{} weights given, the vehicle has {} thrusters",
                                                   r.allocation_weights->size(), n));
    }
    file.allocation_weights = *r.allocation_weights;
  }
  if (r.noise_std) sc.noise_std = *r.noise_std;
  if (r.noise_seed) sc.noise_seed = *r.noise_seed;

  const PathLimits limits = r.path_limits.value_or(PathLimits{});
  if (r.waypoints) {
    if (r.target || r.decoupled)
      names.Fail("waypoints", "give waypoints, or a target (optionally decoupled)");
    sc.reference = ReferenceTrajectory::Waypoints(sc.initial_state.head<6>(), *r.waypoints, limits);
  } else if (r.target || r.decoupled) {
    // `decoupled` alone applies the manoeuvre to the file's (or the book's) final pose.
    const Vec6 goal = r.target.value_or(sc.reference.final_pose());
    sc.reference = r.decoupled
                       ? ReferenceTrajectory::DecoupledManoeuvre(sc.initial_state.head<6>(), goal, limits)
                       : ReferenceTrajectory::Setpoint(goal);
  }
  ValidateClosedLoopScenario(sc, r.scenario_file.empty() ? names.where : r.scenario_file);
  const Vec6 p = sc.reference.final_pose();
  s->task = fmt::format("{} to x {:g}, y {:g}, z {:g} m, psi {:g} rad", sc.reference.kind(), p(0), p(1), p(2),
                        WrapAngle(p(5)));
  return s;
}

ControllerSpec ResolveController(const ControlScenario& file, const std::string& name,
                                 const std::string& preset, const ArgNames& names) {
  for (const ControllerSpec& c : file.controllers) {
    if (ControllerLabel(c) == name) {
      if (!preset.empty()) {
        names.Fail(
            "preset",
            fmt::format("'{}' names a controller of the scenario file, which sets its own preset", name));
      }
      return c;
    }
  }
  ControllerSpec spec;
  spec.type = name;
  spec.preset = preset;
  try {
    ControllerLabel(spec);  // checks the type and the preset
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", names("controller"), e.what()));
  }
  return spec;
}

void SetControllerGain(ControllerSpec* spec, const std::string& gain, const VecX& value) {
  CheckControllerGain(spec->type, gain, value);
  for (auto& [name, old] : spec->gains) {
    if (name == gain) {
      old = value;
      return;
    }
  }
  spec->gains.emplace_back(gain, value);
}

InputSchedule::Interpolation ParseInterpolation(const std::string& name, const std::string& what) {
  if (name == "previous") return InputSchedule::Interpolation::Previous;
  if (name == "linear") return InputSchedule::Interpolation::Linear;
  throw InputError(fmt::format("{}: interpolation '{}' (expected 'previous' or 'linear')", what, name));
}

SensorSuite ParseSensorNoise(const std::string& name, double scale, const std::string& what) {
  if (name != "none" && name != "book")
    throw InputError(fmt::format("{}: '{}' is not none or book", what, name));
  if (!std::isfinite(scale) || scale < 0.0) {
    throw InputError(fmt::format("{}: the noise scale must be a finite number >= 0, got {}", what, scale));
  }
  SensorSuite s = name == "book" ? NoisyBookSensors() : BookSensors();
  for (SensorChannel& c : s.channels) c.noise_std *= scale;
  return s;
}

ControllerDesign ParseControllerDesign(const std::string& name, const std::string& what) {
  if (name == "nominal") return ControllerDesign::Nominal;
  if (name == "drawn") return ControllerDesign::Drawn;
  throw InputError(fmt::format("{}: unknown '{}' (expected nominal or drawn)", what, name));
}

BookPlane ParseBookPlane(const std::string& name, const std::string& what) {
  if (name == "vertical") return BookPlane::Vertical;
  if (name == "horizontal") return BookPlane::Horizontal;
  throw InputError(fmt::format("{}: plane '{}' (expected vertical or horizontal)", what, name));
}

}  // namespace rovbench
