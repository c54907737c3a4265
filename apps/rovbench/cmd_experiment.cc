// rovbench experiment: the book's tank tests (Sect. 3.6.4, Sects. 3.2-3.3) simulated on a vehicle
// model and recorded by its sensors, written as an identification data file for `rovbench identify`.
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cli_util.h"
#include "closed_loop_setup.h"
#include "commands.h"
#include "rovbench/common/errors.h"
#include "rovbench/identification/experiments.h"
#include "rovbench/identification/record_fits.h"
#include "rovbench/identification/records.h"
#include "rovbench/io/identification_data.h"
#include "rovbench/io/vehicle_yaml.h"

namespace rovbench::cli {

namespace {

constexpr const char* kDofNames[6] = {"u", "v", "w", "p", "q", "r"};

struct ExperimentFlags {
  std::string vehicle, out, noise = "none";
  double noise_scale = 1.0;
  std::uint64_t seed = 1;
  std::optional<double> duration;
  bool quiet = false;
  CLI::Option* scale_opt = nullptr;
  // heave
  double force = 10.0, stop_depth = 1.0;
  std::string pattern;  // heave, yaw-steady, yaw-sine
  // yaw-steady
  std::string commands;
  // yaw-sine
  double amplitude = 2.7, frequency = 0.1;
  // free-decay
  std::string dof = "w";
  double velocity = 0.3, displacement = 0.0;
};

int DofIndex(const std::string& name, const std::string& flag) {
  for (int i = 0; i < 6; ++i) {
    if (name == kDofNames[i]) return i;
  }
  throw InputError(fmt::format("{}: '{}' is not a degree of freedom (u, v, w, p, q, r)", flag, name));
}

void RequireFinite(double v, const std::string& flag) {
  if (!std::isfinite(v)) throw InputError(fmt::format("{}: {} is not a finite number", flag, v));
}

// The sensors: the book's instruments, noise-free or with NoisyBookSensors' levels times a scale.
SensorSuite Sensors(const ExperimentFlags& f) {
  if (f.noise != "none" && f.noise != "book") {
    throw InputError(fmt::format("--noise: '{}' is not none or book", f.noise));
  }
  if (f.scale_opt->count() > 0 && f.noise == "none") {
    throw InputError("--noise-scale: scales the book noise; give --noise book with it");
  }
  if (!std::isfinite(f.noise_scale) || f.noise_scale < 0.0) {
    throw InputError(fmt::format("--noise-scale: must be a finite number >= 0, got {}", f.noise_scale));
  }
  SensorSuite s = f.noise == "book" ? NoisyBookSensors() : BookSensors();
  for (SensorChannel& c : s.channels) c.noise_std *= f.noise_scale;
  return s;
}

// --pattern, or empty for the experiment's default (CommandPattern).
VecX Pattern(const ExperimentFlags& f, const Vehicle& v) {
  if (f.pattern.empty()) return VecX();
  return ParseVector(f.pattern, "--pattern", v.thruster_count(), "thrusters");
}

std::string Commands(const VecX& u) {
  std::string s;
  for (Eigen::Index i = 0; i < u.size(); ++i) s += fmt::format("{}{:g}", i ? ", " : "", u(i));
  return "[" + s + "] V";
}

int Run(const std::string& kind, const ExperimentFlags& f) {
  if (f.out.empty()) throw InputError("--out: required (the data file, .csv)");
  RequireExtension(f.out, ".csv", "--out");
  const Vehicle vehicle = f.vehicle.empty() ? BenchmarkVehicle() : LoadVehicle(f.vehicle);
  const std::string vehicle_source = f.vehicle.empty() ? "built-in vehicle" : f.vehicle;
  const Model model = MakeModel(vehicle, vehicle_source);
  ExperimentSetup setup;
  setup.sensors = Sensors(f);
  std::mt19937_64 rng(f.seed);
  if (f.duration) RequireFinite(*f.duration, "--duration");

  std::vector<Experiment> runs;
  std::vector<std::string> summary;
  if (kind == "heave") {
    RequireFinite(f.force, "--force");
    if (std::isnan(f.stop_depth)) throw InputError("--stop-depth: not a number");
    HeaveStepOptions o;
    o.total_force_N = f.force;
    o.stop_depth_m = f.stop_depth;
    o.pattern = Pattern(f, vehicle);
    if (f.duration) o.duration_s = *f.duration;
    runs.push_back(HeaveStep(model, o, setup, rng));
    const Experiment& e = runs.back();
    const int last = e.truth.samples() - 1;
    summary.push_back(
        fmt::format("heave force  Z = {:g} N, commands {}", f.force, Commands(e.truth.commands.col(0))));
    summary.push_back(fmt::format("final        z {:.4f} m, w {:.5f} m/s at t = {:.2f} s (true state)",
                                  e.truth.states(2, last), e.truth.states(8, last), e.truth.t(last)));
    summary.push_back(fmt::format("steady w     {:.5f} m/s (D_L w + D_Q |w| w = Z on the vehicle)",
                                  SteadySpeed(vehicle, 2, f.force)));
  } else if (kind == "yaw-steady") {
    YawConstantOptions o;
    if (!f.commands.empty()) o.commands_V = ParseNumbers(f.commands, "--commands");
    o.pattern = Pattern(f, vehicle);
    if (f.duration) o.duration_s = *f.duration;
    runs = YawConstant(model, o, setup, rng);
    const double per_volt = (model.thrust_map * (o.pattern.size() ? o.pattern : CommandPattern(model, 5)))(5);
    summary.push_back(fmt::format("{:>10} {:>10} {:>16} {:>16}", "command V", "N [N m]", "r last 1 s [rad/s]",
                                  "steady r [rad/s]"));
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const double v = o.commands_V[i];
      summary.push_back(fmt::format("{:>10g} {:>10.4f} {:>16.5f} {:>16.5f}", v, v * per_volt,
                                    TailMean(runs[i].data, "r", 1.0), SteadySpeed(vehicle, 5, v * per_volt)));
    }
  } else if (kind == "yaw-sine") {
    RequireFinite(f.amplitude, "--amplitude");
    RequireFinite(f.frequency, "--frequency");
    YawSineOptions o;
    o.amplitude_V = f.amplitude;
    o.frequency_hz = f.frequency;
    o.pattern = Pattern(f, vehicle);
    if (f.duration) o.duration_s = *f.duration;
    runs.push_back(YawSine(model, o, setup, rng));
    const Experiment& e = runs.back();
    const double per_volt = (model.thrust_map * (o.pattern.size() ? o.pattern : CommandPattern(model, 5)))(5);
    const double moment = f.amplitude * per_volt;
    summary.push_back(fmt::format("yaw sine     {:g} V at {:g} Hz: moment amplitude {:.4f} N m", f.amplitude,
                                  f.frequency, moment));
    summary.push_back(fmt::format("peak r       {:.5f} rad/s, peak r_dot {:.5f} rad/s^2 (recorded)",
                                  e.data.Channel("r").cwiseAbs().maxCoeff(),
                                  e.data.Channel("rdot").cwiseAbs().maxCoeff()));
    summary.push_back(fmt::format("steady r     {:.5f} rad/s under the constant amplitude",
                                  SteadySpeed(vehicle, 5, moment)));
  } else {  // free-decay
    RequireFinite(f.velocity, "--velocity");
    RequireFinite(f.displacement, "--displacement");
    FreeDecayOptions o;
    o.dof = DofIndex(f.dof, "--dof");
    o.initial_velocity = f.velocity;
    o.initial_displacement = f.displacement;
    if (f.duration) o.duration_s = *f.duration;
    // Surge and sway have no displacement among the book's instruments; a free-decay rig measures
    // it, so the record gets a position channel x or y with the depth sensor's noise.
    if (o.dof < 2) {
      SensorChannel c;
      for (const SensorChannel& s : setup.sensors.channels) {
        if (s.name == "z") c = s;
      }
      c.name = o.dof == 0 ? "x" : "y";
      c.sensor = "rig";
      c.quantity = o.dof == 0 ? Quantity::kX : Quantity::kY;
      setup.sensors.channels.push_back(c);
    }
    runs.push_back(FreeDecay(model, o, setup, rng));
    const Experiment& e = runs.back();
    const int last = e.truth.samples() - 1;
    const bool rotation = o.dof >= 3;
    summary.push_back(fmt::format("released     {} = {:g} {}, {} = {:g} {}", kDofNames[o.dof], f.velocity,
                                  rotation ? "rad/s" : "m/s", kStateNames[o.dof], f.displacement,
                                  rotation ? "rad" : "m"));
    summary.push_back(fmt::format("final        {} = {:.6g} {}, {} = {:.6g} {} at t = {:.2f} s (true state)",
                                  kDofNames[o.dof], e.truth.states(6 + o.dof, last),
                                  rotation ? "rad/s" : "m/s", kStateNames[o.dof], e.truth.states(o.dof, last),
                                  rotation ? "rad" : "m", e.truth.t(last)));
  }

