// rovbench identify: the book's identification methods (Sect. 3.6, Sects. 3.2-3.3) on a data file,
// with standard deviations, the vehicle's values for comparison (Tables 3.9-3.10), a fit plot and a
// vehicle patch that every --vehicle flag accepts (docs/identification.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "closed_loop_setup.h"
#include "commands.h"
#include "rovbench/common/errors.h"
#include "rovbench/identification/experiments.h"
#include "rovbench/identification/free_decay.h"
#include "rovbench/identification/methods.h"
#include "rovbench/identification/record_fits.h"
#include "rovbench/identification/records.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/drag_table.h"
#include "rovbench/io/identification_data.h"
#include "rovbench/io/identification_patch.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/report/identification_plots.h"

namespace rovbench::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kDofNames[6] = {"u", "v", "w", "p", "q", "r"};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct IdentifyFlags {
  std::string data, vehicle, out, plot;
  bool quiet = false;
  // heave
  bool quadratic = false;
  std::optional<double> lambda;
  std::optional<double> p0;
  // yaw
  std::string method = "auto";
  double steady_window = 2.0;
  // drag
  std::string drag_dof, drag_model = "quadratic-linear";
  // free-decay
  std::string decay_dof = "w";
  std::optional<double> stiffness, added_mass;
};

// One row of the table: an estimate, its standard deviation (NaN: none; held: not estimated) and
// the vehicle's value.
struct Row {
  std::string name;
  double estimate = 0.0, sd = kNaN, vehicle = kNaN;
  bool held = false;
};

// What a method produced: the table, notes under it, the patch entries and the plot.
struct Outcome {
  std::string heading;
  std::vector<Row> rows;
  std::vector<std::string> notes;
  VehiclePatch patch;  // entries only
  std::string comment;
  FitPlot plot;
};

int DofIndex(const std::string& name, const std::string& flag) {
  for (int i = 0; i < 6; ++i) {
    if (name == kDofNames[i]) return i;
  }
  throw InputError(fmt::format("{}: '{}' is not a degree of freedom (u, v, w, p, q, r)", flag, name));
}

// Library messages about the data do not know the file; prefix it.
template <typename Fn>
auto OnData(const std::string& data, Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", data, e.what()));
  }
}

VecX Linspace(double lo, double hi, int n) { return VecX::LinSpaced(n, lo, hi); }

std::string Num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "-"; }

// ---- Heave ---------------------------------------------------------------------------------------

