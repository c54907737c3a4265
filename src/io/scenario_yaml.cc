#include "rovbench/io/scenario_yaml.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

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
  root.OnlyKeys(
      {"duration_s", "sample_time_s", "initial_state", "inputs", "current_ned_m_s", "disturbance", "solver"});
  Scenario s;
  if (root.Has("duration_s")) s.duration_s = root.Child("duration_s").Number();
  if (root.Has("sample_time_s")) s.sample_time_s = root.Child("sample_time_s").Number();
  if (root.Has("initial_state")) s.initial_state = root.Child("initial_state").Vector(12);
  if (root.Has("current_ned_m_s")) s.environment.current_ned_m_s = root.Child("current_ned_m_s").Vector(3);
  if (root.Has("disturbance")) s.environment.disturbance = ReadDisturbance(root.Child("disturbance"));
  if (root.Has("solver")) ReadSolver(root.Child("solver"), true, &s.solver);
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
      const std::string name = kv.first.as<std::string>();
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
                 "reference", "current_ned_m_s", "disturbance", "noise", "allocation", "controllers"});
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
  if (root.Has("disturbance")) s.environment.disturbance = ReadDisturbance(root.Child("disturbance"));
  if (root.Has("noise")) {
    const Ctx no = root.Child("noise");
    no.OnlyKeys({"std", "seed"});
    if (no.Has("std")) {
      const Ctx c = no.Child("std");
      s.noise_std = c.Vector(12);
      if ((s.noise_std.array() < 0.0).any()) c.Fail("standard deviations must be >= 0");
    }
    if (no.Has("seed")) {
      const Ctx c = no.Child("seed");
      const double v = c.Number();
      if (v < 0.0 || v > 9007199254740992.0 || v != std::floor(v)) c.Fail("must be a non-negative integer");
      s.noise_seed = static_cast<std::uint64_t>(v);
    }
  }
  if (root.Has("allocation")) {
    const Ctx a = root.Child("allocation");
    a.OnlyKeys({"method", "weights"});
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
  ValidateClosedLoopScenario(s, root.source);
  return out;
}

}  // namespace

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
