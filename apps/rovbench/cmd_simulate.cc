// rovbench simulate: one open-loop run of the nonlinear model (book Sects. 2.7, 3.7).
#include <fmt/format.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_util.h"
#include "closed_loop_setup.h"
#include "commands.h"
#include "rovbench/app/requests.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/results.h"
#include "rovbench/report/plot.h"
#include "rovbench/sim/simulator.h"

namespace rovbench::cli {

namespace {

struct SimulateFlags {
  std::string vehicle, scenario, out, plot, voltages, initial, solver;
  std::optional<double> duration, sample_time, rtol, atol, step;
  bool quiet = false;
};

VecX ToVec(const std::vector<double>& v) {
  return Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size()));
}

int Run(const SimulateFlags& f) {
  SimulateRequest req;
  req.vehicle.file = f.vehicle;
  req.scenario_file = f.scenario;
  if (!f.voltages.empty()) req.voltages = ToVec(ParseNumbers(f.voltages, "--voltages"));
  if (!f.initial.empty()) {
    const std::vector<double> x0 = ParseNumbers(f.initial, "--initial");
    if (x0.size() != 12) {
      throw InputError(
          fmt::format("--initial: expected 12 values x,y,z,phi,theta,psi,u,v,w,p,q,r, got {}", x0.size()));
    }
    req.initial_state = ToVec(x0);
  }
  req.duration_s = f.duration;
  req.sample_time_s = f.sample_time;
  if (!f.solver.empty()) req.solver = ParseSolverKind(f.solver, "--solver");
  req.rtol = f.rtol;
  req.atol = f.atol;
  req.rk4_step_s = f.step;
  const SimulateSetup setup = BuildSimulation(req, ArgNames{CliNames().name, "command line"});
  PrintWarnings(setup.warnings);
  const Model& model = setup.model;
  const Vehicle& vehicle = model.vehicle;
  const Scenario& sc = setup.scenario;
  const int n = vehicle.thruster_count();

  // Check the output names before spending time on the run.
  if (!f.out.empty()) {
    const std::string ext = f.out.size() >= 4 ? f.out.substr(f.out.size() - 4) : "";
    if (ext != ".csv" && ext != ".mat") {
      throw InputError(fmt::format("--out: '{}' must end in .csv or .mat", f.out));
    }
  }
  if (!f.plot.empty() && (f.plot.size() < 4 || f.plot.substr(f.plot.size() - 4) != ".png")) {
    throw InputError(fmt::format("--plot: '{}' must end in .png", f.plot));
  }

  const SimulationResult r = Simulate(model, sc);
  if (!f.out.empty()) WriteResult(r, f.out);
  if (!f.plot.empty()) {
    std::string cmd;
    const VecX c0 = sc.inputs.At(0.0);
    for (Eigen::Index i = 0; i < c0.size(); ++i) cmd += (i ? ", " : "") + fmt::format("{:g}", c0(i));
    PlotOpenLoop(r, f.plot, fmt::format("{}: open loop, commands at t = 0: [{}] V", vehicle.name, cmd));
  }
  if (!f.quiet) {
    const Vec12 xf = r.states.col(r.samples() - 1);
    fmt::print("vehicle     {} ({} thrusters)\n", vehicle.name, n);
    fmt::print("solver      {} (rtol {:g}, atol {:g}{}), {} steps, {} rhs evaluations\n",
               SolverName(sc.solver.kind), sc.solver.rtol, sc.solver.atol,
               sc.solver.kind == SolverKind::Rk4 ? fmt::format(", step {:g} s", sc.solver.rk4_step_s) : "",
               r.steps, r.rhs_evaluations);
    fmt::print("final time  {:g} s, {} samples every {:g} s\n", r.t(r.samples() - 1), r.samples(),
               sc.sample_time_s);
    fmt::print(
        "position    x {:.4f} m, y {:.4f} m, z {:.4f} m, phi {:.5f} rad, theta {:.5f} rad, psi {:.5f} rad\n",
        xf(0), xf(1), xf(2), xf(3), xf(4), xf(5));
    fmt::print(
        "velocity    u {:.4f} m/s, v {:.4f} m/s, w {:.4f} m/s, p {:.5f} rad/s, q {:.5f} rad/s, r {:.5f} "
        "rad/s\n",
        xf(6), xf(7), xf(8), xf(9), xf(10), xf(11));
    fmt::print("wall time   {:.3f} ms\n", r.wall_time_s * 1e3);
    if (!f.out.empty()) fmt::print("wrote       {}\n", f.out);
    if (!f.plot.empty()) fmt::print("wrote       {}\n", f.plot);
  }
  return 0;
}

}  // namespace

Action AddSimulate(CLI::App& app) {
  auto f = std::make_shared<SimulateFlags>();
  auto* sim = app.add_subcommand("simulate", "Run an open-loop simulation of the nonlinear 6-DOF model");
  sim->add_option("--vehicle", f->vehicle, "Vehicle file (YAML); default: the built-in benchmark ROV");
  sim->add_option("--scenario", f->scenario,
                  "Scenario file (YAML): inputs, initial state, current, disturbance, solver");
  sim->add_option("--voltages", f->voltages,
                  "Constant thruster commands v1,...,vn [V] (overrides the scenario's inputs)");
  sim->add_option("--duration", f->duration, "Simulated time [s] (default 300)");
  sim->add_option("--sample-time", f->sample_time, "Spacing of the result rows [s] (default 0.1)");
  sim->add_option("--solver", f->solver, "dopri5 (adaptive, default) or rk4 (fixed step)")
      ->check(CLI::IsMember({"dopri5", "rk4"}));
  sim->add_option("--rtol", f->rtol, "Relative tolerance of dopri5 (default 1e-3, as the book's ode45)");
  sim->add_option("--atol", f->atol, "Absolute tolerance of dopri5 (default 1e-6)");
  sim->add_option("--step", f->step, "Step of rk4 [s] (default 0.01)");
  sim->add_option("--initial", f->initial,
                  "Initial state x,y,z,phi,theta,psi,u,v,w,p,q,r [m, rad, m/s, rad/s]");
  sim->add_option("--out", f->out, "Result file: .csv (t, 12 states, commands) or .mat (t, eout, bout, u)");
  sim->add_option("--plot", f->plot, "PNG of positions and velocities (the book's Figs. 2.24-2.25)");
  sim->add_flag("--quiet", f->quiet, "Print nothing on success");
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