Outcome Heave(const IdentifyFlags& f, const Vehicle& vehicle, const Model& model) {
  IdentificationReadOptions ro;
  ro.thruster_count = vehicle.thruster_count();
  ro.required_columns = {"w_m_s", "az_m_s2"};
  const IdentificationData d = ReadIdentificationCsv(f.data, ro);
  const RecordRuns runs = SplitRuns(d);
  if (runs.runs.size() != 1) {
    throw InputError(
        fmt::format("{}: {} runs (time gaps); the heave test is one run", f.data, runs.runs.size()));
  }
  const VecX w = d.Channel("w"), w_dot = d.Channel("az"), Z = RecordedWrench(model, d, 2);
  HeaveOptions ho;
  ho.mass = vehicle.mass_kg;
  ho.quadratic = f.quadratic;
  HeaveEstimate e;
  Outcome o;
  if (f.lambda) {
    if (!std::isfinite(*f.lambda) || *f.lambda <= 0.0 || *f.lambda > 1.0) {
      throw InputError(fmt::format("--lambda: the forgetting factor must lie in (0, 1], got {}", *f.lambda));
    }
    RlsOptions rls;
    rls.lambda = *f.lambda;
    if (f.p0) rls.p0_scale = *f.p0;
    if (!std::isfinite(rls.p0_scale) || rls.p0_scale <= 0.0) {
      throw InputError(
          fmt::format("--p0: the initial covariance scale must be positive, got {}", rls.p0_scale));
    }
    e = OnData(f.data, [&] { return IdentifyHeaveRls(w, w_dot, Z, ho, rls); });
    o.heading = fmt::format("recursive least squares (Eqs. 3.20-3.23), lambda {:g}, theta0 = 0, P0 = {:g} I",
                            *f.lambda, rls.p0_scale);
  } else {
    if (f.p0) throw InputError("--p0: sets the RLS prior, give --lambda with it");
    e = OnData(f.data, [&] { return IdentifyHeaveBatch(w, w_dot, Z, ho); });
    o.heading = "batch least squares (Eq. 3.19)";
  }
  o.heading += fmt::format(", w_dot = alpha Z - beta w{} with m = {:g} kg",
                           f.quadratic ? " - gamma |w| w" : "", vehicle.mass_kg);
  o.rows.push_back({"added mass A33 [kg]", e.added_mass, e.added_mass_sd, vehicle.added_mass(2, 2)});
  o.rows.push_back(
      {"linear damping D_L33 [N s/m]", e.linear_damping, e.linear_damping_sd, vehicle.linear_damping(2, 2)});
  if (f.quadratic) {
    o.rows.push_back({"quadratic damping D_Q33 [N s^2/m^2]", e.quadratic_damping, e.quadratic_damping_sd,
                      vehicle.quadratic_damping(2, 2)});
  }
  if (!f.lambda) {
    o.notes.push_back(fmt::format("R^2 {:.6f}, residual standard deviation {:.3g} m/s^2, {} samples",
                                  e.fit.r_squared, std::sqrt(e.fit.sigma2), e.fit.rows));
  } else {
    o.notes.push_back(
        "RLS gives no standard deviations (its P is not a covariance without a noise variance)");
  }
  if (!f.quadratic && vehicle.quadratic_damping(2, 2) > 0.0) {
    o.notes.push_back(fmt::format(
        "the vehicle has D_Q33 = {:g}: a linear-only fit absorbs it into D_L33 at the record's speeds "
        "(docs/identification.md); --quadratic estimates both",
        vehicle.quadratic_damping(2, 2)));
  }
  o.patch.added_mass[2] = e.added_mass;
  o.patch.linear_damping[2] = e.linear_damping;
  // The patch describes the identified model: without a quadratic term D_Q33 is zero, or the
  // patched vehicle would count the drag twice.
  o.patch.quadratic_damping[2] = f.quadratic ? e.quadratic_damping : 0.0;
  if (!f.quadratic)
    o.comment = "quadratic_damping_si.w is 0: the two-parameter heave model has no quadratic term.";

  o.plot.x = d.t;
  o.plot.measured = w;
  o.plot.predicted = OnData(f.data, [&] { return SimulateHeave(e, Z, runs.period, w(0)); });
  o.plot.x_label = "time [s]";
  o.plot.y_label = "heave velocity w [m/s]";
  o.plot.measured_label = "measured w (DVL)";
  o.plot.predicted_label = "identified model driven by the recorded thrust";
  o.plot.subtitle =
      fmt::format("A33 = {} kg, D_L33 = {} N s/m{}", Num(e.added_mass), Num(e.linear_damping),
                  f.quadratic ? fmt::format(", D_Q33 = {} N s^2/m^2", Num(e.quadratic_damping)) : "");
  return o;
}

// ---- Yaw -----------------------------------------------------------------------------------------

