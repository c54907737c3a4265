// rovbench analyze: linearise the vehicle (the book's frozen models or the exact Jacobian) and
// report modes, zeros, ranks, condition numbers, interaction and design scaling (book Sects. 1.7,
// 4.1, 4.6.1), with plots.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "rovbench/analysis/linear_prediction.h"
#include "rovbench/analysis/linearize.h"
#include "rovbench/analysis/report.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/mat_interchange.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/report/analysis_plots.h"
#include "rovbench/report/analysis_report.h"
#include "rovbench/report/plot.h"
#include "rovbench/sim/simulator.h"

namespace rovbench::cli {

namespace {

struct AnalyzeFlags {
  std::string vehicle, model = "full", method = "book", plane, operating_point, inputs, format = "text",
                       plots, out, mat_out;
  std::string frequency_grid = "-5,2,100", step_inputs;
  int book_states = 6;
  double scaling_frequency = 0.38;
  double duration = 300.0;
};

VecX ParseCommands(const std::string& text, int n, const char* flag) {
  if (text.empty()) return VecX::Zero(n);
  return ParseVector(text, flag, n, "one command per thruster");
}

std::string Describe(const AnalyzeFlags& f, const Vehicle& v) {
  if (f.method == "book") {
    return fmt::format(
        "{}: the book's frozen-coefficient {}-state model ({} plane, {}), operating point [{}]", v.name,
        f.book_states, f.plane.empty() ? "vertical" : f.plane,
        f.book_states == 6 ? "Eqs. 4.1-4.2" : "Eqs. 1.96-1.103", f.operating_point);
  }
  return fmt::format("{}: exact linearisation of the {} model about [{}], inputs [{}] V (saturation ignored)",
                     v.name, f.model, f.operating_point, f.inputs.empty() ? "0" : f.inputs);
}

int Run(const AnalyzeFlags& f) {
  const Vehicle vehicle = f.vehicle.empty() ? BenchmarkVehicle() : LoadVehicle(f.vehicle);
  const Model model = MakeModel(vehicle, f.vehicle.empty() ? "built-in vehicle" : f.vehicle);
  const int n = vehicle.thruster_count();
  std::set<std::string> named;
  const Vec12 x0 = ParseNamedStates(f.operating_point, "--operating-point", &named);
  const VecX u0 = ParseCommands(f.inputs, n, "--inputs");

  const std::vector<double> grid = ParseNumbers(f.frequency_grid, "--frequency-grid");
  if (grid.size() != 3)
    throw InputError("--frequency-grid: expected LO,HI,N (exponents of 10 and a point count)");
  if (grid[2] < 1 || grid[2] != std::floor(grid[2])) {
    throw InputError(fmt::format(
        "--frequency-grid: the point count {} must be a positive integer (the grid is empty)", grid[2]));
  }
  if (!(grid[1] > grid[0]) && grid[2] > 1) {
    throw InputError(fmt::format("--frequency-grid: 10^{} to 10^{} is not increasing", grid[0], grid[1]));
  }
  AnalysisOptions options;
  options.dominance_grid = Logspace(grid[0], grid[1], static_cast<int>(grid[2]));
  ValidateFrequencyGrid(options.dominance_grid, "--frequency-grid");
  if (!(f.scaling_frequency > 0.0) || !std::isfinite(f.scaling_frequency)) {
    throw InputError(
        fmt::format("--scaling-frequency: {} must be a positive frequency [rad/s]", f.scaling_frequency));
  }
  options.scaling_frequency_rad_s = f.scaling_frequency;
  if (!(f.duration > 0.0) || !std::isfinite(f.duration)) {
    throw InputError(fmt::format("--duration: {} must be positive", f.duration));
  }

  if (!f.mat_out.empty() && !HasMatExtension(f.mat_out)) {
    throw InputError(fmt::format("--mat-out: '{}' must end in .mat", f.mat_out));
  }
  if (!f.plots.empty() && !std::filesystem::is_directory(f.plots)) {
    throw InputError(fmt::format("--plots: '{}' is not a directory", f.plots));
  }

  LinearPrediction pred;
  if (f.method == "book") {
    if (f.model != "full") {
      throw InputError(
          fmt::format("--model {}: the book's frozen models are of the full vehicle, with --plane choosing "
                      "Eq. 1.98 or 1.103; use --method exact for the {} model",
                      f.model, f.model));
    }
    RequireBookOperatingPointStates(named, "--operating-point");
    if (!f.inputs.empty())
      throw InputError("--inputs: the book's frozen model does not depend on the inputs; use --step-inputs");
    const BookPlane plane = f.plane == "horizontal" ? BookPlane::Horizontal : BookPlane::Vertical;
    // Only a plane named with --plane is held to its own velocities; the default (vertical) has always
    // accepted v and r, and a command that works must keep working.
    if (!f.plane.empty() && !StatesOutsideBookPlane(plane, named).empty()) {
      throw InputError(
          plane == BookPlane::Vertical
              ? "--operating-point: the vertical-plane model (Eq. 1.98) has no v or r; use --plane "
                "horizontal"
              : "--operating-point: the horizontal-plane model (Eq. 1.103) has no w; use --plane "
                "vertical");
    }
    pred = BookLinearPrediction(model, plane, f.book_states, x0);
  } else {
    if (!f.plane.empty())
      throw InputError("--plane: applies to --method book only (the exact model has every plane)");
    if (f.model == "full") {
      pred = ExactLinearPrediction(model, x0, u0);
    } else {
      const ReducedModel rm = MakeReducedModel(model, ParsePlane(f.model));
      RequireReducedStates(rm, named, "--operating-point");
      pred = ExactLinearPrediction(rm, x0, u0);
    }
  }

  LinearAnalysis a = AnalyzeLinearModel(pred.ss, Describe(f, vehicle), options);

  if (!f.plots.empty()) {
    const std::string dir = f.plots;
    std::vector<std::string> written;
    if (a.square) {
      const std::vector<MatXc> g = FrequencyResponse(pred.ss, options.dominance_grid);
      PlotNyquistArray(g, options.dominance_grid, Gershgorin(g, options.dominance_grid), pred.ss.outputs,
                       pred.ss.inputs, dir + "/nyquist_array.png",
                       vehicle.name + ": direct Nyquist array with Gershgorin discs");
      written.push_back(dir + "/nyquist_array.png");
      // A rank-deficient G (fewer independent thrust directions than outputs) has zero singular
      // values and an infinite condition number: nothing a log axis can show.
      if (a.sigma.singular_values.minCoeff() > 0.0 && a.sigma.condition_number.allFinite()) {
        PlotSingularValues(a.sigma, dir + "/singular_values.png",
                           vehicle.name + ": singular values and condition number of G(jw)");
        written.push_back(dir + "/singular_values.png");
      } else {
        a.notes.push_back("no singular-value plot: G(jw) is rank-deficient (condition number infinite)");
      }
    }
    const VecX step = f.step_inputs.empty() ? u0 : ParseCommands(f.step_inputs, n, "--step-inputs");
    if (step.isZero(0.0)) {
      a.notes.push_back("no step-response plot: give --step-inputs (or non-zero --inputs)");
    } else {
      Scenario sc;
      sc.duration_s = f.duration;
      sc.sample_time_s = f.duration / 1000.0;
      sc.initial_state = x0;
      sc.inputs = InputSchedule::Constant(step);
      const SimulationResult nl = Simulate(model, sc);
      const MatX full = PredictFullState(pred, step, nl.t);
      PlotLinearVsNonlinear(
          nl, full, dir + "/step_response.png",
          fmt::format("{}: step to [{}] V, linear (dashed) and nonlinear (solid)", vehicle.name,
                      fmt::format("{:g}", fmt::join(step.data(), step.data() + step.size(), ", "))));
      written.push_back(dir + "/step_response.png");
    }
    for (const auto& w : written) a.notes.push_back("wrote " + w);
  }
  const std::string report = f.format == "json"       ? ReportJson(a)
                             : f.format == "markdown" ? ReportMarkdown(a)
                                                      : ReportText(a);

  if (f.out.empty()) {
    fmt::print("{}", report);
  } else {
    WriteTextAtomically(f.out, report);  // IoError with the system's reason when the write is refused
  }
  if (!f.mat_out.empty()) WriteStateSpaceMat(pred.ss, f.mat_out);
  return 0;
}

}  // namespace

Action AddAnalyze(CLI::App& app) {
  auto f = std::make_shared<AnalyzeFlags>();
  auto* an =
      app.add_subcommand("analyze", "Linearise and analyse: modes, zeros, ranks, interaction, scaling");
  an->add_option("--vehicle", f->vehicle, "Vehicle file (YAML or MAT); default: the built-in benchmark ROV");
  an->add_option("--model", f->model, "full (default), horizontal, vertical or station-keeping")
      ->check(CLI::IsMember({"full", "horizontal", "vertical", "station-keeping"}));
  an->add_option("--method", f->method,
                 "book (frozen coefficients, Eqs. 1.96-1.103, 4.2; default) or exact (Jacobian)")
      ->check(CLI::IsMember({"book", "exact"}));
  an->add_option("--plane", f->plane, "book method: vertical (Eq. 1.98, default) or horizontal (Eq. 1.103)")
      ->check(CLI::IsMember({"vertical", "horizontal"}));
  an->add_option("--book-states", f->book_states,
                 "book method: 6 (velocity model, Eq. 4.2; default) or 12 (Eq. 1.102)")
      ->check(CLI::IsMember({6, 12}));
  an->add_option("--operating-point", f->operating_point,
                 "name=value,... over x,y,z,phi,theta,psi,u,v,w,p,q,r [m, rad, m/s, rad/s]; unnamed are 0");
  an->add_option("--inputs", f->inputs,
                 "exact method: thruster commands u1,...,un of the operating point [V]");
  an->add_option("--format", f->format, "text (default), json or markdown")
      ->check(CLI::IsMember({"text", "json", "markdown"}));
  an->add_option("--plots", f->plots,
                 "Directory for nyquist_array.png, singular_values.png, step_response.png");
  an->add_option("--frequency-grid", f->frequency_grid,
                 "LO,HI,N: N log-spaced points 10^LO..10^HI rad/s (-5,2,100)");
  an->add_option("--scaling-frequency", f->scaling_frequency,
                 "Design-scaling frequency [rad/s] (0.38, Sect. 4.6.1)");
  an->add_option("--step-inputs", f->step_inputs,
                 "Commands [V] of the step-response plot (default: --inputs)");
  an->add_option("--duration", f->duration, "Length of the step-response plot [s] (300)");
  an->add_option("--out", f->out, "Write the report to this file instead of standard output");
  an->add_option(
      "--mat-out", f->mat_out,
      "Also write the linear model to this MAT file: A, B, C, D, Ts, StateName, InputName, OutputName "
      "(MATLAB's ss)");
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
