#include "rovbench/identification/experiments.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <Eigen/QR>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <numbers>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"

namespace rovbench {

// ---------------------------------------------------------------------------------------------
// IdentificationData

namespace {

bool ValidChannelName(const std::string& name) {
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (const char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) return false;
  }
  if (name == "t") return false;
  // u<digits> is a command column.
  const bool command_like = name.size() > 1 && name[0] == 'u' &&
                            std::all_of(name.begin() + 1, name.end(),
                                        [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  return !command_like;
}

bool KnownUnit(const std::string& unit) {
  const auto& known = KnownUnits();
  return std::find(known.begin(), known.end(), unit) != known.end();
}

}  // namespace

const std::vector<std::string>& KnownUnits() {
  static const std::vector<std::string> units = {"s",     "m",      "m_s", "m_s2", "rad",
                                                 "rad_s", "rad_s2", "N",   "N_m",  "V"};
  return units;
}

bool IdentificationData::HasChannel(const std::string& name) const {
  return std::find(channels.begin(), channels.end(), name) != channels.end();
}

int IdentificationData::ChannelIndex(const std::string& name) const {
  const auto it = std::find(channels.begin(), channels.end(), name);
  if (it == channels.end()) {
    throw InputError(
        fmt::format("{}: no channel '{}' (the record has: {})", source.empty() ? "data" : source, name,
                    channels.empty() ? std::string("none") : fmt::format("{}", fmt::join(channels, ", "))));
  }
  return static_cast<int>(it - channels.begin());
}

VecX IdentificationData::Channel(const std::string& name) const {
  return values.row(ChannelIndex(name)).transpose();
}

const std::string& IdentificationData::Unit(const std::string& name) const {
  return units[static_cast<std::size_t>(ChannelIndex(name))];
}

void ValidateIdentificationData(const IdentificationData& d, const std::string& source) {
  const Eigen::Index n = d.t.size();
  const auto c = static_cast<Eigen::Index>(d.channels.size());
  if (n == 0) throw InputError(fmt::format("{}: the record has no samples", source));
  if (d.units.size() != d.channels.size()) {
    throw InputError(
        fmt::format("{}: {} channel names but {} units", source, d.channels.size(), d.units.size()));
  }
  if (d.commands.cols() != n || d.values.rows() != c || d.values.cols() != n) {
    throw InputError(
        fmt::format("{}: inconsistent sizes: {} times, {}x{} commands, {}x{} values for {} channels", source,
                    n, d.commands.rows(), d.commands.cols(), d.values.rows(), d.values.cols(), c));
  }
  for (Eigen::Index i = 0; i < c; ++i) {
    const std::string& name = d.channels[static_cast<std::size_t>(i)];
    const std::string& unit = d.units[static_cast<std::size_t>(i)];
    if (!ValidChannelName(name)) {
      throw InputError(
          fmt::format("{}: channel name '{}' must be a letter then letters or digits, and not "
                      "'t' or u<digits> (the command columns)",
                      source, name));
    }
    if (std::find(d.channels.begin(), d.channels.begin() + i, name) != d.channels.begin() + i) {
      throw InputError(fmt::format("{}: channel '{}' appears twice", source, name));
    }
    if (!KnownUnit(unit)) {
      throw InputError(fmt::format("{}: channel '{}': unknown unit '{}' (known: {})", source, name, unit,
                                   fmt::join(KnownUnits(), ", ")));
    }
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!std::isfinite(d.t(k))) throw InputError(fmt::format("{}: sample {}: non-finite time", source, k));
    if (k > 0 && !(d.t(k) > d.t(k - 1))) {
      throw InputError(fmt::format("{}: sample {}: time {} s does not increase (previous {} s)", source, k,
                                   d.t(k), d.t(k - 1)));
    }
    for (Eigen::Index j = 0; j < d.commands.rows(); ++j) {
      if (!std::isfinite(d.commands(j, k))) {
        throw InputError(
            fmt::format("{}: sample {} (t = {} s): non-finite command u{}", source, k, d.t(k), j + 1));
      }
    }
    for (Eigen::Index i = 0; i < c; ++i) {
      if (!std::isfinite(d.values(i, k))) {
        throw InputError(fmt::format("{}: sample {} (t = {} s): non-finite value of channel '{}'", source, k,
                                     d.t(k), d.channels[static_cast<std::size_t>(i)]));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Sensors

namespace {

SensorChannel Ch(const char* name, const char* unit, const char* sensor, Quantity q, double std_dev = 0.0,
                 double bias = 0.0, bool wrap = false) {
  return SensorChannel{name, unit, sensor, q, std_dev, bias, wrap};
}

}  // namespace

SensorSuite BookSensors() {
  SensorSuite s;
  s.channels = {
      Ch("u", "m_s", "DVL", Quantity::kU),
      Ch("v", "m_s", "DVL", Quantity::kV),
      Ch("w", "m_s", "DVL", Quantity::kW),
      Ch("p", "rad_s", "IMU", Quantity::kP),
      Ch("q", "rad_s", "IMU", Quantity::kQ),
      Ch("r", "rad_s", "IMU", Quantity::kR),
      Ch("phi", "rad", "IMU", Quantity::kPhi),
      Ch("theta", "rad", "IMU", Quantity::kTheta),
      Ch("psi", "rad", "IMU", Quantity::kPsi, 0.0, 0.0, true),
      Ch("ax", "m_s2", "IMU", Quantity::kUdot),
      Ch("ay", "m_s2", "IMU", Quantity::kVdot),
      Ch("az", "m_s2", "IMU", Quantity::kWdot),
      Ch("pdot", "rad_s2", "IMU", Quantity::kPdot),
      Ch("qdot", "rad_s2", "IMU", Quantity::kQdot),
      Ch("rdot", "rad_s2", "IMU", Quantity::kRdot),
      Ch("z", "m", "depth", Quantity::kZ),
  };
  return s;
}

SensorSuite NoisyBookSensors() {
  SensorSuite s = BookSensors();
  for (SensorChannel& c : s.channels) {
    if (c.unit == "m_s") {
      c.noise_std = 0.005, c.bias = 0.002;
    } else if (c.unit == "rad_s") {
      c.noise_std = 0.002, c.bias = 0.001;
    } else if (c.unit == "rad") {
      c.noise_std = 0.003, c.bias = 0.005;
    } else if (c.unit == "m_s2") {
      c.noise_std = 0.02, c.bias = 0.01;
    } else if (c.unit == "rad_s2") {
      c.noise_std = 0.05, c.bias = 0.01;
    } else if (c.unit == "m") {
      c.noise_std = 0.005, c.bias = 0.01;
    }
  }
  return s;
}

void ValidateSensorSuite(const SensorSuite& s, const std::string& source) {
  if (!std::isfinite(s.sample_time_s) || s.sample_time_s <= 0.0) {
    throw InputError(
        fmt::format("{}: sensor sample time must be positive, got {} s", source, s.sample_time_s));
  }
  if (s.channels.empty()) throw InputError(fmt::format("{}: the sensor suite has no channels", source));
  for (std::size_t i = 0; i < s.channels.size(); ++i) {
    const SensorChannel& c = s.channels[i];
    if (!ValidChannelName(c.name)) {
      throw InputError(
          fmt::format("{}: sensor channel {}: name '{}' must be a letter then letters or digits, "
                      "and not 't' or u<digits>",
                      source, i + 1, c.name));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (s.channels[j].name == c.name)
        throw InputError(fmt::format("{}: sensor channel '{}' appears twice", source, c.name));
    }
    if (!KnownUnit(c.unit)) {
      throw InputError(fmt::format("{}: sensor channel '{}': unknown unit '{}' (known: {})", source, c.name,
                                   c.unit, fmt::join(KnownUnits(), ", ")));
    }
    const int q = static_cast<int>(c.quantity);
    if (q < 0 || q >= 18)
      throw InputError(fmt::format("{}: sensor channel '{}': bad quantity {}", source, c.name, q));
    if (!std::isfinite(c.noise_std) || c.noise_std < 0.0 || !std::isfinite(c.bias)) {
      throw InputError(
          fmt::format("{}: sensor channel '{}': noise std {} must be finite and >= 0, bias {} finite", source,
                      c.name, c.noise_std, c.bias));
    }
  }
}

double StandardNormal(std::mt19937_64& rng) {
  // The top 53 bits of a draw give a uniform double in [0, 1) exactly; 2u - 1 is in [-1, 1).
  auto uniform = [&rng]() { return 2.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53 - 1.0; };
  for (;;) {
    const double a = uniform(), b = uniform();
    const double s = a * a + b * b;
    // The second normal of the pair is dropped: keeping it would tie a draw to the parity of
    // all earlier draws, and one normal per call keeps the order of the stream obvious.
    if (s > 0.0 && s < 1.0) return a * std::sqrt(-2.0 * std::log(s) / s);
  }
}

IdentificationData Measure(const Model& model, const Scenario& scenario, const SimulationResult& truth,
                           const SensorSuite& sensors, std::mt19937_64& rng, const std::string& source) {
  ValidateSensorSuite(sensors, source);
  const Eigen::Index n = truth.t.size();
  const int n_cmd = model.vehicle.thruster_count();
  if (n == 0 || truth.states.rows() != 12 || truth.states.cols() != n || truth.commands.rows() != n_cmd ||
      truth.commands.cols() != n) {
    throw InputError(fmt::format(
        "{}: the run to measure is inconsistent ({} times, {}x{} states, {}x{} commands)", source, n,
        truth.states.rows(), truth.states.cols(), truth.commands.rows(), truth.commands.cols()));
  }
  const double h = sensors.sample_time_s;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (std::abs(truth.t(k) - static_cast<double>(k) * h) > 1e-9 * std::max(1.0, truth.t(k))) {
      throw InputError(fmt::format("{}: sample {} of the run is at t = {} s, off the sensors' {} s grid",
                                   source, k, truth.t(k), h));
    }
  }

  IdentificationData d;
  d.source = source;
  d.t = truth.t;
  d.commands = truth.commands;
  const auto n_ch = static_cast<Eigen::Index>(sensors.channels.size());
  for (const SensorChannel& c : sensors.channels) {
    d.channels.push_back(c.name);
    d.units.push_back(c.unit);
  }
  d.values.resize(n_ch, n);

  bool need_accel = false;
  for (const SensorChannel& c : sensors.channels) need_accel |= static_cast<int>(c.quantity) >= 12;
  Eigen::Matrix<double, 18, 1> q;
  VecX sat(n_cmd);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Vec12 x = truth.states.col(k);
    q.head<12>() = x;
    if (need_accel) {
      // The recorded commands are the right-continuous, saturated ones the run applied at t_k.
      const Vec6 tau = ThrusterWrench(model, truth.commands.col(k), &sat) +
                       DisturbanceBodyWrench(scenario.environment.disturbance, truth.t(k), x.head<6>());
      q.tail<6>() = StateDerivative<double>(model, x, tau, scenario.environment.current_ned_m_s).tail<6>();
    } else {
      q.tail<6>().setZero();
    }
    for (Eigen::Index i = 0; i < n_ch; ++i) {
      const SensorChannel& c = sensors.channels[static_cast<std::size_t>(i)];
      // One draw per channel and sample, even for a noise-free channel, so that changing one
      // channel's noise level leaves every other channel's noise as it was.
      const double noise = StandardNormal(rng);
      double value = q(static_cast<int>(c.quantity)) + c.bias + c.noise_std * noise;
      if (c.wrap_angle) value = WrapAngle(value);
      d.values(i, k) = value;
    }
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Experiments

SolverOptions IdentificationSolver() {
  SolverOptions s;
  s.kind = SolverKind::Dopri5;
  s.rtol = 1e-9;
  s.atol = 1e-12;
  return s;
}

namespace {

// True when `u` produces (to 1e-9 of the wanted component) no wrench in the rows `zero_rows`.
bool ProducesOnly(const Model& model, const VecX& u, int dof, std::initializer_list<int> zero_rows) {
  const Vec6 w = model.thrust_map * u;
  if (!(w(dof) > 0.0)) return false;
  for (const int r : zero_rows) {
    if (std::abs(w(r)) > 1e-9 * w(dof)) return false;
  }
  return true;
}

double RoundUpToSamples(double duration, double h) {
  const double n = std::ceil(duration / h * (1.0 - 1e-12));
  return std::max(1.0, n) * h;
}

void RequirePositive(double v, const std::string& name, const char* key) {
  if (!std::isfinite(v) || v <= 0.0)
    throw InputError(fmt::format("{}: {} must be positive, got {}", name, key, v));
}

VecX PatternOrDefault(const Model& model, const VecX& pattern, int dof, const std::string& name) {
  const int n = model.vehicle.thruster_count();
  if (pattern.size() == 0) return CommandPattern(model, dof);
  if (pattern.size() != n || !pattern.allFinite()) {
    throw InputError(fmt::format("{}: pattern must hold {} finite numbers, got {}", name, n, pattern.size()));
  }
  return pattern;
}

Experiment Run(const Model& model, Scenario sc, const ExperimentSetup& setup, const std::string& name) {
  ValidateSensorSuite(setup.sensors, name);
  sc.sample_time_s = setup.sensors.sample_time_s;
  sc.duration_s = RoundUpToSamples(sc.duration_s, sc.sample_time_s);
  sc.solver = setup.solver;
  ValidateScenario(sc, model.vehicle.thruster_count(), name);
  Experiment e;
  e.name = name;
  e.scenario = std::move(sc);
  e.truth = Simulate(model, e.scenario);
  return e;
}

void Sample(const Model& model, const ExperimentSetup& setup, std::mt19937_64& rng, Experiment* e) {
  e->data = Measure(model, e->scenario, e->truth, setup.sensors, rng, e->name);
}

std::string Volts(double v) { return fmt::format("{}V", v); }

}  // namespace

VecX CommandPattern(const Model& model, int dof) {
  if (dof != 2 && dof != 5)
    throw InputError(fmt::format("CommandPattern: dof {} is neither heave (2) nor yaw (5)", dof));
  const int n = model.vehicle.thruster_count();
  if (n == 6) {
    VecX book = VecX::Zero(6);
    if (dof == 2) {
      book(2) = book(3) = 1.0;
      if (ProducesOnly(model, book, dof, {0, 1, 3})) return book;
    } else {
      for (const int i : {0, 1, 4, 5}) {
        const double yaw = model.thrust_map(5, i);
        book(i) = yaw > 0.0 ? 1.0 : (yaw < 0.0 ? -1.0 : 0.0);
      }
      if (ProducesOnly(model, book, dof, {0, 1, 2, 4})) return book;
    }
  }
  // The minimum-norm command for the unit wrench: when T f_T is rank deficient the solution is
  // checked, because a least-squares answer may miss the wanted component altogether.
  const Vec6 e = Vec6::Unit(dof);
  const Eigen::CompleteOrthogonalDecomposition<MatX> cod(MatX(model.thrust_map));
  VecX u = cod.solve(MatX(e));
  const Vec6 got = model.thrust_map * u;
  if (!u.allFinite() || (got - e).norm() > 1e-9) {
    throw InputError(fmt::format("{}: the thrusters cannot produce a pure {} {} (best wrench {})",
                                 model.vehicle.name, kDofNames[dof], dof == 2 ? "force" : "moment",
                                 fmt::join(got.data(), got.data() + 6, " ")));
  }
  return u / u.cwiseAbs().maxCoeff();
}

Experiment HeaveStep(const Model& model, const HeaveStepOptions& o, const ExperimentSetup& setup,
                     std::mt19937_64& rng) {
  const std::string name = fmt::format("heave_step_{}N", o.total_force_N);
  RequirePositive(o.total_force_N, name, "total_force_N");
  RequirePositive(o.duration_s, name, "duration_s");
  if (std::isnan(o.stop_depth_m) || o.stop_depth_m <= 0.0) {
    throw InputError(
        fmt::format("{}: stop_depth_m must be positive (infinity: no stop), got {}", name, o.stop_depth_m));
  }
  const VecX pattern = PatternOrDefault(model, o.pattern, 2, name);
  const double z_per_unit = (model.thrust_map * pattern)(2);
  if (!(z_per_unit > 0.0)) throw InputError(fmt::format("{}: the pattern gives no downward force", name));
  Scenario sc;
  sc.duration_s = o.duration_s;
  sc.inputs = InputSchedule::Constant(pattern * (o.total_force_N / z_per_unit));
  Experiment e = Run(model, sc, setup, name);

  // Cut the run at the first sample at the stop depth: the sensors then see exactly what a
  // tank test that stops there would record.
  const Eigen::Index n = e.truth.samples();
  Eigen::Index keep = n;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (e.truth.states(2, k) >= o.stop_depth_m) {
      keep = k + 1;
      break;
    }
  }
  if (keep < n) {
    e.truth.t.conservativeResize(keep);
    e.truth.states.conservativeResize(Eigen::NoChange, keep);
    e.truth.commands.conservativeResize(Eigen::NoChange, keep);
    e.scenario.duration_s = e.truth.t(keep - 1);
  }
  Sample(model, setup, rng, &e);
  return e;
}

std::vector<Experiment> YawConstant(const Model& model, const YawConstantOptions& o,
                                    const ExperimentSetup& setup, std::mt19937_64& rng) {
  const std::string base = "yaw_constant";
  RequirePositive(o.duration_s, base, "duration_s");
  if (o.commands_V.empty()) throw InputError(fmt::format("{}: no commands given", base));
  const VecX pattern = PatternOrDefault(model, o.pattern, 5, base);
  std::vector<Experiment> runs;
  for (const double v : o.commands_V) {
    const std::string name = base + "_" + Volts(v);
    if (!std::isfinite(v)) throw InputError(fmt::format("{}: command {} is not finite", base, v));
    Scenario sc;
    sc.duration_s = o.duration_s;
    sc.inputs = InputSchedule::Constant(v * pattern);
    runs.push_back(Run(model, sc, setup, name));
    Sample(model, setup, rng, &runs.back());
  }
  return runs;
}

Experiment YawSine(const Model& model, const YawSineOptions& o, const ExperimentSetup& setup,
                   std::mt19937_64& rng) {
  const std::string name = fmt::format("yaw_sine_{}_{}Hz", Volts(o.amplitude_V), o.frequency_hz);
  RequirePositive(o.amplitude_V, name, "amplitude_V");
  RequirePositive(o.frequency_hz, name, "frequency_hz");
  RequirePositive(o.duration_s, name, "duration_s");
  const VecX pattern = PatternOrDefault(model, o.pattern, 5, name);
  ValidateSensorSuite(setup.sensors, name);
  const double h = setup.sensors.sample_time_s;
  const double duration = RoundUpToSamples(o.duration_s, h);
  Scenario sc;
  sc.duration_s = duration;
  sc.inputs.interpolation = InputSchedule::Interpolation::Linear;
  // Knots on the sample grid (k h, computed as the simulator computes its sample times), so the
  // recorded commands are the exact sine.
  const auto knots = static_cast<long>(std::llround(duration / h));
  for (long k = 0; k <= knots; ++k) {
    const double t = static_cast<double>(k) * h;
    sc.inputs.times_s.push_back(t);
    sc.inputs.commands_V.push_back(o.amplitude_V * std::sin(2.0 * std::numbers::pi * o.frequency_hz * t) *
                                   pattern);
  }
  Experiment e = Run(model, sc, setup, name);
  Sample(model, setup, rng, &e);
  return e;
}

Experiment FreeDecay(const Model& model, const FreeDecayOptions& o, const ExperimentSetup& setup,
                     std::mt19937_64& rng) {
  if (o.dof < 0 || o.dof > 5) throw InputError(fmt::format("free_decay: dof must be 0..5, got {}", o.dof));
  const std::string name = fmt::format("free_decay_{}", kDofNames[o.dof]);
  RequirePositive(o.duration_s, name, "duration_s");
  if (!std::isfinite(o.initial_velocity) || !std::isfinite(o.initial_displacement)) {
    throw InputError(fmt::format("{}: initial_velocity and initial_displacement must be finite", name));
  }
  if (o.dof == 4 && std::abs(o.initial_displacement) >= 1.5) {
    throw InputError(fmt::format("{}: a pitch displacement of {} rad is too close to 90 deg", name,
                                 o.initial_displacement));
  }
  Scenario sc;
  sc.duration_s = o.duration_s;
  sc.initial_state(o.dof) = o.initial_displacement;
  sc.initial_state(6 + o.dof) = o.initial_velocity;
  sc.inputs = InputSchedule::Constant(VecX::Zero(model.vehicle.thruster_count()));
  Experiment e = Run(model, sc, setup, name);
  Sample(model, setup, rng, &e);
  return e;
}

}  // namespace rovbench
