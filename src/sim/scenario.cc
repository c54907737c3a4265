#include "rovbench/sim/scenario.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "rovbench/common/errors.h"
#include "rovbench/model/dynamics.h"

namespace rovbench {

namespace {

// Index of the last row with time <= t (0 if t is before the first row).
std::size_t RowAtOrBefore(const std::vector<double>& times, double t) {
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  return it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin() - 1);
}

template <typename V>
void Interpolate(const std::vector<double>& times, const std::vector<V>& values, double t, bool linear,
                 V* out) {
  const std::size_t k = RowAtOrBefore(times, t);
  if (!linear || k + 1 >= times.size() || t <= times[k]) {
    *out = values[k];
    return;
  }
  const double s = (t - times[k]) / (times[k + 1] - times[k]);
  *out = (1.0 - s) * values[k] + s * values[k + 1];
}

void RequireIncreasing(const std::vector<double>& t, const std::string& source, const char* key) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]))
      throw InputError(fmt::format("{}: {}: row {}: time is not finite", source, key, i + 1));
    if (i > 0 && !(t[i] > t[i - 1])) {
      throw InputError(fmt::format("{}: {}: row {}: times must be strictly increasing ({} after {})", source,
                                   key, i + 1, t[i], t[i - 1]));
    }
  }
}

}  // namespace

InputSchedule InputSchedule::Constant(const VecX& commands_V) {
  InputSchedule s;
  s.times_s = {0.0};
  s.commands_V = {commands_V};
  return s;
}

VecX InputSchedule::At(double t) const {
  VecX out;
  Interpolate(times_s, commands_V, t, interpolation == Interpolation::Linear, &out);
  return out;
}

void InputSchedule::At(double t, VecX* out) const {
  Interpolate(times_s, commands_V, t, interpolation == Interpolation::Linear, out);
}

void InputSchedule::AtInSegment(double t, double seg_start, double seg_end, VecX* out) const {
  if (interpolation == Interpolation::Previous) {
    Interpolate(times_s, commands_V, seg_start, false, out);
  } else {
    Interpolate(times_s, commands_V, std::clamp(t, seg_start, seg_end), true, out);
  }
}

Vec6 Disturbance::At(double t) const {
  switch (kind) {
    case Kind::None:
      return Vec6::Zero();
    case Kind::Constant:
      return constant;
    case Kind::Sinusoid:
      return offset + amplitude.cwiseProduct((frequency_rad_s * t + phase_rad).array().sin().matrix());
    case Kind::Table: {
      Vec6 out;
      Interpolate(times_s, values, t, true, &out);
      return out;
    }
  }
  return Vec6::Zero();
}

const char* SolverName(SolverKind k) { return k == SolverKind::Dopri5 ? "dopri5" : "rk4"; }

SolverKind ParseSolverKind(const std::string& name, const std::string& what) {
  if (name == "dopri5") return SolverKind::Dopri5;
  if (name == "rk4") return SolverKind::Rk4;
  throw InputError(fmt::format("{}: solver '{}' (expected dopri5 or rk4)", what, name));
}

void ValidateSolverOptions(const SolverOptions& s, const std::string& what, bool check_rk4_step) {
  auto positive = [&](double x, const char* key) {
    if (!std::isfinite(x) || x <= 0.0) {
      throw InputError(fmt::format("{}.{}: must be a positive finite number, got {}", what, key, x));
    }
  };
  positive(s.rtol, "rtol");
  positive(s.atol, "atol");
  if (check_rk4_step) positive(s.rk4_step_s, "step_s");
}

void CheckTetherReach(const Environment& e, const Vec12& x0, const std::string& source) {
  if (!e.tether) return;
  const TetherParameters& p = *e.tether;
  const Mat3 R = RotationBodyToNed<double>(Vec3(x0.segment<3>(3)));
  const double d = (x0.head<3>() + R * p.attachment_body_m - p.anchor_ned_m).norm();
  if (d > p.length_m) {
    throw InputError(
        fmt::format("{}: tether.length_m: {} m is shorter than the {:.6g} m from the anchor to the "
                    "vehicle's attachment point at t = 0 (move the anchor or lengthen the tether)",
                    source, p.length_m, d));
  }
}

void ValidateEnvironment(const Environment& e, const std::string& source) {
  if (!e.current_ned_m_s.allFinite()) {
    throw InputError(fmt::format("{}: current_ned_m_s: contains a non-finite number", source));
  }
  ValidateCurrentVariation(e.current_variation, source);
  if (e.tether) ValidateTetherParameters(*e.tether, source);
  const Disturbance& d = e.disturbance;
  if (!(d.constant.allFinite() && d.offset.allFinite() && d.amplitude.allFinite() &&
        d.frequency_rad_s.allFinite() && d.phase_rad.allFinite())) {
    throw InputError(fmt::format("{}: disturbance: contains a non-finite number", source));
  }
  if (d.kind == Disturbance::Kind::Table) {
    if (d.times_s.empty() || d.times_s.size() != d.values.size()) {
      throw InputError(fmt::format("{}: disturbance.table: needs at least one row", source));
    }
    RequireIncreasing(d.times_s, source, "disturbance.table");
    for (std::size_t i = 0; i < d.values.size(); ++i) {
      if (!d.values[i].allFinite()) {
        throw InputError(fmt::format("{}: disturbance.table: row {}: non-finite value", source, i + 1));
      }
    }
  }
}

void ValidateScenario(const Scenario& s, int n, const std::string& source) {
  auto positive = [&](double x, const char* key) {
    if (!std::isfinite(x) || x <= 0.0) {
      throw InputError(fmt::format("{}: {}: must be a positive finite number, got {}", source, key, x));
    }
  };
  positive(s.duration_s, "duration_s");
  positive(s.sample_time_s, "sample_time_s");
  if (s.duration_s / s.sample_time_s > 1e8) {
    throw InputError(fmt::format("{}: sample_time_s: {} s over {} s gives more than 1e8 samples", source,
                                 s.sample_time_s, s.duration_s));
  }
  ValidateSolverOptions(s.solver, source + ": solver");
  if (!s.initial_state.allFinite())
    throw InputError(fmt::format("{}: initial_state: contains a non-finite number", source));
  if (std::abs(std::cos(s.initial_state(4))) < std::sin(kEulerMarginRad)) {
    throw InputError(
        fmt::format("{}: initial_state: theta = {} rad is at the Euler-angle singularity (+-90 deg)", source,
                    s.initial_state(4)));
  }
  if (s.inputs.times_s.empty() || s.inputs.times_s.size() != s.inputs.commands_V.size()) {
    throw InputError(fmt::format("{}: inputs: needs at least one row of thruster commands", source));
  }
  RequireIncreasing(s.inputs.times_s, source, "inputs");
  for (std::size_t i = 0; i < s.inputs.commands_V.size(); ++i) {
    const VecX& c = s.inputs.commands_V[i];
    if (c.size() != n) {
      throw InputError(fmt::format("{}: inputs: row {}: {} thruster commands given, the vehicle has {}",
                                   source, i + 1, c.size(), n));
    }
    if (!c.allFinite())
      throw InputError(fmt::format("{}: inputs: row {}: non-finite thruster command", source, i + 1));
  }
  ValidateEnvironment(s.environment, source);
  CheckTetherReach(s.environment, s.initial_state, source);
}

}  // namespace rovbench
