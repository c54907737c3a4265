#include "rovbench/control/reference.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

void CheckLimits(const PathLimits& l) {
  auto positive = [](double v, const char* key) {
    if (!std::isfinite(v) || v <= 0.0)
      throw InputError(fmt::format("reference: {} must be a positive finite number, got {}", key, v));
  };
  positive(l.speed_m_s, "speed_m_s");
  positive(l.acceleration_m_s2, "acceleration_m_s2");
  positive(l.angular_rate_rad_s, "angular_rate_rad_s");
  positive(l.angular_accel_rad_s2, "angular_accel_rad_s2");
}

// The smaller of a / b over the parts of the path that move (inf when nothing moves).
double RateBound(double translation, double rotation, double lin, double ang) {
  double r = std::numeric_limits<double>::infinity();
  if (translation > 0.0) r = std::min(r, lin / translation);
  if (rotation > 0.0) r = std::min(r, ang / rotation);
  return r;
}

}  // namespace

ReferenceTrajectory::ReferenceTrajectory() : kind_("setpoint"), poses_{Vec6::Zero()} {}

ReferenceTrajectory ReferenceTrajectory::Setpoint(const Vec6& eta_d) {
  if (!eta_d.allFinite()) throw InputError("reference: the set-point contains a non-finite number");
  ReferenceTrajectory r;
  r.poses_ = {eta_d};
  return r;
}

ReferenceTrajectory ReferenceTrajectory::Waypoints(const Vec6& start, const std::vector<Waypoint>& waypoints,
                                                   const PathLimits& limits) {
  CheckLimits(limits);
  if (!start.allFinite()) throw InputError("reference: the start pose contains a non-finite number");
  if (waypoints.empty()) throw InputError("reference: a waypoint path needs at least one waypoint");
  ReferenceTrajectory r;
  r.kind_ = "waypoints";
  r.poses_ = {start};
  double t = 0.0;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const Waypoint& w = waypoints[i];
    if (!w.pose.allFinite())
      throw InputError(fmt::format("reference: waypoint {} contains a non-finite number", i + 1));
    if (!std::isfinite(w.hold_s) || w.hold_s < 0.0)
      throw InputError(fmt::format("reference: waypoint {}: hold_s must be finite and >= 0", i + 1));
    Segment s;
    s.t0 = t;
    s.from = r.poses_.back();
    s.delta = w.pose - s.from;
    // Angles the short way round: the end pose is from + wrapped delta, which PoseError treats
    // as the waypoint itself.
    for (int k = 3; k < 6; ++k) s.delta(k) = WrapAngle(s.delta(k));
    s.hold_s = w.hold_s;
    const double lt = s.delta.head<3>().norm(), lr = s.delta.tail<3>().norm();
    if (lt > 0.0 || lr > 0.0) {
      s.rate = RateBound(lt, lr, limits.speed_m_s, limits.angular_rate_rad_s);
      const double acc = RateBound(lt, lr, limits.acceleration_m_s2, limits.angular_accel_rad_s2);
      s.ramp_s = s.rate / acc;
      if (s.rate * s.ramp_s >= 1.0) {  // never reaches cruise: a triangular profile
        s.ramp_s = 1.0 / std::sqrt(acc);
        s.rate = acc * s.ramp_s;
        s.cruise_s = 0.0;
      } else {
        s.cruise_s = (1.0 - s.rate * s.ramp_s) / s.rate;
      }
    }
    t += s.motion_s() + s.hold_s;
    r.poses_.push_back(s.from + s.delta);
    r.segments_.push_back(s);
  }
  return r;
}

ReferenceTrajectory ReferenceTrajectory::DecoupledManoeuvre(const Vec6& start, const Vec6& target,
                                                            const PathLimits& limits, double hold_s) {
  if (!start.allFinite() || !target.allFinite())
    throw InputError("reference: the decoupled manoeuvre's start or target contains a non-finite number");
  const double dx = target(0) - start(0), dy = target(1) - start(1);
  std::vector<Waypoint> w;
  Vec6 p = start;
  p(3) = target(3);
  p(4) = target(4);
  if (std::hypot(dx, dy) > 0.01) {
    p(5) = std::atan2(dy, dx);  // face the target: the horizontal leg is pure surge
    w.push_back({p, 0.0});
    p(0) = target(0);
    p(1) = target(1);
    w.push_back({p, 0.0});
  }
  p(2) = target(2);  // vertical leg at constant heading
  w.push_back({p, 0.0});
  w.push_back({target, hold_s});
  ReferenceTrajectory r = Waypoints(start, w, limits);
  r.kind_ = "decoupled";
  return r;
}

Reference ReferenceTrajectory::At(double t) const {
  Reference ref;
  if (segments_.empty()) {
    ref.eta = poses_.front();
    return ref;
  }
  // Segments are few (a handful of waypoints): a linear scan costs less than a search would.
  const Segment* s = &segments_.front();
  for (const Segment& seg : segments_) {
    if (t >= seg.t0) s = &seg;
  }
  const double tau = std::max(0.0, t - s->t0);
  double pos = 1.0, vel = 0.0, acc = 0.0;
  if (s->rate > 0.0) {
    const double a = s->rate / s->ramp_s;
    const double ramp = s->ramp_s, cruise_end = s->ramp_s + s->cruise_s, end = s->motion_s();
    if (tau < ramp) {
      pos = 0.5 * a * tau * tau;
      vel = a * tau;
      acc = a;
    } else if (tau < cruise_end) {
      pos = 0.5 * s->rate * ramp + s->rate * (tau - ramp);
      vel = s->rate;
    } else if (tau < end) {
      const double left = end - tau;
      pos = 1.0 - 0.5 * a * left * left;
      vel = a * left;
      acc = -a;
    }
  }
  ref.eta = s->from + pos * s->delta;
  ref.eta_dot = vel * s->delta;
  ref.eta_ddot = acc * s->delta;
  return ref;
}

double ReferenceTrajectory::end_time_s() const {
  if (segments_.empty()) return 0.0;
  const Segment& s = segments_.back();
  return s.t0 + s.motion_s();
}

bool ReferenceTrajectory::IsFinite() const {
  for (const Vec6& p : poses_) {
    if (!p.allFinite()) return false;
  }
  return true;
}

}  // namespace rovbench
