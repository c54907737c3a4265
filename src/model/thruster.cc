#include "rovbench/model/thruster.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "rovbench/common/errors.h"

namespace rovbench {

const char* ThrusterKindName(ThrusterModel::Kind k) {
  switch (k) {
    case ThrusterModel::Kind::Static:
      return "static";
    case ThrusterModel::Kind::FirstOrder:
      return "first-order";
    case ThrusterModel::Kind::Propeller:
      return "propeller";
  }
  return "?";
}

double SteadyThrust(const ThrusterModel& m, double gain, double u) {
  if (!m.curve_V.empty()) {
    // Linear interpolation, the end values held outside the table (the command is already
    // saturated, so a table that spans the limits is never extrapolated).
    const auto& xs = m.curve_V;
    if (u <= xs.front()) return m.curve_N.front();
    if (u >= xs.back()) return m.curve_N.back();
    const auto hi = std::upper_bound(xs.begin(), xs.end(), u);
    const auto i = static_cast<std::size_t>(hi - xs.begin());
    const double w = (u - xs[i - 1]) / (xs[i] - xs[i - 1]);
    return m.curve_N[i - 1] + w * (m.curve_N[i] - m.curve_N[i - 1]);
  }
  double e = u;
  if (m.dead_zone_V > 0.0) e = std::abs(u) <= m.dead_zone_V ? 0.0 : u - std::copysign(m.dead_zone_V, u);
  return e >= 0.0 ? gain * e : gain * m.reverse_ratio * e;
}

double PropellerDrag(const ThrusterModel& m) {
  const double n_ref = std::sqrt(m.reference_thrust_N / m.thrust_coefficient_N_s2);
  return 1.0 / (2.0 * m.time_constant_s * n_ref);
}

double ThrusterStateForThrust(const ThrusterModel& m, double thrust) {
  if (m.kind != ThrusterModel::Kind::Propeller) return thrust;
  return std::copysign(std::sqrt(std::abs(thrust) / m.thrust_coefficient_N_s2), thrust);
}

double ThrustFromState(const ThrusterModel& m, double s) {
  if (m.kind != ThrusterModel::Kind::Propeller) return s;
  return m.thrust_coefficient_N_s2 * s * std::abs(s);
}

double ThrusterStateRate(const ThrusterModel& m, double s, double steady) {
  if (m.kind == ThrusterModel::Kind::Propeller) {
    return PropellerDrag(m) * (steady / m.thrust_coefficient_N_s2 - s * std::abs(s));
  }
  if (m.kind == ThrusterModel::Kind::Static) return 0.0;
  const double rate = (steady - s) / m.time_constant_s;
  if (m.rate_limit_N_s > 0.0) return std::clamp(rate, -m.rate_limit_N_s, m.rate_limit_N_s);
  return rate;
}

void ValidateThrusterModel(const ThrusterModel& m, const std::string& source, const std::string& key) {
  auto fail = [&](const std::string& field, const std::string& why) {
    throw InputError(fmt::format("{}: {}.{}: {}", source, key, field, why));
  };
  auto finite = [&](double v, const char* field, const char* unit) {
    if (!std::isfinite(v)) fail(field, fmt::format("must be finite, got {} [{}]", v, unit));
  };
  finite(m.dead_zone_V, "dead_zone_V", "V");
  finite(m.reverse_ratio, "reverse_ratio", "1");
  finite(m.time_constant_s, "time_constant_s", "s");
  finite(m.rate_limit_N_s, "rate_limit_N_s", "N/s");
  finite(m.thrust_coefficient_N_s2, "thrust_coefficient_N_s2", "N s^2/rad^2");
  finite(m.reference_thrust_N, "reference_thrust_N", "N");
  if (m.dead_zone_V < 0.0) fail("dead_zone_V", fmt::format("must be >= 0, got {} [V]", m.dead_zone_V));
  if (m.reverse_ratio <= 0.0) fail("reverse_ratio", fmt::format("must be > 0, got {}", m.reverse_ratio));
  if (m.curve_V.size() != m.curve_N.size())
    fail("thrust_curve",
         fmt::format("voltage_V has {} entries and thrust_N {}", m.curve_V.size(), m.curve_N.size()));
  if (!m.curve_V.empty()) {
    if (m.curve_V.size() < 2) fail("thrust_curve", "needs at least 2 points");
    if (m.dead_zone_V != 0.0 || m.reverse_ratio != 1.0) {
      fail("thrust_curve",
           "a tabulated curve already holds the dead zone and the reverse gain: give "
           "dead_zone_V and reverse_ratio without a curve only");
    }
    for (std::size_t i = 0; i < m.curve_V.size(); ++i) {
      finite(m.curve_V[i], "thrust_curve.voltage_V", "V");
      finite(m.curve_N[i], "thrust_curve.thrust_N", "N");
      if (i > 0 && !(m.curve_V[i] > m.curve_V[i - 1])) {
        fail("thrust_curve.voltage_V",
             fmt::format("must be strictly increasing ({} after {})", m.curve_V[i], m.curve_V[i - 1]));
      }
    }
  }
  switch (m.kind) {
    case ThrusterModel::Kind::Static:
      if (m.time_constant_s != 0.0 || m.rate_limit_N_s != 0.0)
        fail("model", "a static thruster has no time_constant_s or rate_limit_N_s");
      break;
    case ThrusterModel::Kind::FirstOrder:
      if (m.time_constant_s <= 0.0)
        fail("time_constant_s", fmt::format("must be > 0, got {} [s]", m.time_constant_s));
      if (m.rate_limit_N_s < 0.0)
        fail("rate_limit_N_s", fmt::format("must be > 0 (or absent), got {} [N/s]", m.rate_limit_N_s));
      break;
    case ThrusterModel::Kind::Propeller:
      if (m.time_constant_s <= 0.0)
        fail("time_constant_s", fmt::format("must be > 0, got {} [s]", m.time_constant_s));
      if (m.thrust_coefficient_N_s2 <= 0.0)
        fail("thrust_coefficient_N_s2",
             fmt::format("must be > 0, got {} [N s^2/rad^2]", m.thrust_coefficient_N_s2));
      if (m.reference_thrust_N <= 0.0)
        fail("reference_thrust_N", fmt::format("must be > 0, got {} [N]", m.reference_thrust_N));
      if (m.rate_limit_N_s != 0.0) fail("rate_limit_N_s", "applies to the first-order model only");
      break;
  }
}

}  // namespace rovbench