  // yaw-steady's runs go in one record, each after a gap that `rovbench identify` splits it at
  // (ConcatenateRuns, SplitRuns): the data format has no run column.
  std::vector<IdentificationData> records;
  for (const Experiment& e : runs) records.push_back(e.data);
  const IdentificationData data =
      runs.size() == 1 ? runs.front().data : ConcatenateRuns(records, "yaw_constant");
  WriteIdentificationCsv(data, f.out);
  if (!f.quiet) {
    fmt::print("experiment   {} on {} ({})\n", runs.size() == 1 ? runs.front().name : "yaw_constant",
               vehicle.name, vehicle_source);
    fmt::print("sensors      {} channels at {:g} Hz, {}\n", data.channel_count(),
               1.0 / setup.sensors.sample_time_s,
               f.noise == "none" ? std::string("noise-free")
                                 : fmt::format("book noise x {:g}, seed {}", f.noise_scale, f.seed));
    fmt::print(
        "record       {} samples, {:.2f} s{}\n", data.samples(), data.t(data.samples() - 1) - data.t(0),
        runs.size() > 1 ? fmt::format(" ({} runs of constant commands, one after another)", runs.size())
                        : std::string());
    for (const std::string& line : summary) fmt::print("{}\n", line);
    fmt::print("wrote        {}\n", f.out);
  }
  return 0;
}

CLI::App* AddKind(CLI::App* parent, const std::string& name, const std::string& help, ExperimentFlags* f,
                  const std::string& duration_default) {
  auto* c = parent->add_subcommand(name, help);
  c->add_option("--out", f->out, "Data file to write (.csv, docs/file-formats.md)")->required();
  c->add_option("--vehicle", f->vehicle, "Vehicle file or patch (YAML); default: the built-in benchmark ROV");
  c->add_option("--noise", f->noise, "none (noise-free sensors, default) or book (NoisyBookSensors)");
  c->add_option("--noise-scale", f->noise_scale,
                "Multiplies every channel's noise standard deviation (1; with --noise book)");
  c->add_option("--seed", f->seed, "Seed of the sensor noise (std::mt19937_64; default 1)");
  c->add_option("--duration", f->duration, fmt::format("Length of the run [s] ({})", duration_default));
  c->add_flag("--quiet", f->quiet, "Print nothing on success");
  return c;
}

}  // namespace

