#include "rovbench/io/scenario_yaml.h"

#include <fmt/format.h>

#include "rovbench/model/errors.h"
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

Scenario FromCtx(const Ctx& root, int n) {
  root.OnlyKeys(
      {"duration_s", "sample_time_s", "initial_state", "inputs", "current_ned_m_s", "disturbance", "solver"});
  Scenario s;
  if (root.Has("duration_s")) s.duration_s = root.Child("duration_s").Number();
  if (root.Has("sample_time_s")) s.sample_time_s = root.Child("sample_time_s").Number();
  if (root.Has("initial_state")) s.initial_state = root.Child("initial_state").Vector(12);
  if (root.Has("current_ned_m_s")) s.environment.current_ned_m_s = root.Child("current_ned_m_s").Vector(3);
  if (root.Has("disturbance")) s.environment.disturbance = ReadDisturbance(root.Child("disturbance"));
  if (root.Has("solver")) {
    const Ctx so = root.Child("solver");
    so.OnlyKeys({"method", "rtol", "atol", "step_s"});
    if (so.Has("method") && so.Child("method").OneOf({"dopri5", "rk4"}) == 1) s.solver.kind = SolverKind::Rk4;
    if (so.Has("rtol")) s.solver.rtol = so.Child("rtol").Number();
    if (so.Has("atol")) s.solver.atol = so.Child("atol").Number();
    if (so.Has("step_s")) s.solver.rk4_step_s = so.Child("step_s").Number();
  }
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

}  // namespace

Scenario ScenarioFromYaml(const std::string& text, int n, const std::string& source) {
  const Ctx root = yamlio::Parse(text, source);
  if (!root.node.IsMap())
    throw InputError(fmt::format("{}: expected a YAML map of keys at the top level", source));
  return FromCtx(root, n);
}

Scenario LoadScenario(const std::string& path, int n) { return FromCtx(yamlio::ParseFile(path), n); }

}  // namespace rovbench
