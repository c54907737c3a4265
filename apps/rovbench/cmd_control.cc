// rovbench control: one closed-loop run of a controller on the book's task or any set-point
// (Sects. 4.2-4.4), with metrics, a CSV log and a plot (Figs. 4.4-4.5).
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "rovbench/control/controllers.h"
#include "rovbench/control/metrics.h"
#include "rovbench/io/plot.h"
#include "rovbench/io/results.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/model/errors.h"
#include "rovbench/sim/closed_loop.h"

namespace rovbench::cli {

namespace {

struct ControlFlags {
  std::string vehicle, controller = "pid-p", target = "x=2,y=2", initial, current,
                       allocation = "pseudoinverse";
  std::string out, plot;
  double duration = 300.0, period = 0.01;
  bool quiet = false;
};

std::string Metric(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "not settled"; }

int Run(const ControlFlags& f) {
  const Vehicle vehicle = f.vehicle.empty() ? BenchmarkVehicle() : LoadVehicle(f.vehicle);
  const Model model = MakeModel(vehicle, f.vehicle.empty() ? "built-in vehicle" : f.vehicle);
  ClosedLoopScenario sc;
  sc.duration_s = f.duration;
  sc.control_period_s = f.period;
  const Vec12 target = ParseNamedStates(f.target, "--target");
  sc.setpoint.eta = target.head<6>();
  if (!target.tail<6>().isZero(0.0))
    throw InputError("--target: names x, y, z, phi, theta, psi only (a pose)");
  sc.initial_state = ParseNamedStates(f.initial, "--initial");
  if (!f.current.empty())
    sc.environment.current_ned_m_s = ParseVector(f.current, "--current", 3, "north, east, down [m/s]");
  if (!f.out.empty() && (f.out.size() < 4 || f.out.substr(f.out.size() - 4) != ".csv")) {
    throw InputError(fmt::format("--out: '{}' must end in .csv", f.out));
  }
  if (!f.plot.empty() && (f.plot.size() < 4 || f.plot.substr(f.plot.size() - 4) != ".png")) {
    throw InputError(fmt::format("--plot: '{}' must end in .png", f.plot));
  }
  const auto controller = MakeController(f.controller, model);
  const Allocator allocator(model, ParseAllocation(f.allocation));
  const ClosedLoopResult r = RunClosedLoop(model, *controller, allocator, sc);
  const ClosedLoopMetrics m = ComputeMetrics(r, sc.control_period_s);

  SimulationResult log;
  log.t = r.t;
  log.states = r.states;
  log.commands = r.commands;
  if (!f.out.empty()) {
    WriteResultCsv(log, f.out, {"x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d"}, r.reference);
  }
  if (!f.plot.empty()) {
    MatX overlay = MatX::Constant(12, r.samples(), std::numeric_limits<double>::quiet_NaN());
    overlay.topRows(6) = r.reference;
    PlotWithOverlay(log, overlay, "solid: closed loop", "dashed: reference", f.plot,
                    fmt::format("{}: {} to [{}]", vehicle.name, controller->name(), f.target));
  }
  if (!f.quiet) {
    const Vec12 xf = r.states.rightCols<1>();
    fmt::print("controller  {} ({} allocation, {:g} Hz)\n", controller->name(), f.allocation,
               1.0 / sc.control_period_s);
    fmt::print("final pose  x {:.4f} m, y {:.4f} m, z {:.4f} m, phi {:.5f}, theta {:.5f}, psi {:.5f} rad\n",
               xf(0), xf(1), xf(2), xf(3), xf(4), xf(5));
    fmt::print("{:<6} {:>10} {:>10} {:>10} {:>10} {:>12} {:>12} {:>10}\n", "dof", "IAE", "ISE", "ITAE",
               "2-norm", "overshoot %", "settling s", "ss error");
    for (int i = 0; i < 6; ++i) {
      const DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
      fmt::print("{:<6} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g} {:>12} {:>12} {:>10.3g}\n", kStateNames[i],
                 d.iae, d.ise, d.itae, d.error_2norm,
                 d.has_step ? fmt::format("{:.3g}", d.overshoot_pct) : "-",
                 d.has_step ? Metric(d.settling_time_s) : "-", d.steady_state_error);
    }
    fmt::print("effort      int |u| dt = {:.4g} V s, int u^2 dt = {:.4g} V^2 s, saturated {:.3g} s\n",
               m.effort_abs, m.effort_sq, m.time_saturated_s);
    fmt::print("attitude    max |roll| {:.4f} rad, max |pitch| {:.4f} rad\n", m.max_abs_roll,
               m.max_abs_pitch);
    fmt::print("wall time   {:.1f} ms\n", r.wall_time_s * 1e3);
    if (!f.out.empty()) fmt::print("wrote       {}\n", f.out);
    if (!f.plot.empty()) fmt::print("wrote       {}\n", f.plot);
  }
  return 0;
}

}  // namespace

Action AddControl(CLI::App& app) {
  auto f = std::make_shared<ControlFlags>();
  auto* c = app.add_subcommand(
      "control", "Run one controller in closed loop (the book's x_d = y_d = 2 m task by default)");
  c->add_option("--vehicle", f->vehicle, "Vehicle file (YAML); default: the built-in benchmark ROV");
  c->add_option("--controller", f->controller, "pid-p (default), pid-p-book, pd-gravity, backstepping");
  c->add_option("--target", f->target, "Set-point name=value over x,y,z,phi,theta,psi [m, rad] (x=2,y=2)");
  c->add_option("--initial", f->initial, "Initial state name=value over x..r (rest at the origin)");
  c->add_option("--current", f->current, "Ocean current north,east,down [m/s]");
  c->add_option("--allocation", f->allocation, "pseudoinverse (default), weighted, constrained");
  c->add_option("--duration", f->duration, "Simulated time [s] (300)");
  c->add_option("--control-period", f->period, "Controller sample time [s] (0.01)");
  c->add_option("--out", f->out, "CSV: t, 12 states, commands, then x_d, ..., psi_d");
  c->add_option("--plot", f->plot, "PNG of positions and velocities with the reference");
  c->add_flag("--quiet", f->quiet, "Print nothing on success");
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