Action AddExperiment(CLI::App& app) {
  auto f = std::make_shared<ExperimentFlags>();
  auto* e = app.add_subcommand(
      "experiment", "Simulate one of the book's identification experiments and write the sensor data");
  e->require_subcommand(1);
  // The kinds share one set of flag variables; each has its own --noise-scale option object, and
  // Run needs the one of the kind given to tell the flag from its default.
  std::vector<std::pair<std::string, CLI::App*>> kinds;
  std::vector<CLI::Option*> scales;

  auto* heave = AddKind(e, "heave", "Heave step from rest at the surface (Sect. 3.6.4.1)", f.get(),
                        "60, ends at --stop-depth");
  heave->add_option("--force", f->force, "Total heave thrust Z [N] (10: 5 V on T3 and T4)");
  const char* pattern_help =
      "Command direction, one value per thruster (default: the book's thrusters, CommandPattern; "
      "docs/identification.md)";
  heave->add_option("--pattern", f->pattern, pattern_help);
  heave->add_option("--stop-depth", f->stop_depth,
                    "End the record at this depth [m] (1, the book's test depth; inf: the whole --duration)");
  auto* steady = AddKind(e, "yaw-steady", "Constant yaw commands, one run each to a steady rate (Fig. 3.22)",
                         f.get(), "30 per run");
  steady->add_option("--commands", f->commands, "Yaw commands [V], comma-separated (1.3,1.5,...,2.7)");
  steady->add_option("--pattern", f->pattern, pattern_help);
  auto* sine = AddKind(e, "yaw-sine", "Sinusoidal yaw command (Figs. 3.24-3.27)", f.get(), "60");
  sine->add_option("--amplitude", f->amplitude, "Command amplitude [V] (2.7; the book also uses 2.9)");
  sine->add_option("--frequency", f->frequency, "Command frequency [Hz] (0.1; docs/identification.md)");
  sine->add_option("--pattern", f->pattern, pattern_help);
  auto* decay = AddKind(e, "free-decay", "Release one degree of freedom and let it decay (Sects. 3.2-3.3)",
                        f.get(), "30");
  decay->add_option("--dof", f->dof, "Degree of freedom released: u, v, w (default), p, q, r");
  decay->add_option("--velocity", f->velocity, "Initial velocity of that DOF [m/s or rad/s] (0.3)");
  decay->add_option("--displacement", f->displacement, "Initial displacement of that DOF [m or rad] (0)");
  for (CLI::App* k : {heave, steady, sine, decay}) {
    kinds.emplace_back(k->get_name(), k);
    scales.push_back(k->get_option("--noise-scale"));
  }
  return [f, kinds, scales]() {
    for (std::size_t i = 0; i < kinds.size(); ++i) {
      if (kinds[i].second->parsed()) {
        f->scale_opt = scales[i];
        return Run(kinds[i].first, *f);
      }
    }
    return 2;
  };
}

}  // namespace rovbench::cli
