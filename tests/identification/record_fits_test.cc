// The record-level pieces of the identification: the steady points of a yaw-steady record, the
// vehicle's own steady speed and restoring stiffness, and the rule for negative damping.
#include "rovbench/identification/record_fits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_util.h"

namespace rovbench {
namespace {

using test::Contains;
using test::ErrorOf;

// `runs` runs of `samples` samples at 0.01 s, kRunGap_s apart; run i holds command i + 1 on one
// thruster and a rate that settles from 0 to 0.1 (i + 1) rad/s with a time constant of 1 s.
IdentificationData SteadyRecord(int runs, int samples) {
  std::vector<IdentificationData> parts;
  for (int i = 0; i < runs; ++i) {
    IdentificationData d;
    d.source = "part";
    d.t = VecX::LinSpaced(samples, 0.0, 0.01 * (samples - 1));
    d.commands = MatX::Constant(1, samples, i + 1.0);
    d.channels = {"r"};
    d.units = {"rad_s"};
    d.values = (0.1 * (i + 1) * (1.0 - (-d.t.array()).exp())).matrix().transpose();
    parts.push_back(d);
  }
  return ConcatenateRuns(parts, "steady.csv");
}

TEST(IsSteadyRateRecord, NeedsThreeConstantRunsLongerThanTheWindow) {
  const IdentificationData d = SteadyRecord(3, 500);  // 4.99 s each
  const RecordRuns runs = SplitRuns(d);
  EXPECT_TRUE(IsSteadyRateRecord(d, runs, 2.0));
  EXPECT_FALSE(IsSteadyRateRecord(d, runs, 4.99));  // a run exactly as long as the window is not longer
  EXPECT_TRUE(IsSteadyRateRecord(d, runs, 4.98));
  const IdentificationData two = SteadyRecord(2, 500);
  EXPECT_FALSE(IsSteadyRateRecord(two, SplitRuns(two), 2.0));
  IdentificationData changing = d;
  changing.commands(0, 1200) = 7.0;  // inside run 3
  EXPECT_FALSE(IsSteadyRateRecord(changing, runs, 2.0));
}

TEST(SteadyRatePoints, OnePointPerRunFromItsLastWindow) {
  const IdentificationData d = SteadyRecord(3, 1000);  // 9.99 s each
  const RecordRuns runs = SplitRuns(d);
  const VecX rate = d.Channel("r"), moment = 2.0 * d.commands.row(0).transpose();
  const std::vector<SteadyRatePoint> p = SteadyRatePoints(d, runs, rate, moment, 2.0);
  ASSERT_EQ(p.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const SteadyRatePoint& q = p[static_cast<std::size_t>(i)];
    const RecordRun& run = runs.runs[static_cast<std::size_t>(i)];
    // The mean of the 200 samples from t = 8 s to 9.99 s, and their spread.
    const VecX tail = rate.segment(run.end - 200, 200);
    EXPECT_NEAR(q.rate, tail.mean(), 1e-15);
    EXPECT_NEAR(q.rate_range, tail.maxCoeff() - tail.minCoeff(), 1e-15);
    EXPECT_NEAR(q.rate, 0.1 * (i + 1), 0.1 * (i + 1) * 4e-4);
    EXPECT_EQ(q.moment, 2.0 * (i + 1));
  }
}

TEST(SteadyRatePoints, NamesTheRunThatIsNotSteady) {
  IdentificationData d = SteadyRecord(3, 300);  // 2.99 s each, from t = 0, 3.99, 7.98
  const RecordRuns runs = SplitRuns(d);
  const VecX rate = d.Channel("r"), moment = d.commands.row(0).transpose();
  EXPECT_EQ(ErrorOf([&] { SteadyRatePoints(d, runs, rate, moment, 2.99); }),
            "steady.csv: run 1 lasts 2.99 s, not longer than the steady window 2.99 s");
  d.commands(0, 450) = 0.0;
  const std::string changing = ErrorOf([&] { SteadyRatePoints(d, runs, rate, moment, 2.0); });
  EXPECT_TRUE(Contains(changing, "steady.csv: run 2 (t = 3.99 .. "));
  EXPECT_TRUE(Contains(changing, "the commands change within the run"));
  EXPECT_TRUE(Contains(ErrorOf([&] { SteadyRatePoints(d, runs, rate, moment, 0.0); }),
                       "the steady window must be a positive number of seconds, got 0"));
  EXPECT_TRUE(Contains(ErrorOf([&] { SteadyRatePoints(d, runs, rate.head(10), moment, 1.0); }),
                       "10 rates and 900 moments for 900 samples"));
}

TEST(RestoringStiffness, IsTheHydrostaticMomentForRollAndPitchOnly) {
  const Vehicle v = BenchmarkVehicle();
  const double k = v.r_g_m(2) * v.weight_N - v.r_b_m(2) * v.buoyancy_N;
  EXPECT_NEAR(k, 292.093, 1e-3);  // z_B B of the benchmark (docs/identification.md)
  EXPECT_EQ(RestoringStiffness(v, 3), k);
  EXPECT_EQ(RestoringStiffness(v, 4), k);
  for (int dof : {0, 1, 2, 5}) EXPECT_EQ(RestoringStiffness(v, dof), 0.0) << dof;
  // Buoyancy below gravity overturns the vehicle: no spring to fit against.
  Vehicle upside_down = v;
  upside_down.r_g_m(2) = 0.0;
  upside_down.r_b_m(2) = 0.1;
  EXPECT_EQ(RestoringStiffness(upside_down, 3), 0.0);
  EXPECT_TRUE(Contains(ErrorOf([&] { RestoringStiffness(v, -1); }), "degree of freedom -1 is not 0..5"));
}

TEST(SteadySpeed, BalancesTheDiagonalDampingWithTheSignOfTheForce) {
  Vehicle v = BenchmarkVehicle();
  v.linear_damping(2, 2) = 4.0;
  v.quadratic_damping(2, 2) = 2.0;
  const double s = SteadySpeed(v, 2, 16.0);  // 2 s^2 + 4 s = 16: s = 2
  EXPECT_NEAR(s, 2.0, 1e-15);
  EXPECT_NEAR(SteadySpeed(v, 2, -16.0), -2.0, 1e-15);
  EXPECT_EQ(SteadySpeed(v, 2, 0.0), 0.0);
  // The same root as the heading model's, for yaw.
  const HeadingModel m{7.0, v.quadratic_damping(5, 5), v.linear_damping(5, 5)};
  EXPECT_NEAR(SteadySpeed(v, 5, 3.5), m.SteadyRate(3.5), 1e-15);
  v.quadratic_damping(0, 0) = 0.0;
  v.linear_damping(0, 0) = 5.0;
  EXPECT_EQ(SteadySpeed(v, 0, -10.0), -2.0);
  v.linear_damping(0, 0) = 0.0;
  EXPECT_EQ(SteadySpeed(v, 0, 10.0), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(Contains(ErrorOf([&] { SteadySpeed(v, 6, 1.0); }), "degree of freedom 6"));
}

TEST(ClampNegativeDamping, ZeroesNegativeEstimatesAndReportsThemInDofOrder) {
  std::map<int, double> d = {{5, -3e-6}, {0, 1.5}, {2, -0.0}, {1, -2.0}, {3, 0.0}};
  const std::vector<ClampedDamping> c = ClampNegativeDamping(&d);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].dof, 1);
  EXPECT_EQ(c[0].estimate, -2.0);
  EXPECT_EQ(c[1].dof, 5);
  EXPECT_EQ(c[1].estimate, -3e-6);
  EXPECT_EQ(d.at(1), 0.0);
  EXPECT_EQ(d.at(5), 0.0);
  EXPECT_EQ(d.at(0), 1.5);
  EXPECT_TRUE(std::signbit(d.at(2)));  // -0 is not below zero: left as it is
  std::map<int, double> nan = {{4, std::numeric_limits<double>::quiet_NaN()}};
  EXPECT_TRUE(ClampNegativeDamping(&nan).empty());
  EXPECT_TRUE(std::isnan(nan.at(4)));
}

}  // namespace
}  // namespace rovbench
