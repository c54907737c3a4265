// Reference trajectories for the closed loop (book Chapter 4 and Sect. 1.6): a set-point, a
// sequence of waypoints joined by straight lines, and the decoupled manoeuvre of Fig. 1.3
// (horizontal-plane motion to the target, then vertical-plane motion at constant heading).
//
// Every reference is a function of time only, never of the vehicle's state: each controller in a
// comparison then chases exactly the same eta_d(t), so a metric difference is the controller's and
// not the reference's. Waypoints are passed on a schedule, not on arrival (no acceptance radius).
#pragma once

#include <string>
#include <vector>

#include "rovbench/control/controller.h"

namespace rovbench {

/// One pose to pass through, eta = [x y z (NED, m); phi theta psi (rad)], and how long the
/// reference rests there once it arrives [s].
struct Waypoint {
  Vec6 pose = Vec6::Zero();
  double hold_s = 0.0;
};

/// How fast the reference moves between waypoints. Each segment follows a trapezoidal speed
/// profile along the straight line in pose space: it accelerates, cruises and decelerates, so
/// eta_dot is continuous and eta_ddot piecewise constant (what backstepping's alpha_dot needs).
/// The segment's duration is set by whichever of translation and rotation is slower.
struct PathLimits {
  double speed_m_s = 0.1;              ///< cruise speed along the line [m/s]
  double acceleration_m_s2 = 0.02;     ///< [m/s^2]
  double angular_rate_rad_s = 0.1;     ///< cruise rate of the angles [rad/s]
  double angular_accel_rad_s2 = 0.02;  ///< [rad/s^2]
};

class ReferenceTrajectory {
 public:
  /// Holds eta_d = 0.
  ReferenceTrajectory();
  /// Holds eta_d from t = 0 (the book's task: x_d = y_d = 2 m).
  static ReferenceTrajectory Setpoint(const Vec6& eta_d);
  /// Starts at `start` (normally the initial pose) and visits the waypoints in order, then holds
  /// the last. Angles move the short way round. InputError on a non-finite pose, a negative hold or
  /// non-positive limits.
  static ReferenceTrajectory Waypoints(const Vec6& start, const std::vector<Waypoint>& waypoints,
                                       const PathLimits& limits);
  /// Fig. 1.3: turn on the spot to face the target's horizontal position (if it is more than 1 cm
  /// away), move forward along the horizontal straight line at the start depth, change depth at
  /// constant heading, then turn to the target's heading. Roll and pitch references stay at the
  /// target's values throughout.
  static ReferenceTrajectory DecoupledManoeuvre(const Vec6& start, const Vec6& target,
                                                const PathLimits& limits, double hold_s = 0.0);

  /// eta_d(t), eta_d_dot(t), eta_d_ddot(t); t < 0 reads the start, t past the end the last pose.
  Reference At(double t) const;
  /// The pose the reference ends at.
  const Vec6& final_pose() const { return poses_.back(); }
  /// When it arrives there (0 for a set-point) [s].
  double end_time_s() const;
  /// The corners of the path, start first (one entry for a set-point).
  const std::vector<Vec6>& corners() const { return poses_; }
  /// "setpoint", "waypoints" or "decoupled".
  const std::string& kind() const { return kind_; }
  bool IsFinite() const;

 private:
  struct Segment {
    double t0 = 0.0;        ///< start of motion [s]
    double ramp_s = 0.0;    ///< acceleration (and deceleration) time [s]
    double cruise_s = 0.0;  ///< time at cruise rate [s]
    double rate = 0.0;      ///< cruise rate of the path parameter s in [0, 1] [1/s]
    double hold_s = 0.0;    ///< rest at the end [s]
    Vec6 from, delta;       ///< eta = from + s delta
    double motion_s() const { return 2.0 * ramp_s + cruise_s; }
  };
  std::string kind_;
  std::vector<Vec6> poses_;
  std::vector<Segment> segments_;
};

}  // namespace rovbench