Outcome Yaw(const IdentifyFlags& f, const Vehicle& vehicle, const Model& model) {
  if (f.method != "auto" && f.method != "steady" && f.method != "full") {
    throw InputError(fmt::format("--method: '{}' is not auto, steady or full", f.method));
  }
  if (!std::isfinite(f.steady_window) || f.steady_window <= 0.0) {
    throw InputError(
        fmt::format("--steady-window: must be a positive number of seconds, got {}", f.steady_window));
  }
  IdentificationReadOptions ro;
  ro.thruster_count = vehicle.thruster_count();
  ro.required_columns = {"r_rad_s"};
  if (f.method == "full") ro.required_columns.push_back("rdot_rad_s2");
  const IdentificationData d = ReadIdentificationCsv(f.data, ro);
  const RecordRuns runs = SplitRuns(d);
  const VecX r = d.Channel("r"), N = RecordedWrench(model, d, 5);
  const double A66 = vehicle.added_mass(5, 5), Iz = vehicle.inertia_kg_m2(2, 2);
  const double DQ = vehicle.quadratic_damping(5, 5), DL = vehicle.linear_damping(5, 5);

  bool steady = f.method == "steady";
  if (f.method == "auto") {
    steady = IsSteadyRateRecord(d, runs, f.steady_window);
    if (!steady && !d.HasChannel("rdot")) {
      throw InputError(fmt::format(
          "{}:1: missing column rdot_rad_s2: the record is not three or more runs of constant commands "
          "longer than --steady-window, so the full regression (--method full) needs r_dot",
          f.data));
    }
  }
  Outcome o;
  if (steady) {
    // The library says the same of a run that is not steady; these words name the flags to change.
    for (std::size_t i = 0; i < runs.runs.size(); ++i) {
      const RecordRun& run = runs.runs[i];
      if (!HasConstantCommands(d, run)) {
        throw InputError(
            fmt::format("{}: run {} (t = {} .. {} s): the commands change within the run; the "
                        "steady-state fit needs constant commands (or use --method full)",
                        f.data, i + 1, d.t(run.begin), d.t(run.end - 1)));
      }
      if (RunDuration(d.t, run) <= f.steady_window) {
        throw InputError(fmt::format("{}: run {} lasts {} s, not longer than --steady-window {} s", f.data,
                                     i + 1, RunDuration(d.t, run), f.steady_window));
      }
    }
    const std::vector<SteadyRatePoint> points = SteadyRatePoints(d, runs, r, N, f.steady_window);
    VecX rate(static_cast<Eigen::Index>(points.size())), moment(rate.size());
    std::vector<std::string> lines;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto j = static_cast<Eigen::Index>(i);
      rate(j) = points[i].rate;
      moment(j) = points[i].moment;
      lines.push_back(
          fmt::format("  run {:>2}: N {:>9.5f} N m, steady r {:>9.6f} rad/s (range {:.2g} over the "
                      "last {:g} s)",
                      i + 1, moment(j), rate(j), points[i].rate_range, f.steady_window));
    }
    const DragFit fit = OnData(f.data, [&] { return FitYawSteadyState(rate, moment); });
    o.heading = fmt::format(
        "steady-state fit (Eq. 3.26, Fig. 3.23) N = N_rr |r| r + N_r r on {} runs, the mean r of each run's "
        "last {:g} s",
        runs.runs.size(), f.steady_window);
    o.rows.push_back({"quadratic damping N_rr [N m s^2/rad^2]", fit.quadratic, fit.quadratic_sd, DQ});
    o.rows.push_back({"linear damping N_r [N m s/rad]", fit.linear, fit.linear_sd, DL});
    o.notes = lines;
    o.notes.push_back(
        fmt::format("R^2 {:.6f} (through the origin: {:.6f})", fit.r_squared, fit.r_squared_origin));
    o.patch.quadratic_damping[5] = fit.quadratic;
    o.patch.linear_damping[5] = fit.linear;
    o.plot.x = rate;
    o.plot.measured = moment;
    o.plot.predicted.resize(rate.size());
    for (Eigen::Index k = 0; k < rate.size(); ++k) o.plot.predicted(k) = fit.Force(rate(k));
    const double lo = std::min(0.0, rate.minCoeff()), hi = std::max(0.0, rate.maxCoeff());
    o.plot.curve_x = Linspace(lo, hi, 200);
    o.plot.curve_y.resize(o.plot.curve_x.size());
    for (Eigen::Index k = 0; k < o.plot.curve_x.size(); ++k) o.plot.curve_y(k) = fit.Force(o.plot.curve_x(k));
    o.plot.points = true;
    o.plot.x_label = "steady yaw rate r [rad/s]";
    o.plot.y_label = "yaw moment N [N m]";
    o.plot.measured_label = "steady points (one per run)";
    o.plot.predicted_label = "N_rr |r| r + N_r r";
    o.plot.subtitle =
        fmt::format("N_rr = {}, N_r = {}, R^2 = {:.5f}", Num(fit.quadratic), Num(fit.linear), fit.r_squared);
    return o;
  }

  const VecX r_dot = d.Channel("rdot");
  const YawFit fit = OnData(f.data, [&] { return FitYawModel(r, r_dot, N); });
  const HeadingModel& m = fit.model;
  o.heading = fmt::format("full regression (Eq. 3.24) N = N_rdot r_dot + N_rr |r| r + N_r r on {} samples",
                          d.samples());
  o.rows.push_back({"inertia N_rdot = I_z + A66 [kg m^2]", m.inertia, fit.fit.std_dev(0), Iz + A66});
  o.rows.push_back({"quadratic damping N_rr [N m s^2/rad^2]", m.quadratic, fit.fit.std_dev(1), DQ});
  o.rows.push_back({"linear damping N_r [N m s/rad]", m.linear, fit.fit.std_dev(2), DL});
  o.notes.push_back(fmt::format("added inertia A66 = N_rdot - I_z = {} kg m^2 (I_z = {:g}; vehicle {:g})",
                                Num(m.inertia - Iz), Iz, A66));
  o.notes.push_back(fmt::format("R^2 {:.6f}, residual standard deviation {:.3g} N m", fit.fit.r_squared,
                                std::sqrt(fit.fit.sigma2)));
  // The book's shortcut (Eqs. 3.27-3.28) on the same record, for comparison with its Table 3.10.
  const double r_peak = r.cwiseAbs().maxCoeff(), acc_peak = r_dot.cwiseAbs().maxCoeff();
  if (acc_peak > 0.0) {
    const double shortcut = YawInertiaFromSineTest(N.cwiseAbs().maxCoeff(), m.Moment(r_peak, 0.0), acc_peak);
    o.notes.push_back(fmt::format(
        "the book's sine-test shortcut (Eqs. 3.27-3.28) with these drag terms: N_rdot = ({:.4f} - {:.4f}) / "
        "{:.4f} = {:.4g} kg m^2 (it adds moments a quarter period apart; docs/identification.md)",
        N.cwiseAbs().maxCoeff(), m.Moment(r_peak, 0.0), acc_peak, shortcut));
  }
  o.patch.added_mass[5] = m.inertia - Iz;
  o.patch.quadratic_damping[5] = m.quadratic;
  o.patch.linear_damping[5] = m.linear;
  o.plot.x = d.t;
  o.plot.measured = r;
  o.plot.predicted = SimulateHeadingRuns(m, r, N, runs);
  o.plot.x_label = "time [s]";
  o.plot.y_label = "yaw rate r [rad/s]";
  o.plot.measured_label = "measured r (IMU)";
  o.plot.predicted_label = "identified heading model driven by the recorded moment";
  o.plot.subtitle =
      fmt::format("N_rdot = {} kg m^2, N_rr = {}, N_r = {}", Num(m.inertia), Num(m.quadratic), Num(m.linear));
  return o;
}

