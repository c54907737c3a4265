// rovbench compare: every controller on the same vehicle, task and environment (book Chapter 4's
// comparison), as one table and one overlay plot.
#include <fmt/format.h>

#include <cstdio>
#include <fstream>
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
#include "rovbench/io/atomic_file.h"
#include "rovbench/report/comparison_report.h"
#include "rovbench/report/plot.h"

namespace rovbench::cli {

namespace {

struct CompareFlags {
  ClosedLoopFlags loop;
  ExternalFlags external;
  std::string controllers, format = "text", out, plot;
  bool quiet = false;
};

int Run(const CompareFlags& f) {
  const ComparisonFormat format = ParseComparisonFormat(f.format);
  if (!f.plot.empty()) RequireExtension(f.plot, ".png", "--plot");
  const auto setup = BuildClosedLoopSetup(f.loop);
  const Model& model = setup->model;
  const ControlScenario& file = setup->file;

  // Plugins first: --controllers may name their types.
  const std::optional<ControllerSpec> external = LoadExternal(f.external);
  // The controllers: --controllers, else the scenario's list, else every type with its defaults; an
  // --exec or --python controller joins them last.
  std::vector<ControllerSpec> specs;
  if (!f.controllers.empty()) {
    for (const std::string& name : SplitNames(f.controllers, "--controllers"))
      specs.push_back(ResolveController(file, name, ""));
  } else if (!file.controllers.empty()) {
    specs = file.controllers;
  } else {
    for (const std::string& type : ControllerTypes()) specs.push_back(ResolveController(file, type, ""));
  }
  if (external) specs.push_back(*external);
  std::vector<std::string> labels;
  for (const ControllerSpec& s : specs) {
    const std::string label = ControllerLabel(s);
    if (std::find(labels.begin(), labels.end(), label) != labels.end()) {
      throw InputError(fmt::format("--controllers: '{}' is listed twice", label));
    }
    labels.push_back(label);
  }
  // Build them all before running any, so that a bad gain fails before minutes of simulation.
  std::vector<std::unique_ptr<Controller>> controllers;
  for (const ControllerSpec& s : specs) controllers.push_back(MakeController(s, model));

  const Allocator allocator(model, file.allocation, file.allocation_weights);
  const ClosedLoopScenario& sc = file.scenario;
  Comparison table;
  table.vehicle = fmt::format("{} ({})", model.vehicle.name, setup->vehicle_source);
  const Vec3 c = sc.environment.current_ned_m_s;
  table.task = fmt::format("{}; current N {:g}, E {:g}, D {:g} m/s; {} allocation; {:g} s at {:g} Hz",
                           setup->task, c(0), c(1), c(2), AllocationName(file.allocation), sc.duration_s,
                           1.0 / sc.control_period_s);
  // What the scenario adds to the book's plant (nothing for the book's settings: the line stays).
  if (const std::string extra = DescribePlantOptions(model, sc); !extra.empty()) table.task += "; " + extra;
  std::vector<ClosedLoopResult> results(specs.size());
  std::vector<LabelledRun> plotted;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    ComparisonRun row;
    row.label = labels[i];
    try {
      results[i] = RunClosedLoop(model, *controllers[i], allocator, sc);
      row.metrics = ComputeMetrics(results[i], sc.control_period_s);
      row.wall_time_s = results[i].wall_time_s;
      row.diagnostics = controllers[i]->Diagnostics();
      plotted.push_back({labels[i], &results[i]});
    } catch (const RunError& e) {
      // A controller that loses the vehicle is a result of the comparison, not an end to it.
      row.ok = false;
      row.failure = e.what();
      fmt::print(stderr, "rovbench: {} failed: {}\n", labels[i], e.what());
    }
    table.runs.push_back(row);
  }

  const std::string text = FormatComparison(table, format);
  if (!f.out.empty()) {
    WriteTextAtomically(f.out, text);  // IoError with the system's reason when the write is refused
  }
  if (!f.plot.empty()) {
    if (plotted.empty()) throw RunError("--plot: every controller failed, nothing to plot");
    PlotComparison(plotted, f.plot, fmt::format("{}: {}", model.vehicle.name, setup->task));
  }
  if (!f.quiet) {
    fmt::print("{}", text);
    if (format == ComparisonFormat::Text) {
      if (!f.out.empty()) fmt::print("\nwrote    {}\n", f.out);
      if (!f.plot.empty()) fmt::print("{}wrote    {}\n", f.out.empty() ? "\n" : "", f.plot);
    }
  }
  return 0;
}

}  // namespace

Action AddCompare(CLI::App& app) {
  auto f = std::make_shared<CompareFlags>();
  auto* c = app.add_subcommand(
      "compare", "Run every controller on the same task and print a table of metrics (Chapter 4)");
  AddClosedLoopFlags(c, &f->loop);
  c->add_option("--controllers", f->controllers,
                fmt::format("Comma-separated types ({}) or labels from the scenario; default: the scenario's "
                            "list, else every type",
                            fmt::join(ControllerTypes(), ", ")));
  AddExternalFlags(c, &f->external);
  c->add_option("--format", f->format, "text (default), markdown, csv, json");
  c->add_option("--out", f->out, "Also write the table to this file");
  c->add_option("--plot", f->plot, "PNG with every run overlaid (positions, velocities, effort)");
  c->add_flag("--quiet", f->quiet, "Print nothing on success");
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
