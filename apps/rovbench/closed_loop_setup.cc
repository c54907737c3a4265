#include "closed_loop_setup.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "cli_util.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/model/errors.h"

namespace rovbench::cli {

void AddClosedLoopFlags(CLI::App* c, ClosedLoopFlags* f) {
  c->add_option("--vehicle", f->vehicle, "Vehicle file (YAML); default: the built-in benchmark ROV");
  c->add_option(
      "--scenario", f->scenario,
      "Closed-loop scenario (YAML: reference, current, disturbance, noise, allocation, controllers); "
      "the flags below override it");
  f->target_opt = c->add_option("--target", f->target,
                                "Set-point name=value over x,y,z,phi,theta,psi [m, rad] (default x=2,y=2)");
  c->add_flag("--decoupled", f->decoupled,
              "Reach --target by the decoupled manoeuvre of Fig. 1.3 instead of a step");
  f->initial_opt =
      c->add_option("--initial", f->initial, "Initial state name=value over x..r (rest at the origin)");
  f->current_opt = c->add_option("--current", f->current, "Ocean current north,east,down [m/s]");
  f->allocation_opt =
      c->add_option("--allocation", f->allocation, "pseudoinverse (default), weighted, constrained");
  f->duration_opt = c->add_option("--duration", f->duration, "Simulated time [s] (300)");
  f->period_opt = c->add_option("--control-period", f->period, "Controller sample time [s] (0.01)");
}

std::unique_ptr<ClosedLoopSetup> BuildClosedLoopSetup(const ClosedLoopFlags& f) {
  const Vehicle vehicle = f.vehicle.empty() ? BenchmarkVehicle() : LoadVehicle(f.vehicle);
  const std::string source = f.vehicle.empty() ? "built-in vehicle" : f.vehicle;
  auto s = std::make_unique<ClosedLoopSetup>(ClosedLoopSetup{source, MakeModel(vehicle, source), {}, {}});
  const int n = vehicle.thruster_count();
  ControlScenario& file = s->file;
  if (!f.scenario.empty()) {
    file = LoadControlScenario(f.scenario, n);
  } else {
    file.scenario.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  }
  ClosedLoopScenario& sc = file.scenario;
  if (f.duration_opt->count() > 0) sc.duration_s = f.duration;
  if (f.period_opt->count() > 0) sc.control_period_s = f.period;
  if (f.initial_opt->count() > 0) sc.initial_state = ParseNamedStates(f.initial, "--initial");
  if (f.current_opt->count() > 0)
    sc.environment.current_ned_m_s = ParseVector(f.current, "--current", 3, "north, east, down [m/s]");
  if (f.allocation_opt->count() > 0) {
    file.allocation = ParseAllocation(f.allocation);
    file.allocation_weights.resize(0);
  }
  if (f.target_opt->count() > 0 || f.decoupled) {
    // --decoupled alone applies the manoeuvre to the file's (or the book's) final pose.
    Vec6 target = sc.reference.final_pose();
    if (f.target_opt->count() > 0) {
      const Vec12 t = ParseNamedStates(f.target, "--target");
      if (!t.tail<6>().isZero(0.0))
        throw InputError("--target: names x, y, z, phi, theta, psi only (a pose)");
      target = t.head<6>();
    }
    sc.reference = f.decoupled
                       ? ReferenceTrajectory::DecoupledManoeuvre(sc.initial_state.head<6>(), target, {})
                       : ReferenceTrajectory::Setpoint(target);
  }
  ValidateClosedLoopScenario(sc, f.scenario.empty() ? "" : f.scenario);
  const Vec6 p = sc.reference.final_pose();
  s->task = fmt::format("{} to x {:g}, y {:g}, z {:g} m, psi {:g} rad", sc.reference.kind(), p(0), p(1), p(2),
                        std::remainder(p(5), 2.0 * std::numbers::pi));
  return s;
}

ControllerSpec ResolveController(const ControlScenario& file, const std::string& name,
                                 const std::string& preset) {
  for (const ControllerSpec& c : file.controllers) {
    if (ControllerLabel(c) == name) {
      if (!preset.empty()) {
        throw InputError(
            fmt::format("--preset: '{}' names a controller of the scenario file, which sets its own "
                        "preset",
                        name));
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
    throw InputError(fmt::format("--controller/--preset: {}", e.what()));
  }
  return spec;
}

void RequireExtension(const std::string& file, const std::string& ext, const std::string& flag) {
  if (file.size() < ext.size() + 1 || file.substr(file.size() - ext.size()) != ext) {
    throw InputError(fmt::format("{}: '{}' must end in {}", flag, file, ext));
  }
}

}  // namespace rovbench::cli
