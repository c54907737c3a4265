// Reference trajectories: set-point, waypoints on a trapezoidal speed profile, and the decoupled
// manoeuvre of Fig. 1.3; then controllers tracking them in closed loop.
#include "rovbench/control/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"
#include "test_util.h"

namespace rovbench {
namespace {

Vec6 Pose(double x, double y, double z, double psi) { return (Vec6() << x, y, z, 0, 0, psi).finished(); }

TEST(Reference, SetpointHoldsItsPoseWithZeroDerivatives) {
  const Vec6 p = Pose(2, 2, 1, 0.5);
  const ReferenceTrajectory r = ReferenceTrajectory::Setpoint(p);
  for (double t : {-1.0, 0.0, 17.3, 1e6}) {
    const Reference ref = r.At(t);
    EXPECT_EQ(ref.eta, p);
    EXPECT_TRUE(ref.eta_dot.isZero(0.0));
    EXPECT_TRUE(ref.eta_ddot.isZero(0.0));
  }
  EXPECT_EQ(r.end_time_s(), 0.0);
  EXPECT_EQ(r.kind(), "setpoint");
}

// Central differences of eta and eta_dot against the stated derivatives, away from the instants
// where eta_ddot jumps (there the difference straddles two values).
void ExpectConsistentDerivatives(const ReferenceTrajectory& r, double t_end) {
  constexpr double h = 1e-5;
  int checked = 0;
  for (double t = 0.013; t < t_end; t += t_end / 61.0) {
    const Reference a = r.At(t - h), b = r.At(t), c = r.At(t + h);
    if (!test::Near(a.eta_ddot, c.eta_ddot, 0.0)) continue;  // a profile corner in between
    // Truncation O(h^2 * eta_dddot) = 0 on each polynomial piece; rounding ~1e-16 / h.
    EXPECT_TRUE(test::Near(Vec6((c.eta - a.eta) / (2 * h)), b.eta_dot, 1e-8)) << "t = " << t;
    EXPECT_TRUE(test::Near(Vec6((c.eta_dot - a.eta_dot) / (2 * h)), b.eta_ddot, 1e-7)) << "t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(Reference, WaypointsArePassedOnScheduleWithinTheLimits) {
  PathLimits lim;
  lim.speed_m_s = 0.2;
  lim.acceleration_m_s2 = 0.05;
  lim.angular_rate_rad_s = 0.1;
  lim.angular_accel_rad_s2 = 0.05;
  const Vec6 start = Vec6::Zero();
  const std::vector<Waypoint> w{{Pose(4, 0, 0, 0), 5.0}, {Pose(4, 3, 1, 0), 0.0}, {Pose(4, 3, 1, 1.0), 2.0}};
  const ReferenceTrajectory r = ReferenceTrajectory::Waypoints(start, w, lim);
  ASSERT_EQ(r.corners().size(), 4u);
  // Segment 1: 4 m at 0.2 m/s with 0.05 m/s^2 ramps of 4 s: 4 + 16 + 4 = 24 s, then 5 s of hold.
  EXPECT_NEAR(r.At(24.0).eta(0), 4.0, 1e-12);
  EXPECT_TRUE(test::Near(r.At(26.0).eta, Pose(4, 0, 0, 0), 1e-12));
  EXPECT_TRUE(r.At(26.0).eta_dot.isZero(0.0));
  // Mid-cruise the speed is exactly the limit.
  EXPECT_NEAR(r.At(12.0).eta_dot(0), 0.2, 1e-12);
  double max_speed = 0.0, max_acc = 0.0, max_rate = 0.0;
  Vec6 prev = r.At(0.0).eta, prev_dot = Vec6::Zero();
  for (double t = 0.0; t <= r.end_time_s() + 5.0; t += 0.01) {
    const Reference ref = r.At(t);
    max_speed = std::max(max_speed, ref.eta_dot.head<3>().norm());
    max_acc = std::max(max_acc, ref.eta_ddot.head<3>().norm());
    max_rate = std::max(max_rate, ref.eta_dot.tail<3>().norm());
    // Continuity: over 10 ms the pose moves at most speed * dt and the rate changes by at most
    // acceleration * dt (no jumps at segment boundaries).
    EXPECT_LE((ref.eta - prev).head<3>().norm(), 0.2 * 0.01 + 1e-12) << t;
    EXPECT_LE((ref.eta_dot - prev_dot).head<3>().norm(), 0.05 * 0.01 + 1e-12) << t;
    prev = ref.eta;
    prev_dot = ref.eta_dot;
  }
  EXPECT_LE(max_speed, 0.2 * (1 + 1e-12));
  EXPECT_LE(max_acc, 0.05 * (1 + 1e-12));
  EXPECT_LE(max_rate, 0.1 * (1 + 1e-12));
  EXPECT_TRUE(test::Near(r.At(1e4).eta, Pose(4, 3, 1, 1.0), 1e-12));
  EXPECT_TRUE(test::Near(r.final_pose(), Pose(4, 3, 1, 1.0), 1e-12));
  ExpectConsistentDerivatives(r, r.end_time_s());
}

TEST(Reference, ShortSegmentsUseATriangularProfile) {
  PathLimits lim;  // 0.1 m/s, 0.02 m/s^2: cruise needs 2 * 0.25 m of ramps, more than 0.1 m
  const ReferenceTrajectory r =
      ReferenceTrajectory::Waypoints(Vec6::Zero(), {{Pose(0.1, 0, 0, 0), 0.0}}, lim);
  // Peak speed sqrt(a d) = sqrt(0.02 * 0.1) at the middle, time 2 sqrt(d / a).
  const double t_end = 2.0 * std::sqrt(0.1 / 0.02);
  EXPECT_NEAR(r.end_time_s(), t_end, 1e-12);
  EXPECT_NEAR(r.At(t_end / 2).eta_dot(0), std::sqrt(0.02 * 0.1), 1e-12);
  EXPECT_NEAR(r.At(t_end / 2).eta(0), 0.05, 1e-12);
  ExpectConsistentDerivatives(r, t_end);
}

TEST(Reference, AnglesTurnTheShortWayRound) {
  const ReferenceTrajectory r =
      ReferenceTrajectory::Waypoints(Pose(0, 0, 0, 3.0), {{Pose(0, 0, 0, -3.0), 0.0}}, PathLimits{});
  // From 3 rad to -3 rad is 2 pi - 6 = 0.283 rad through pi, not 6 rad back through zero.
  EXPECT_NEAR(r.final_pose()(5) - 3.0, 2 * std::numbers::pi - 6.0, 1e-12);
  EXPECT_GT(r.At(r.end_time_s() / 2).eta_dot(5), 0.0);
  EXPECT_NEAR(std::remainder(r.final_pose()(5) + 3.0, 2 * std::numbers::pi), 0.0, 1e-12);
}

TEST(Reference, DecoupledManoeuvreMovesInOnePlaneAtATime) {
  // Fig. 1.3: turn to face the target, horizontal straight line at the start depth, then the
  // depth change at constant heading, then the target's heading.
  const Vec6 start = Pose(1, 1, 0.5, 0.0), target = Pose(3, 3, 2.0, -0.5);
  const ReferenceTrajectory r = ReferenceTrajectory::DecoupledManoeuvre(start, target, PathLimits{});
  EXPECT_EQ(r.kind(), "decoupled");
  const double line = std::atan2(2.0, 2.0);
  const std::vector<Vec6>& c = r.corners();
  ASSERT_EQ(c.size(), 5u);
  EXPECT_TRUE(test::Near(c[1], Pose(1, 1, 0.5, line), 1e-12));
  EXPECT_TRUE(test::Near(c[2], Pose(3, 3, 0.5, line), 1e-12));
  EXPECT_TRUE(test::Near(c[3], Pose(3, 3, 2.0, line), 1e-12));
  EXPECT_TRUE(test::Near(c[4], target, 1e-12));
  bool horizontal_seen = false, vertical_seen = false;
  for (double t = 0.0; t < r.end_time_s(); t += 0.05) {
    const Reference ref = r.At(t);
    const bool moving_xy = ref.eta_dot.head<2>().norm() > 0.0, moving_z = ref.eta_dot(2) != 0.0;
    EXPECT_FALSE(moving_xy && moving_z) << "t = " << t;  // never both planes at once
    if (moving_xy) {
      horizontal_seen = true;
      EXPECT_NEAR(ref.eta(2), 0.5, 1e-12);   // at the start depth
      EXPECT_NEAR(ref.eta(5), line, 1e-12);  // facing along the line: pure surge
      EXPECT_NEAR(ref.eta_dot(0), ref.eta_dot(1), 1e-12);
    }
    if (moving_z) {
      vertical_seen = true;
      EXPECT_TRUE(test::Near(Eigen::Vector2d(ref.eta.head<2>()), Eigen::Vector2d(3, 3), 1e-12));
      EXPECT_NEAR(ref.eta(5), line, 1e-12);  // constant heading
    }
  }
  EXPECT_TRUE(horizontal_seen && vertical_seen);
}

TEST(Reference, BadLimitsAndPosesAreInputErrors) {
  PathLimits lim;
  lim.speed_m_s = 0.0;
  EXPECT_THROW(ReferenceTrajectory::Waypoints(Vec6::Zero(), {{Pose(1, 0, 0, 0), 0}}, lim), InputError);
  EXPECT_THROW(ReferenceTrajectory::Waypoints(Vec6::Zero(), {}, PathLimits{}), InputError);
  EXPECT_THROW(ReferenceTrajectory::Waypoints(Vec6::Zero(), {{Pose(1, 0, 0, 0), -1}}, PathLimits{}),
               InputError);
  EXPECT_THROW(ReferenceTrajectory::Waypoints(Vec6::Zero(), {{Pose(NAN, 0, 0, 0), 0}}, PathLimits{}),
               InputError);
}

TEST(Reference, ControllersTrackTheDecoupledManoeuvre) {
  // The book's target reached by Fig. 1.3's manoeuvre (1 m deeper as well). Backstepping uses the
  // reference's derivatives (alpha = J^-1(eta_d_dot - K1 z1)) and follows it closely; every
  // controller ends at the target.
  static const Model model = MakeModel(BenchmarkVehicle());
  ClosedLoopScenario sc;
  sc.duration_s = 300.0;
  sc.reference = ReferenceTrajectory::DecoupledManoeuvre(Vec6::Zero(), Pose(2, 2, 1, 0), PathLimits{});
  ASSERT_LT(sc.reference.end_time_s(), 150.0);
  const Allocator alloc(model, AllocationMethod::PseudoInverse);
  for (const std::string name : {"pid-p", "pd-gravity", "backstepping"}) {
    const auto c = MakeController(name, model);
    const ClosedLoopResult r = RunClosedLoop(model, *c, alloc, sc);
    const ClosedLoopMetrics m = ComputeMetrics(r, sc.control_period_s);
    EXPECT_LT(m.position_error_final, 0.02) << name;
    EXPECT_LT(m.max_abs_roll, 0.1) << name;
    // PD with gravity compensation cancels the restoring moment (g(eta) in the law), which leaves
    // pitch held by Kp = 1.2 N m/rad alone against the coupling of the depth change: it pitches
    // to 0.126 rad here, where the self-righting controllers stay under 1e-3 rad.
    EXPECT_LT(m.max_abs_pitch, name == "pd-gravity" ? 0.15 : 1e-3) << name;
    if (name == "backstepping") {
      double worst = 0.0;
      for (int k = 0; k < r.samples(); ++k) {
        worst = std::max(worst, (r.reference.col(k).head<3>() - r.states.col(k).head<3>()).norm());
      }
      RecordProperty("backstepping_max_tracking_error_m", std::to_string(worst));
      EXPECT_LT(worst, 0.05) << "largest position tracking error";
    }
  }
}

}  // namespace
}  // namespace rovbench