// ---- Drag tables ---------------------------------------------------------------------------------

Outcome Drag(const IdentifyFlags& f, const Vehicle& vehicle) {
  if (f.drag_model != "quadratic-linear" && f.drag_model != "quadratic") {
    throw InputError(fmt::format("--model: '{}' is not quadratic-linear or quadratic", f.drag_model));
  }
  const int dof = f.drag_dof.empty() ? -1 : DofIndex(f.drag_dof, "--dof");
  if (!f.out.empty() && dof < 0) {
    throw InputError("--out: needs --dof, the degree of freedom whose damping the table gives");
  }
  const DragTable t = ReadDragTable(f.data);
  if (dof >= 0 && (dof >= 3) != t.rotation) {
    throw InputError(fmt::format(
        "--dof: {} is a {}, but {} tabulates {}", f.drag_dof, dof >= 3 ? "rotation" : "translation", f.data,
        t.rotation ? "a moment against a rate (speed_rad_s)" : "a force against a speed"));
  }
  const bool linear = f.drag_model == "quadratic-linear";
  const DragFit fit = OnData(f.data, [&] {
    return linear ? FitDragQuadraticLinear(t.speed, t.force) : FitDragQuadratic(t.speed, t.force);
  });
  const char* uq = t.rotation ? "N m s^2/rad^2" : "N s^2/m^2";
  const char* ul = t.rotation ? "N m s/rad" : "N s/m";
  Outcome o;
  o.heading = fmt::format("least squares through the origin (Figs. 3.9-3.10) F = K_Q |v| v{} on {} points",
                          linear ? " + K_L v" : "", t.speed.size());
  const double vq = dof >= 0 ? vehicle.quadratic_damping(dof, dof) : kNaN;
  const double vl = dof >= 0 ? vehicle.linear_damping(dof, dof) : kNaN;
  o.rows.push_back({fmt::format("quadratic damping K_Q [{}]", uq), fit.quadratic, fit.quadratic_sd, vq});
  if (linear) o.rows.push_back({fmt::format("linear damping K_L [{}]", ul), fit.linear, fit.linear_sd, vl});
  o.notes.push_back(fmt::format("R^2 {:.6f} (uncentred, as a trendline through 0 prints it: {:.6f})",
                                fit.r_squared, fit.r_squared_origin));
  if (dof < 0) o.notes.push_back("no --dof: nothing to compare with, no patch");
  if (dof >= 0) {
    o.patch.quadratic_damping[dof] = fit.quadratic;
    o.patch.linear_damping[dof] = fit.linear;  // 0 for the quadratic-only law: that is the model fitted
    if (!linear) o.comment = "The quadratic-only law ignores the linear term: linear_damping_si is 0.";
  }
  o.plot.x = t.speed;
  o.plot.measured = t.force;
  o.plot.predicted.resize(t.speed.size());
  for (Eigen::Index k = 0; k < t.speed.size(); ++k) o.plot.predicted(k) = fit.Force(t.speed(k));
  o.plot.curve_x = Linspace(std::min(0.0, t.speed.minCoeff()), std::max(0.0, t.speed.maxCoeff()), 200);
  o.plot.curve_y.resize(o.plot.curve_x.size());
  for (Eigen::Index k = 0; k < o.plot.curve_x.size(); ++k) o.plot.curve_y(k) = fit.Force(o.plot.curve_x(k));
  o.plot.points = true;
  o.plot.x_label = t.rotation ? "rate [rad/s]" : "speed [m/s]";
  o.plot.y_label = t.rotation ? "moment [N m]" : "force [N]";
  o.plot.measured_label = "table";
  o.plot.predicted_label = linear ? "K_Q |v| v + K_L v" : "K_Q |v| v";
  o.plot.subtitle =
      fmt::format("K_Q = {} {}{}, R^2 = {:.5f}", Num(fit.quadratic), uq,
                  linear ? fmt::format(", K_L = {} {}", Num(fit.linear), ul) : "", fit.r_squared);
  return o;
}

