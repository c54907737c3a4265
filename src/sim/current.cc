#include "rovbench/sim/current.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

void ValidateProcess(const GaussMarkovProcess& p, const std::string& at, const std::string& unit) {
  auto fail = [&](const char* key, double v, const std::string& why, const std::string& u) {
    throw InputError(fmt::format("{}.{}: {}, got {} [{}]", at, key, why, v, u));
  };
  const std::string rate_unit = unit + "/sqrt(s)";
  if (!std::isfinite(p.mean)) fail("mean", p.mean, "must be finite", unit);
  if (!std::isfinite(p.initial)) fail("initial", p.initial, "must be finite", unit);
  if (!std::isfinite(p.time_constant_s) || p.time_constant_s <= 0.0)
    fail("time_constant_s", p.time_constant_s, "must be > 0", "s");
  if (!std::isfinite(p.noise_intensity) || p.noise_intensity < 0.0)
    fail("noise_intensity", p.noise_intensity, "must be finite and >= 0", rate_unit);
  if (std::isnan(p.min) || std::isnan(p.max) || !(p.min <= p.max))
    throw InputError(fmt::format("{}: min ({}) must not exceed max ({}) [{}]", at, p.min, p.max, unit));
  const std::string within = fmt::format("must lie within [min, max] = [{}, {}]", p.min, p.max);
  if (p.initial < p.min || p.initial > p.max) fail("initial", p.initial, within, unit);
  if (p.mean < p.min || p.mean > p.max) fail("mean", p.mean, within, unit);
}

double Interp(const std::vector<double>& xs, const std::vector<double>& ys, double x, double* slope) {
  if (x <= xs.front()) {
    *slope = 0.0;
    return ys.front();
  }
  if (x >= xs.back()) {
    *slope = 0.0;
    return ys.back();
  }
  const auto i = static_cast<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin());
  *slope = (ys[i] - ys[i - 1]) / (xs[i] - xs[i - 1]);
  return ys[i - 1] + *slope * (x - xs[i - 1]);
}

}  // namespace

void ValidateCurrentVariation(const CurrentVariation& c, const std::string& source) {
  const std::string at = source + ": current";
  if (c.gauss_markov) {
    ValidateProcess(c.speed, at + ".speed", "m/s");
    if (c.speed.min < 0.0)
      throw InputError(fmt::format("{}.speed.min: a speed must be >= 0, got {} [m/s]", at, c.speed.min));
    ValidateProcess(c.direction, at + ".direction", "rad");
    if (!std::isfinite(c.step_s) || c.step_s <= 0.0)
      throw InputError(fmt::format("{}.step_s: must be > 0, got {} [s]", at, c.step_s));
  }
  if (c.profile_depth_m.size() != c.profile_factor.size()) {
    throw InputError(fmt::format("{}.profile: depth_m has {} entries and factor {}", at,
                                 c.profile_depth_m.size(), c.profile_factor.size()));
  }
  if (c.profile_depth_m.size() == 1)
    throw InputError(fmt::format("{}.profile: needs at least 2 rows (2 give a linear profile)", at));
  for (std::size_t i = 0; i < c.profile_depth_m.size(); ++i) {
    const double z = c.profile_depth_m[i], f = c.profile_factor[i];
    if (!std::isfinite(z))
      throw InputError(fmt::format("{}.profile.depth_m: must be finite, got {} [m]", at, z));
    if (!std::isfinite(f) || f < 0.0)
      throw InputError(fmt::format("{}.profile.factor: must be finite and >= 0, got {}", at, f));
    if (i > 0 && !(z > c.profile_depth_m[i - 1])) {
      throw InputError(fmt::format("{}.profile.depth_m: must be strictly increasing ({} after {}) [m]", at, z,
                                   c.profile_depth_m[i - 1]));
    }
  }
}

CurrentField::CurrentField(const Vec3& constant_ned, const CurrentVariation& variation)
    : constant_(constant_ned), v_(variation) {
  if (!v_.gauss_markov) return;
  normal_.emplace(v_.seed);
  const double h = v_.step_s;
  auto exact = [h](const GaussMarkovProcess& p, double* decay, double* kick) {
    *decay = std::exp(-h / p.time_constant_s);
    *kick = p.noise_intensity * std::sqrt(p.time_constant_s * (1.0 - *decay * *decay) / 2.0);
  };
  exact(v_.speed, &decay_, &kick_);
  exact(v_.direction, &decay_dir_, &kick_dir_);
  speed_.push_back(v_.speed.initial);
  direction_.push_back(v_.direction.initial);
}

void CurrentField::Extend(std::size_t knots) {
  while (speed_.size() < knots) {
    // Speed first, then direction, knot by knot: the documented order of the draws.
    const double ns = (*normal_)(), nd = (*normal_)();
    const GaussMarkovProcess &s = v_.speed, &d = v_.direction;
    speed_.push_back(std::clamp(s.mean + decay_ * (speed_.back() - s.mean) + kick_ * ns, s.min, s.max));
    direction_.push_back(
        std::clamp(d.mean + decay_dir_ * (direction_.back() - d.mean) + kick_dir_ * nd, d.min, d.max));
  }
}

double CurrentField::Profile(double z, double* slope) const {
  if (v_.profile_depth_m.empty()) {
    *slope = 0.0;
    return 1.0;
  }
  return Interp(v_.profile_depth_m, v_.profile_factor, z, slope);
}

double CurrentField::Speed(double t) {
  if (!v_.gauss_markov) return std::hypot(constant_(0), constant_(1));
  const double u = std::max(t, 0.0) / v_.step_s;
  const auto k = static_cast<std::size_t>(u);
  Extend(k + 2);
  const double w = u - static_cast<double>(k);
  return speed_[k] + w * (speed_[k + 1] - speed_[k]);
}

double CurrentField::Direction(double t) {
  if (!v_.gauss_markov) return std::atan2(constant_(1), constant_(0));
  const double u = std::max(t, 0.0) / v_.step_s;
  const auto k = static_cast<std::size_t>(u);
  Extend(k + 2);
  const double w = u - static_cast<double>(k);
  return direction_[k] + w * (direction_[k + 1] - direction_[k]);
}

void CurrentField::At(double t, double z, double z_dot, Vec3* velocity, Vec3* rate) {
  double slope;
  const double f = Profile(z, &slope);
  if (!v_.gauss_markov) {
    *velocity = f * constant_;
    *rate = (slope * z_dot) * constant_;
    return;
  }
  const double u = std::max(t, 0.0) / v_.step_s;
  const auto k = static_cast<std::size_t>(u);
  Extend(k + 2);
  const double w = u - static_cast<double>(k);
  const double V = speed_[k] + w * (speed_[k + 1] - speed_[k]);
  const double beta = direction_[k] + w * (direction_[k + 1] - direction_[k]);
  const double V_dot = t < 0.0 ? 0.0 : (speed_[k + 1] - speed_[k]) / v_.step_s;
  const double beta_dot = t < 0.0 ? 0.0 : (direction_[k + 1] - direction_[k]) / v_.step_s;
  const double c = std::cos(beta), s = std::sin(beta);
  *velocity = Vec3(f * V * c, f * V * s, 0.0);
  *rate = Vec3(f * (V_dot * c - V * beta_dot * s) + slope * z_dot * V * c,
               f * (V_dot * s + V * beta_dot * c) + slope * z_dot * V * s, 0.0);
}

}  // namespace rovbench
