#include "rovbench/io/scenario_yaml.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "ctx_readers.h"
#include "rovbench/common/errors.h"
#include "yaml_util.h"

namespace rovbench {

namespace {

using yamlio::Ctx;

void ReadRows(const Ctx& rows, int width, std::vector<double>* times, std::vector<VecX>* values) {
  rows.RequireSequence();
  if (rows.node.size() == 0) rows.Fail("needs at least one row");
  for (std::size_t i = 0; i < rows.node.size(); ++i) {
    const Ctx row = rows.Item(i);
    const VecX r = row.Vector(width + 1);
    if (!times->empty() && !(r(0) > times->back())) {
      row.Fail(fmt::format("times must be strictly increasing ({} after {})", r(0), times->back()));
    }
    times->push_back(r(0));
    values->push_back(r.tail(width));
  }
}

InputSchedule ReadInputs(const Ctx& in, int n) {
  in.OnlyKeys({"constant_V", "steps", "table", "interpolation"});
  const int given = int(in.Has("constant_V")) + int(in.Has("steps")) + int(in.Has("table"));
  if (given != 1) in.Fail("give exactly one of constant_V, steps or table");
  InputSchedule s;
  if (in.Has("constant_V")) {
    if (in.Has("interpolation")) in.Fail("interpolation applies to a table only");
    return InputSchedule::Constant(in.Child("constant_V").Vector(n));
  }
  if (in.Has("steps")) {
    if (in.Has("interpolation")) in.Fail("interpolation applies to a table only");
    const Ctx steps = in.Child("steps");
    steps.RequireSequence();
    if (steps.node.size() == 0) steps.Fail("needs at least one step");
    for (std::size_t i = 0; i < steps.node.size(); ++i) {
      const Ctx st = steps.Item(i);
      st.OnlyKeys({"t_s", "commands_V"});
      const double t = st.Child("t_s").Number();
      if (!s.times_s.empty() && !(t > s.times_s.back())) {
        st.Fail(fmt::format("step times must be strictly increasing ({} after {})", t, s.times_s.back()));
      }
      s.times_s.push_back(t);
      s.commands_V.push_back(st.Child("commands_V").Vector(n));
    }
    return s;
  }
  ReadRows(in.Child("table"), n, &s.times_s, &s.commands_V);
  if (in.Has("interpolation") && in.Child("interpolation").OneOf({"previous", "linear"}) == 1) {
    s.interpolation = InputSchedule::Interpolation::Linear;
  }
  return s;
}

Disturbance ReadDisturbance(const Ctx& d) {
  d.OnlyKeys({"frame", "constant", "sinusoid", "table"});
  Disturbance out;
  if (d.Has("frame") && d.Child("frame").OneOf({"body", "earth"}) == 1) out.frame = Disturbance::Frame::Earth;
  const int given = int(d.Has("constant")) + int(d.Has("sinusoid")) + int(d.Has("table"));
  if (given != 1) d.Fail("give exactly one of constant, sinusoid or table");
  if (d.Has("constant")) {
    out.kind = Disturbance::Kind::Constant;
    out.constant = d.Child("constant").Vector(6);
  } else if (d.Has("sinusoid")) {
    out.kind = Disturbance::Kind::Sinusoid;
    const Ctx s = d.Child("sinusoid");
    s.OnlyKeys({"offset", "amplitude", "frequency_rad_s", "phase_rad"});
    if (s.Has("offset")) out.offset = s.Child("offset").Vector(6);
    out.amplitude = s.Child("amplitude").Vector(6);
    out.frequency_rad_s = s.Child("frequency_rad_s").Vector(6);
    if (s.Has("phase_rad")) out.phase_rad = s.Child("phase_rad").Vector(6);
  } else {
    out.kind = Disturbance::Kind::Table;
    std::vector<VecX> rows;
    ReadRows(d.Child("table"), 6, &out.times_s, &rows);
    for (const VecX& r : rows) out.values.emplace_back(r);
  }
  return out;
}

GaussMarkovProcess ReadProcess(const Ctx& c) {
  c.OnlyKeys({"mean", "time_constant_s", "noise_intensity", "min", "max", "initial"});
  GaussMarkovProcess p;
  p.mean = c.Child("mean").Number();
  p.time_constant_s = c.Child("time_constant_s").Number();
  if (c.Has("noise_intensity")) p.noise_intensity = c.Child("noise_intensity").Number();
  if (c.Has("min")) p.min = c.Child("min").Number();
  if (c.Has("max")) p.max = c.Child("max").Number();
  p.initial = c.Has("initial") ? c.Child("initial").Number() : p.mean;
  return p;
}

std::uint64_t ReadSeed(const Ctx& c) {
  const double v = c.Number();
  if (v < 0.0 || v > 9007199254740992.0 || v != std::floor(v)) c.Fail("must be a non-negative integer");
  return static_cast<std::uint64_t>(v);
}

// `current:` (sim/current.h): a Gauss-Markov speed and direction and/or a depth profile.
void ReadCurrent(const Ctx& root, Environment* env) {
  const Ctx c = root.Child("current");
  c.OnlyKeys({"gauss_markov", "profile"});
  CurrentVariation& v = env->current_variation;
  if (c.Has("gauss_markov")) {
    const Ctx g = c.Child("gauss_markov");
    g.OnlyKeys({"speed", "direction", "step_s", "seed"});
    if (root.Has("current_ned_m_s"))
      g.Fail("a Gauss-Markov current replaces current_ned_m_s: give one of them");
    v.gauss_markov = true;
    v.speed = ReadProcess(g.Child("speed"));
    v.direction = ReadProcess(g.Child("direction"));
    if (g.Has("step_s")) v.step_s = g.Child("step_s").Number();
    if (g.Has("seed")) v.seed = ReadSeed(g.Child("seed"));
  }
  if (c.Has("profile")) {
    const Ctx p = c.Child("profile");
    p.OnlyKeys({"depth_m", "factor"});
    v.profile_depth_m = p.Child("depth_m").Numbers();
    v.profile_factor = p.Child("factor").Numbers();
  }
  try {
    ValidateCurrentVariation(v, c.source);
  } catch (const InputError& e) {
    const std::string what = e.what(), prefix = c.source + ": current";
    c.Fail(what.rfind(prefix, 0) == 0 ? "current" + what.substr(prefix.size()) : what);
  }
}

TetherParameters ReadTether(const Ctx& t) {
  t.OnlyKeys({"length_m", "diameter_m", "linear_density_kg_m", "wet_weight_N_m", "axial_stiffness_N",
              "damping_N_s", "normal_drag_coefficient", "tangential_drag_coefficient",
              "normal_added_mass_coefficient", "nodes", "water_density_kg_m3", "gravity_m_s2", "anchor_ned_m",
              "anchor_velocity_ned_m_s", "attachment_body_m"});
  TetherParameters p;
  auto num = [&](const char* key, double* out) {
    if (t.Has(key)) *out = t.Child(key).Number();
  };
  num("length_m", &p.length_m);
  num("diameter_m", &p.diameter_m);
  if (t.Has("linear_density_kg_m")) p.linear_density_kg_m = t.Child("linear_density_kg_m").Number();
  if (t.Has("wet_weight_N_m")) p.wet_weight_N_m = t.Child("wet_weight_N_m").Number();
  num("axial_stiffness_N", &p.axial_stiffness_N);
  num("damping_N_s", &p.damping_N_s);
  num("normal_drag_coefficient", &p.normal_drag_coefficient);
  num("tangential_drag_coefficient", &p.tangential_drag_coefficient);
  num("normal_added_mass_coefficient", &p.normal_added_mass_coefficient);
  num("water_density_kg_m3", &p.water_density_kg_m3);
  num("gravity_m_s2", &p.gravity_m_s2);
  if (t.Has("nodes")) {
    const Ctx c = t.Child("nodes");
    const double v = c.Number();
    if (v != std::floor(v) || v < 2 || v > 10000) c.Fail("must be an integer from 2 to 10000");
    p.nodes = static_cast<int>(v);
  }
  if (t.Has("anchor_ned_m")) p.anchor_ned_m = t.Child("anchor_ned_m").Vector(3);
  if (t.Has("anchor_velocity_ned_m_s"))
    p.anchor_velocity_ned_m_s = t.Child("anchor_velocity_ned_m_s").Vector(3);
  if (t.Has("attachment_body_m")) p.attachment_body_m = t.Child("attachment_body_m").Vector(3);
  // Checked here too so that the message names the line.
  try {
    ValidateTetherParameters(p, "");
  } catch (const InputError& e) {
    const std::string what = e.what();
    t.Fail(what.rfind("tether.", 0) == 0 ? what.substr(7) : what);
  }
  return p;
}

template <int N>
void ReadInstrument(const Ctx& c, NavigationSensorSpec<N>* spec) {
  c.OnlyKeys({"enabled", "rate_hz", "noise_std", "bias"});
  if (c.Has("enabled")) {
    const Ctx e = c.Child("enabled");
    try {
      spec->enabled = e.node.as<bool>();
    } catch (const YAML::Exception&) {
      e.Fail("must be true or false");
    }
  }
  if (c.Has("rate_hz")) spec->rate_hz = c.Child("rate_hz").Number();
  // One number for every component, or one per component.
  auto vec = [&](const char* key, Eigen::Matrix<double, N, 1>* out) {
    if (!c.Has(key)) return;
    const Ctx v = c.Child(key);
    *out = v.node.IsScalar() ? Eigen::Matrix<double, N, 1>::Constant(v.Number())
                             : Eigen::Matrix<double, N, 1>(v.Vector(N));
  };
  vec("noise_std", &spec->noise_std);
  vec("bias", &spec->bias);
}

// `observation:` a mode, or a map {mode, sensors, filter, initial_estimate} (docs/navigation.md).
void ReadObservation(const Ctx& o, ClosedLoopScenario* s) {
  static_assert(static_cast<int>(Observation::NoisyState) == 1 &&
                static_cast<int>(Observation::SensorsEkf) == 2);
  if (o.node.IsScalar()) {
    s->observation = static_cast<Observation>(o.OneOf({"state", "noisy_state", "sensors+ekf"}));
    return;
  }
  o.OnlyKeys({"mode", "sensors", "filter", "initial_estimate"});
  s->observation = static_cast<Observation>(o.Child("mode").OneOf({"state", "noisy_state", "sensors+ekf"}));
  if (s->observation != Observation::SensorsEkf) {
    for (const char* key : {"sensors", "filter", "initial_estimate"}) {
      if (o.Has(key)) o.Child(key).Fail("applies with mode: sensors+ekf only");
    }
  }
  if (o.Has("sensors")) {
    const Ctx c = o.Child("sensors");
    c.OnlyKeys({"dvl", "gyro", "attitude", "depth", "position_fix"});
    if (c.Has("dvl")) ReadInstrument(c.Child("dvl"), &s->sensors.dvl);
    if (c.Has("gyro")) ReadInstrument(c.Child("gyro"), &s->sensors.gyro);
    if (c.Has("attitude")) ReadInstrument(c.Child("attitude"), &s->sensors.attitude);
    if (c.Has("depth")) ReadInstrument(c.Child("depth"), &s->sensors.depth);
    if (c.Has("position_fix")) ReadInstrument(c.Child("position_fix"), &s->sensors.position_fix);
  }
  if (o.Has("filter")) {
    const Ctx f = o.Child("filter");
    f.OnlyKeys({"initial_std", "force_noise_intensity", "current_ned_m_s", "prediction_substeps"});
    if (f.Has("initial_std")) s->filter.initial_std = f.Child("initial_std").Vector(12);
    if (f.Has("force_noise_intensity"))
      s->filter.force_noise_intensity = f.Child("force_noise_intensity").Vector(6);
    if (f.Has("current_ned_m_s")) s->filter.current_ned = f.Child("current_ned_m_s").Vector(3);
    if (f.Has("prediction_substeps")) {
      const Ctx p = f.Child("prediction_substeps");
      const double v = p.Number();
      if (v != std::floor(v) || v < 1 || v > 1000) p.Fail("must be an integer from 1 to 1000");
      s->filter.prediction_substeps = static_cast<int>(v);
    }
  }
  if (o.Has("initial_estimate")) s->initial_estimate = o.Child("initial_estimate").Vector(12);
  // The same checks as the closed loop's, here so that the message names the line.
  try {
    if (s->observation == Observation::SensorsEkf) {
      ValidateNavigationSensors(s->sensors, s->control_period_s, "observation.sensors");
      ValidateNavigationFilterOptions(s->filter, "observation.filter");
    }
  } catch (const InputError& e) {
    o.Fail(e.what());
  }
}

// The reach check needs the initial state, read by then; the message names the tether's length line.
void CheckReach(const Ctx& root, const Environment& env, const Vec12& x0) {
  if (!root.Has("tether")) return;
  try {
    CheckTetherReach(env, x0, root.source);
  } catch (const InputError& e) {
    const Ctx t = root.Child("tether");
    const std::string what = e.what(), key = "tether.length_m: ";
    const auto at = what.find(key);
    (t.Has("length_m") ? t.Child("length_m") : t)
        .Fail(at == std::string::npos ? what : what.substr(at + key.size()));
  }
}

std::vector<ThrusterFault> ReadFaults(const Ctx& f, int n) {
  f.RequireSequence();
  std::vector<ThrusterFault> out;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const Ctx item = f.Item(i);
    item.OnlyKeys({"thruster", "at_s", "kind", "factor"});
    ThrusterFault fault;
    const Ctx th = item.Child("thruster");
    const double t = th.Number();
    if (t != std::floor(t) || t < 1 || t > n)
      th.Fail(fmt::format("must be a thruster number from 1 to {}", n));
    fault.thruster = static_cast<int>(t) - 1;
    const Ctx at = item.Child("at_s");
    fault.at_s = at.Number();
    if (fault.at_s < 0.0) at.Fail("must be >= 0 [s]");
    static_assert(static_cast<int>(ThrusterFault::Kind::Stuck) == 1 &&
                  static_cast<int>(ThrusterFault::Kind::Degraded) == 2);
    fault.kind = static_cast<ThrusterFault::Kind>(item.Child("kind").OneOf({"lost", "stuck", "degraded"}));
    if (fault.kind == ThrusterFault::Kind::Degraded) {
      const Ctx fa = item.Child("factor");
      fault.factor = fa.Number();
      if (fault.factor < 0.0 || fault.factor > 1.0) fa.Fail("must be in [0, 1]");
    } else if (item.Has("factor")) {
      item.Child("factor").Fail("applies to a degraded thruster only");
    }
    out.push_back(fault);
  }
  return out;
}

// `solver:` of an open-loop scenario (with step_s) or `plant_solver:` of a closed-loop one (whose
// RK4 step comes from the control period and plant_substeps).
void ReadSolver(const Ctx& so, bool with_step, SolverOptions* out) {
  if (with_step) {
    so.OnlyKeys({"method", "rtol", "atol", "step_s"});
  } else {
    so.OnlyKeys({"method", "rtol", "atol"});
  }
  if (so.Has("method"))
    out->kind = so.Child("method").OneOf({"dopri5", "rk4"}) == 1 ? SolverKind::Rk4 : SolverKind::Dopri5;
  if (so.Has("rtol")) out->rtol = so.Child("rtol").Number();
  if (so.Has("atol")) out->atol = so.Child("atol").Number();
  if (with_step && so.Has("step_s")) out->rk4_step_s = so.Child("step_s").Number();
}

Scenario FromCtx(const Ctx& root, int n) {
  root.OnlyKeys({"duration_s", "sample_time_s", "initial_state", "inputs", "current_ned_m_s", "current",
                 "disturbance", "tether", "solver"});
  Scenario s;
  if (root.Has("duration_s")) s.duration_s = root.Child("duration_s").Number();
  if (root.Has("sample_time_s")) s.sample_time_s = root.Child("sample_time_s").Number();
  if (root.Has("initial_state")) s.initial_state = root.Child("initial_state").Vector(12);
  if (root.Has("current_ned_m_s")) s.environment.current_ned_m_s = root.Child("current_ned_m_s").Vector(3);
  if (root.Has("current")) ReadCurrent(root, &s.environment);
  if (root.Has("disturbance")) s.environment.disturbance = ReadDisturbance(root.Child("disturbance"));
  if (root.Has("tether")) s.environment.tether = ReadTether(root.Child("tether"));
  if (root.Has("solver")) ReadSolver(root.Child("solver"), true, &s.solver);
  CheckReach(root, s.environment, s.initial_state);
  if (root.Has("inputs")) {
    s.inputs = ReadInputs(root.Child("inputs"), n);
    ValidateScenario(s, n, root.source);
  } else {
    // Validate everything but the inputs, which the caller still has to supply.
    Scenario probe = s;
    probe.inputs = InputSchedule::Constant(VecX::Zero(n));
    ValidateScenario(probe, n, root.source);
  }
  return s;
}

// A pose as 6 numbers [x y z phi theta psi] or as a map over those names (the rest zero).
Vec6 ReadPose(const Ctx& c) {
  if (c.node.IsSequence()) return c.Vector(6);
  c.OnlyKeys({"x", "y", "z", "phi", "theta", "psi"});
  Vec6 p = Vec6::Zero();
  for (int i = 0; i < 6; ++i) {
    if (c.Has(kPoseNames[i])) p(i) = c.Child(kPoseNames[i]).Number();
  }
  return p;
}

ReferenceTrajectory ReadReference(const Ctx& r, const Vec6& start) {
  r.OnlyKeys({"setpoint", "waypoints", "decoupled", "limits"});
  const int given = int(r.Has("setpoint")) + int(r.Has("waypoints")) + int(r.Has("decoupled"));
  if (given != 1) r.Fail("give exactly one of setpoint, waypoints or decoupled");
  PathLimits lim;
  if (r.Has("limits")) {
    const Ctx l = r.Child("limits");
    l.OnlyKeys({"speed_m_s", "acceleration_m_s2", "angular_rate_rad_s", "angular_accel_rad_s2"});
    auto read = [&](const char* key, double* v) {
      if (!l.Has(key)) return;
      const Ctx c = l.Child(key);
      *v = c.Number();
      if (*v <= 0.0) c.Fail("must be positive");
    };
    read("speed_m_s", &lim.speed_m_s);
    read("acceleration_m_s2", &lim.acceleration_m_s2);
    read("angular_rate_rad_s", &lim.angular_rate_rad_s);
    read("angular_accel_rad_s2", &lim.angular_accel_rad_s2);
  }
  if (r.Has("setpoint")) {
    if (r.Has("limits")) r.Fail("limits apply to waypoints and decoupled only");
    return ReferenceTrajectory::Setpoint(ReadPose(r.Child("setpoint")));
  }
  auto hold = [](const Ctx& parent) {
    if (!parent.Has("hold_s")) return 0.0;
    const Ctx h = parent.Child("hold_s");
    const double v = h.Number();
    if (v < 0.0) h.Fail("must be >= 0");
    return v;
  };
  if (r.Has("decoupled")) {
    const Ctx d = r.Child("decoupled");
    d.OnlyKeys({"target", "hold_s"});
    return ReferenceTrajectory::DecoupledManoeuvre(start, ReadPose(d.Child("target")), lim, hold(d));
  }
  const Ctx w = r.Child("waypoints");
  w.RequireSequence();
  if (w.node.size() == 0) w.Fail("needs at least one waypoint");
  std::vector<Waypoint> points;
  for (std::size_t i = 0; i < w.node.size(); ++i) {
    const Ctx p = w.Item(i);
    p.OnlyKeys({"pose", "hold_s"});
    points.push_back({ReadPose(p.Child("pose")), hold(p)});
  }
  return ReferenceTrajectory::Waypoints(start, points, lim);
}

ControllerSpec ReadController(const Ctx& c) {
  c.OnlyKeys({"type", "preset", "label", "gains"});
  ControllerSpec spec;
  const Ctx type = c.Child("type");
  spec.type = type.String();
  try {
    ControllerPresets(spec.type);
  } catch (const InputError& e) {
    type.Fail(e.what());
  }
  if (c.Has("preset")) {
    const Ctx p = c.Child("preset");
    spec.preset = p.String();
    try {
      ControllerLabel(spec);  // resolves the preset
    } catch (const InputError& e) {
      p.Fail(e.what());
    }
  }
  if (c.Has("label")) spec.label = c.Child("label").String();
  if (c.Has("gains")) {
    const Ctx g = c.Child("gains");
    g.RequireMap();
    for (const auto& kv : g.node) {
      const std::string name = g.KeyName(kv.first);
      const Ctx v = g.Child(name);
      const VecX value = v.node.IsScalar() ? VecX::Constant(1, v.Number()) : v.Vector();
      try {
        CheckControllerGain(spec.type, name, value);
      } catch (const InputError& e) {
        v.Fail(e.what());
      }
      spec.gains.emplace_back(name, value);
    }
  }
  return spec;
}

ControlScenario ControlFromCtx(const Ctx& root, int n) {
  root.OnlyKeys({"duration_s", "control_period_s", "plant_substeps", "plant_solver", "initial_state",
                 "reference", "current_ned_m_s", "current", "disturbance", "tether", "observation", "noise",
                 "allocation", "faults", "controllers"});
  ControlScenario out;
  ClosedLoopScenario& s = out.scenario;
  s.reference = ReferenceTrajectory::Setpoint(BookTaskSetpoint());  // the book's task
  if (root.Has("duration_s")) s.duration_s = root.Child("duration_s").Number();
  if (root.Has("control_period_s")) s.control_period_s = root.Child("control_period_s").Number();
  if (root.Has("plant_substeps")) {
    const Ctx c = root.Child("plant_substeps");
    const double v = c.Number();
    if (v < 1.0 || v > kMaxPlantSubsteps || v != std::floor(v)) {
      c.Fail(fmt::format("must be an integer from 1 to {}", kMaxPlantSubsteps));
    }
    s.plant_substeps = static_cast<int>(v);
  }
  if (root.Has("plant_solver")) ReadSolver(root.Child("plant_solver"), false, &s.plant_solver);
  if (root.Has("initial_state")) s.initial_state = root.Child("initial_state").Vector(12);
  if (root.Has("reference")) {
    const Ctx r = root.Child("reference");
    try {
      s.reference = ReadReference(r, s.initial_state.head<6>());
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.rfind(root.source, 0) == 0) throw;  // already names the line
      r.Fail(what.rfind("reference: ", 0) == 0 ? what.substr(11) : what);
    }
  }
  if (root.Has("current_ned_m_s")) s.environment.current_ned_m_s = root.Child("current_ned_m_s").Vector(3);
  if (root.Has("current")) ReadCurrent(root, &s.environment);
  if (root.Has("disturbance")) s.environment.disturbance = ReadDisturbance(root.Child("disturbance"));
  if (root.Has("tether")) s.environment.tether = ReadTether(root.Child("tether"));
  if (root.Has("faults")) s.faults = ReadFaults(root.Child("faults"), n);
  if (root.Has("noise")) {
    const Ctx no = root.Child("noise");
    no.OnlyKeys({"std", "seed"});
    if (no.Has("std")) {
      const Ctx c = no.Child("std");
      s.noise_std = c.Vector(12);
      if ((s.noise_std.array() < 0.0).any()) c.Fail("standard deviations must be >= 0");
    }
    if (no.Has("seed")) s.noise_seed = ReadSeed(no.Child("seed"));
  }
  if (root.Has("observation")) {
    const Ctx o = root.Child("observation");
    ReadObservation(o, &s);
    const bool noise = !s.noise_std.isZero(0.0);
    if (s.observation == Observation::NoisyState && !noise) o.Fail("noisy_state needs noise.std");
    if (s.observation == Observation::State && noise)
      o.Fail("state shows the true state: noise.std needs noisy_state");
    if (s.observation == Observation::SensorsEkf && root.Has("noise") && root.Child("noise").Has("std")) {
      o.Fail("with sensors+ekf the noise is the sensors' (observation.sensors): give no noise.std");
    }
  } else if (!s.noise_std.isZero(0.0)) {
    s.observation = Observation::NoisyState;
  }
  if (root.Has("allocation")) {
    const Ctx a = root.Child("allocation");
    a.OnlyKeys({"method", "weights", "fault_aware", "detection_delay_s", "priorities"});
    if (a.Has("fault_aware")) {
      const Ctx fa = a.Child("fault_aware");
      try {
        s.fault_aware = fa.node.as<bool>();
      } catch (const YAML::Exception&) {
        fa.Fail("must be true or false");
      }
    }
    if (a.Has("detection_delay_s")) {
      const Ctx d = a.Child("detection_delay_s");
      if (!s.fault_aware) d.Fail("applies with fault_aware: true only");
      s.detection_delay_s = d.Number();
      if (s.detection_delay_s < 0.0) d.Fail("must be >= 0 [s]");
    }
    if (a.Has("priorities")) {
      const Ctx p = a.Child("priorities");
      if (!s.fault_aware) p.Fail("applies with fault_aware: true only");
      s.fault_priorities = p.Vector(6);
      if ((s.fault_priorities.array() <= 0.0).any()) p.Fail("must be 6 positive numbers [X Y Z K M N]");
    }
    if (a.Has("method")) {
      static_assert(static_cast<int>(AllocationMethod::Weighted) == 1 &&
                    static_cast<int>(AllocationMethod::Constrained) == 2);
      out.allocation = static_cast<AllocationMethod>(
          a.Child("method").OneOf({"pseudoinverse", "weighted", "constrained"}));
    }
    if (a.Has("weights")) {
      const Ctx w = a.Child("weights");
      if (out.allocation != AllocationMethod::Weighted) w.Fail("weights apply to the weighted method only");
      out.allocation_weights = w.Vector(n);
      if ((out.allocation_weights.array() <= 0.0).any()) w.Fail("weights must be positive");
    }
  }
  if (root.Has("controllers")) {
    const Ctx c = root.Child("controllers");
    c.RequireSequence();
    if (c.node.size() == 0) c.Fail("needs at least one controller");
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < c.node.size(); ++i) {
      const Ctx item = c.Item(i);
      out.controllers.push_back(ReadController(item));
      const std::string label = ControllerLabel(out.controllers.back());
      if (std::find(labels.begin(), labels.end(), label) != labels.end()) {
        item.Fail(fmt::format("a second controller labelled '{}' (give each a distinct label)", label));
      }
      labels.push_back(label);
    }
  }
  CheckReach(root, s.environment, s.initial_state);
  ValidateClosedLoopScenario(s, root.source);
  return out;
}

}  // namespace

ControlScenario yamlio::ControlScenarioFromCtx(const Ctx& root, int n) {
  root.RequireMap();
  return ControlFromCtx(root, n);
}

ControlScenario ControlScenarioFromYaml(const std::string& text, int n, const std::string& source) {
  const Ctx root = yamlio::Parse(text, source);
  if (!root.node.IsMap())
    throw InputError(fmt::format("{}: expected a YAML map of keys at the top level", source));
  return ControlFromCtx(root, n);
}

ControlScenario LoadControlScenario(const std::string& path, int n) {
  return ControlFromCtx(yamlio::ParseFile(path), n);
}

Scenario ScenarioFromYaml(const std::string& text, int n, const std::string& source) {
  const Ctx root = yamlio::Parse(text, source);
  if (!root.node.IsMap())
    throw InputError(fmt::format("{}: expected a YAML map of keys at the top level", source));
  return FromCtx(root, n);
}

Scenario LoadScenario(const std::string& path, int n) { return FromCtx(yamlio::ParseFile(path), n); }

}  // namespace rovbench