// ---- Free decay ----------------------------------------------------------------------------------

Outcome FreeDecayFit(const IdentifyFlags& f, const Vehicle& vehicle) {
  const int dof = DofIndex(f.decay_dof, "--dof");
  const bool rotation = dof >= 3;
  // The displacement each degree of freedom is measured by: the rig's x or y, the depth z, the IMU's
  // angles (psi unwrapped).
  const char* channel = kStateNames[dof];
  const std::string column = IdentificationColumnName(channel, rotation ? "rad" : "m");
  IdentificationReadOptions ro;
  ro.thruster_count = vehicle.thruster_count();
  ro.required_columns = {column};
  const IdentificationData d = ReadIdentificationCsv(f.data, ro);
  const RecordRuns runs = SplitRuns(d);
  if (runs.runs.size() != 1) {
    throw InputError(
        fmt::format("{}: {} runs (time gaps); a free decay is one run", f.data, runs.runs.size()));
  }
  if (!d.commands.isZero(0.0)) {
    throw InputError(fmt::format("{}: the commands are not zero: a free decay has no thrust", f.data));
  }
  VecX x = d.Channel(channel);
  if (dof == 5) x = UnwrapAngle(x);

  FreeDecayRig rig;
  rig.inertia = RigidBodyMass(vehicle)(dof, dof);
  rig.stiffness = f.stiffness ? *f.stiffness : RestoringStiffness(vehicle, dof);
  if (!std::isfinite(rig.stiffness) || rig.stiffness < 0.0) {
    throw InputError(fmt::format("--stiffness: must be a finite number >= 0, got {}", rig.stiffness));
  }
  FreeDecayGuess guess;
  guess.added_mass = f.added_mass ? *f.added_mass : vehicle.added_mass(dof, dof);
  if (!std::isfinite(guess.added_mass)) throw InputError("--added-mass: must be a finite number");
  const bool fit_mass = rig.stiffness > 0.0;
  const FreeDecayEstimate e = OnData(f.data, [&] { return FitFreeDecay(d.t, x, rig, guess); });

  const char* um = rotation ? "kg m^2" : "kg";
  const char* ul = rotation ? "N m s/rad" : "N s/m";
  const char* uq = rotation ? "N m s^2/rad^2" : "N s^2/m^2";
  const std::string idx = fmt::format("{}{}", dof + 1, dof + 1);
  Outcome o;
  o.heading = fmt::format(
      "output-error fit (Levenberg-Marquardt) of (m + m_a) x'' + D_L x' + D_Q |x'| x' + k x = 0 to {} ({} "
      "samples), m = {:g} {}, k = {:g} {}",
      column, d.samples(), rig.inertia, um, rig.stiffness, rotation ? "N m/rad" : "N/m");
  o.rows.push_back({fmt::format("added mass A{} [{}]", idx, um), e.added_mass,
                    fit_mass ? e.added_mass_std : kNaN, vehicle.added_mass(dof, dof), !fit_mass});
  o.rows.push_back({fmt::format("linear damping D_L{} [{}]", idx, ul), e.linear_damping, e.linear_damping_std,
                    vehicle.linear_damping(dof, dof)});
  o.rows.push_back({fmt::format("quadratic damping D_Q{} [{}]", idx, uq), e.quadratic_damping,
                    e.quadratic_damping_std, vehicle.quadratic_damping(dof, dof)});
  if (!fit_mass) {
    o.notes.push_back(
        fmt::format("k = 0: the decay fixes only D / (m + m_a), so the added mass is held at {:g} {} "
                    "({}); --stiffness K fits it",
                    guess.added_mass, um, f.added_mass ? "--added-mass" : "the vehicle's"));
  }
  o.notes.push_back(
      fmt::format("initial state x0 {:.6g}, v0 {:.6g}; rms residual {:.3g} {}; {} iterations ({})", e.x0,
                  e.v0, e.rms_residual, rotation ? "rad" : "m", e.iterations, e.status));
  if (fit_mass || f.added_mass) o.patch.added_mass[dof] = e.added_mass;
  o.patch.linear_damping[dof] = e.linear_damping;
  o.patch.quadratic_damping[dof] = e.quadratic_damping;
  o.plot.x = d.t;
  o.plot.measured = x;
  o.plot.predicted = e.predicted;
  o.plot.x_label = "time [s]";
  o.plot.y_label = fmt::format("displacement {} [{}]", channel, rotation ? "rad" : "m");
  o.plot.measured_label = fmt::format("measured {}", channel);
  o.plot.predicted_label = "identified decay";
  o.plot.subtitle = fmt::format("m_a = {} {}, D_L = {} {}, D_Q = {} {}", Num(e.added_mass), um,
                                Num(e.linear_damping), ul, Num(e.quadratic_damping), uq);
  return o;
}

