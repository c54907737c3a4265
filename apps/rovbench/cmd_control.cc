// rovbench control: one closed-loop run of a controller on the book's task or any set-point
// (Sects. 4.2-4.4), with metrics, a CSV log and a plot (Figs. 4.4-4.5).
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_util.h"
#include "closed_loop_setup.h"
#include "commands.h"
#include "external_flags.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/io/results.h"
#include "rovbench/report/plot.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"

namespace rovbench::cli {

namespace {

struct ControlFlags {
  ClosedLoopFlags loop;
  ExternalFlags external;
  std::string controller = "pid-p", preset, out, plot;
  bool quiet = false;
};

std::string Metric(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "not settled"; }

int Run(const ControlFlags& f) {
  if (!f.out.empty()) RequireExtension(f.out, ".csv", "--out");
  if (!f.plot.empty()) RequireExtension(f.plot, ".png", "--plot");
  const auto setup = BuildClosedLoopSetup(f.loop);
  const Model& model = setup->model;
  const ClosedLoopScenario& sc = setup->file.scenario;
  const std::optional<ControllerSpec> external = LoadExternal(f.external);
  const ControllerSpec spec = external ? *external : ResolveController(setup->file, f.controller, f.preset);
  const auto controller = MakeController(spec, model);
  const Allocator allocator(model, setup->file.allocation, setup->file.allocation_weights);
  const ClosedLoopResult r = RunClosedLoop(model, *controller, allocator, sc);
  const ClosedLoopMetrics m = ComputeMetrics(r, sc.control_period_s);
  const std::string label = ControllerLabel(spec);

  SimulationResult log;
  log.t = r.t;
  log.states = r.states;
  log.commands = r.commands;
  if (!f.out.empty()) WriteClosedLoopCsv(r, f.out);
  if (!f.plot.empty()) {
    MatX overlay = MatX::Constant(12, r.samples(), std::numeric_limits<double>::quiet_NaN());
    overlay.topRows(6) = r.reference;
    PlotWithOverlay(log, overlay, "solid: closed loop", "dashed: reference", f.plot,
                    fmt::format("{}: {}, {}", model.vehicle.name, label, setup->task));
  }
  if (!f.quiet) {
    const Vec12 xf = r.states.rightCols<1>();
    fmt::print("controller  {} ({} allocation, {:g} Hz)\n", label, AllocationName(setup->file.allocation),
               1.0 / sc.control_period_s);
    fmt::print("task        {}\n", setup->task);
    if (const std::string extra = DescribePlantOptions(model, sc); !extra.empty())
      fmt::print("plant       {}\n", extra);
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
    for (const std::string& e : r.events) fmt::print("fault       {}\n", e);
    if (const std::string diag = controller->Diagnostics(); !diag.empty())
      fmt::print("solver      {}\n", diag);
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
  AddClosedLoopFlags(c, &f->loop);
  c->add_option("--controller", f->controller,
                fmt::format("{} (default pid-p), or a label from the scenario's controllers",
                            fmt::join(ControllerTypes(), ", ")));
  std::vector<std::string> presets;
  for (const std::string& type : ControllerTypes()) {
    presets.push_back(fmt::format("{}: {}", type, fmt::join(ControllerPresets(type), "|")));
  }
  c->add_option(
      "--preset", f->preset,
      fmt::format("Gain preset, the first the default ({}); see docs/control.md", fmt::join(presets, "; ")));
  AddExternalFlags(c, &f->external);
  c->add_option("--out", f->out, "CSV: t, 12 states, commands, then x_d, ..., psi_d");
  c->add_option("--plot", f->plot, "PNG of positions and velocities with the reference");
  c->add_flag("--quiet", f->quiet, "Print nothing on success");
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
