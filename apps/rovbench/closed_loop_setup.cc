#include "closed_loop_setup.h"

#include <fmt/format.h>

#include "cli_util.h"
#include "rovbench/common/errors.h"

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

const ArgNames& CliNames() {
  // The request's fields as the flags spell them; a field without a flag of its own keeps its name.
  static const ArgNames names{[](const std::string& field) -> std::string {
                                if (field == "controller") return "--controller/--preset";
                                if (field == "preset") return "--preset";
                                if (field == "voltages") return "--voltages";
                                if (field == "initial_state") return "--initial";
                                if (field == "allocation") return "--allocation";
                                return field;
                              },
                              ""};
  return names;
}

std::unique_ptr<ClosedLoopSetup> BuildClosedLoopSetup(const ClosedLoopFlags& f) {
  ClosedLoopRequest r;
  r.vehicle.file = f.vehicle;
  r.scenario_file = f.scenario;
  if (f.duration_opt->count() > 0) r.duration_s = f.duration;
  if (f.period_opt->count() > 0) r.control_period_s = f.period;
  if (f.initial_opt->count() > 0) r.initial_state = ParseNamedStates(f.initial, "--initial");
  if (f.current_opt->count() > 0)
    r.current_ned_m_s = ParseVector(f.current, "--current", 3, "north, east, down [m/s]");
  if (f.allocation_opt->count() > 0) r.allocation = ParseAllocation(f.allocation);
  if (f.target_opt->count() > 0) {
    const Vec12 t = ParseNamedStates(f.target, "--target");
    if (!t.tail<6>().isZero(0.0)) throw InputError("--target: names x, y, z, phi, theta, psi only (a pose)");
    r.target = t.head<6>();
  }
  r.decoupled = f.decoupled;
  auto setup = rovbench::BuildClosedLoopSetup(r, CliNames());
  PrintWarnings(setup->warnings);
  return setup;
}

ControllerSpec ResolveController(const ControlScenario& file, const std::string& name,
                                 const std::string& preset) {
  return rovbench::ResolveController(file, name, preset, CliNames());
}

void RequireExtension(const std::string& file, const std::string& ext, const std::string& flag) {
  if (file.size() < ext.size() + 1 || file.substr(file.size() - ext.size()) != ext) {
    throw InputError(fmt::format("{}: '{}' must end in {}", flag, file, ext));
  }
}

}  // namespace rovbench::cli