// ---- Output --------------------------------------------------------------------------------------

void RequireWritableDirectory(const std::string& file, const std::string& flag) {
  const fs::path dir = fs::path(file).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    throw InputError(fmt::format("{}: '{}': the directory {} does not exist", flag, file, dir.string()));
  }
}

void PrintTable(const std::string& kind, const IdentifyFlags& f, const std::string& vehicle_label,
                const Outcome& o) {
  fmt::print("identify {}: {}\n", kind, f.data);
  fmt::print("method      {}\n", o.heading);
  fmt::print("vehicle     {}\n", vehicle_label);
  fmt::print("{:<40} {:>14} {:>11} {:>14} {:>9}\n", "parameter", "estimate", "std dev", "vehicle", "error %");
  for (const Row& r : o.rows) {
    std::string error = "-";
    if (std::isfinite(r.vehicle) && r.vehicle != 0.0 && std::isfinite(r.estimate)) {
      error = fmt::format("{:+.3f}", PercentError(r.vehicle, r.estimate));
    }
    const std::string sd = r.held ? "held" : (std::isfinite(r.sd) ? fmt::format("{:.3g}", r.sd) : "-");
    fmt::print("{:<40} {:>14.8g} {:>11} {:>14} {:>9}\n", r.name, r.estimate, sd,
               std::isfinite(r.vehicle) ? fmt::format("{:.8g}", r.vehicle) : "-", error);
  }
  for (const std::string& n : o.notes) fmt::print("{}\n", n);
}

int RunIdentify(const std::string& kind, const IdentifyFlags& f) {
  if (f.data.empty()) throw InputError("--data: required");
  if (!f.out.empty()) {
    if (!(f.out.ends_with(".yaml") || f.out.ends_with(".yml")) || fs::path(f.out).stem().empty()) {
      throw InputError(fmt::format("--out: '{}' must end in .yaml or .yml (a vehicle patch)", f.out));
    }
    RequireWritableDirectory(f.out, "--out");
  }
  if (!f.plot.empty()) {
    RequireExtension(f.plot, ".png", "--plot");
    RequireWritableDirectory(f.plot, "--plot");
  }
  if (!f.out.empty() && !f.plot.empty() && fs::absolute(f.out) == fs::absolute(f.plot)) {
    throw InputError("--out and --plot name the same file");
  }
  const Vehicle vehicle = f.vehicle.empty() ? BenchmarkVehicle() : LoadVehicle(f.vehicle);
  const std::string vehicle_source = f.vehicle.empty() ? "built-in vehicle" : f.vehicle;
  const Model model = MakeModel(vehicle, vehicle_source);

  Outcome o;
  if (kind == "heave") {
    o = Heave(f, vehicle, model);
  } else if (kind == "yaw") {
    o = Yaw(f, vehicle, model);
  } else if (kind == "drag") {
    o = Drag(f, vehicle);
  } else {
    o = FreeDecayFit(f, vehicle);
  }
  for (const Row& r : o.rows) {
    if (!std::isfinite(r.estimate))
      throw RunError(fmt::format("{}: the fit gave {} = {}", f.data, r.name, r.estimate));
  }

  for (auto [map, key] : {std::pair{&o.patch.linear_damping, "linear_damping_si"},
                          std::pair{&o.patch.quadratic_damping, "quadratic_damping_si"}}) {
    for (const ClampedDamping& c : ClampNegativeDamping(map)) {
      const std::string why =
          fmt::format("{}.{}: the estimate {:.6g} is negative (a damping that adds energy); the patch sets 0",
                      key, kDofNames[c.dof], c.estimate);
      o.notes.push_back("warning: " + why);
      o.comment += (o.comment.empty() ? "" : "\n") + why + ".";
    }
  }

  // Everything is computed and checked before the first file is written, and a failure writing
  // the second removes the first: a run leaves both files or neither.
  std::string patch_text;
  if (!f.out.empty()) {
    const VehiclePatch patch = ExtendVehiclePatch(f.vehicle, f.out, o.patch);
    try {
      ApplyVehiclePatch(vehicle, patch, f.out);
    } catch (const InputError& e) {
      throw RunError(
          fmt::format("the estimates do not make a valid vehicle, no patch written: {}", e.what()));
    }
    std::string comment = fmt::format("rovbench identify {} --data {}\n{}", kind, f.data, o.heading);
    for (const Row& r : o.rows) {
      comment += fmt::format("\n  {}: {:.10g} (sd {})", r.name, r.estimate,
                             r.held ? "held" : (std::isfinite(r.sd) ? fmt::format("{:.3g}", r.sd) : "-"));
    }
    if (!o.comment.empty()) comment += "\n" + o.comment;
    patch_text = VehiclePatchToYaml(patch, comment);
  }
  if (!f.plot.empty()) {
    o.plot.title =
        fmt::format("{}: identify {} from {}", vehicle.name, kind, fs::path(f.data).filename().string());
  }
  // The patch is complete in its temporary before the plot is rendered, and renamed after it: a
  // failure of either leaves neither (only a failing final rename could leave the plot alone), and
  // an earlier plot or patch of the same names is never deleted.
  auto plot = [&] {
    if (!f.plot.empty()) PlotIdentificationFit(o.plot, f.plot);
  };
  if (f.out.empty()) {
    plot();
  } else {
    WriteFileAtomically(f.out, [&](const std::string& tmp) {
      WriteTextToTemporary(tmp, f.out, patch_text);
      plot();
    });
  }
  if (!f.quiet) {
    PrintTable(kind, f, fmt::format("{} ({})", vehicle.name, vehicle_source), o);
    if (!f.out.empty()) fmt::print("wrote       {}\n", f.out);
    if (!f.plot.empty()) fmt::print("wrote       {}\n", f.plot);
  }
  return 0;
}

CLI::App* AddMethod(CLI::App* parent, const std::string& name, const std::string& help, IdentifyFlags* f,
                    const std::string& data_help) {
  auto* c = parent->add_subcommand(name, help);
  c->add_option("--data", f->data, data_help)->required();
  c->add_option("--vehicle", f->vehicle,
                "Vehicle file or patch (YAML): the known mass and thrusters, and the values compared "
                "against; default: the built-in benchmark ROV");
  c->add_option("--out", f->out, "Write the estimates as a vehicle patch (.yaml) that --vehicle accepts");
  c->add_option("--plot", f->plot, "PNG of the measured data against the identified model, with residuals");
  c->add_flag("--quiet", f->quiet, "Print nothing on success");
  return c;
}

}  // namespace

Action AddIdentify(CLI::App& app) {
  auto f = std::make_shared<IdentifyFlags>();
  auto* id =
      app.add_subcommand("identify", "Identify added mass and damping from experiment data (Chapter 3)");
  id->require_subcommand(1);
  const std::string record = "Identification data file (.csv) as `rovbench experiment` writes it";
  auto* heave = AddMethod(id, "heave", "A33 and D_L33 (and D_Q33) from a heave test (Eqs. 3.14-3.23)",
                          f.get(), record + "; needs w_m_s and az_m_s2");
  heave->add_flag("--quadratic", f->quadratic, "Also estimate D_Q33 (the book's experiment does not)");
  heave->add_option("--lambda", f->lambda, "Recursive least squares with this forgetting factor (0, 1]");
  heave->add_option("--p0", f->p0,
                    "RLS initial covariance P0 = S I (100, the book's; a prior toward theta = 0)");
  auto* yaw = AddMethod(id, "yaw", "Yaw damping (and inertia) from steady-rate runs or any yaw record",
                        f.get(), record + "; needs r_rad_s (and rdot_rad_s2 for --method full)");
  yaw->add_option("--method", f->method,
                  "steady (Eq. 3.26 on the runs' steady rates), full (Eq. 3.24 on every sample) or auto "
                  "(default: steady for three or more constant-command runs)");
  yaw->add_option("--steady-window", f->steady_window, "Seconds at the end of each run averaged for r (2)");
  auto* drag = AddMethod(id, "drag", "Drag law F = K_Q |v| v + K_L v from a CFD table (Figs. 3.9-3.10)",
                         f.get(), "Drag table (.csv): speed_m_s,force_N or speed_rad_s,moment_N_m");
  drag->add_option("--dof", f->drag_dof, "Degree of freedom of the table (u..r): compare and patch it");
  drag->add_option("--model", f->drag_model, "quadratic-linear (default) or quadratic (Fig. 3.10's yaw fit)");
  auto* decay = AddMethod(id, "free-decay", "Damping (and added mass with a spring) from a free decay",
                          f.get(), record + "; needs the displacement of --dof (x, y, z, phi, theta or psi)");
  decay->add_option("--dof", f->decay_dof, "Degree of freedom released: u, v, w (default), p, q, r");
  decay->add_option(
      "--stiffness", f->stiffness,
      "Spring stiffness k [N/m, N m/rad] (0; roll and pitch: the vehicle's restoring stiffness)");
  decay->add_option("--added-mass", f->added_mass, "Added mass held when k = 0 (default: the vehicle's)");
  std::vector<std::pair<std::string, CLI::App*>> kinds;
  for (CLI::App* k : {heave, yaw, drag, decay}) kinds.emplace_back(k->get_name(), k);
  return [f, kinds]() {
    for (const auto& [name, app] : kinds) {
      if (app->parsed()) return RunIdentify(name, *f);
    }
    return 2;
  };
}

}  // namespace rovbench::cli
