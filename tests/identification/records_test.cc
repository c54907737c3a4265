// A record's runs (the gap contract between ConcatenateRuns and SplitRuns) and its channels.
#include "rovbench/identification/records.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "rovbench/common/angles.h"
#include "rovbench/model/vehicle.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::Contains;
using test::ErrorOf;
using test::Near;

constexpr double kPi = std::numbers::pi;

// A record with one channel "r" [rad/s] and `thrusters` command rows, at the times `t`.
IdentificationData Record(const VecX& t, int thrusters = 2, const std::string& source = "rec.csv") {
  IdentificationData d;
  d.source = source;
  d.t = t;
  d.commands = MatX::Zero(thrusters, t.size());
  d.channels = {"r"};
  d.units = {"rad_s"};
  d.values = VecX::LinSpaced(t.size(), 0.0, 1.0).transpose();
  return d;
}

// n samples from t0 at the period h (a power of two, so that the times are exact).
VecX Grid(int n, double h, double t0 = 0.0) { return VecX::LinSpaced(n, t0, t0 + h * (n - 1)); }

TEST(StartsNewRun, OnlyAStepLongerThanOneAndAHalfPeriods) {
  EXPECT_FALSE(StartsNewRun(1.5, 1.0));  // exactly at the threshold: not a gap
  EXPECT_TRUE(StartsNewRun(std::nextafter(1.5, 2.0), 1.0));
  EXPECT_FALSE(StartsNewRun(0.01, 0.01));
  EXPECT_TRUE(StartsNewRun(kRunGap_s, 0.01));  // the experiment's gap at the book's 100 Hz
}

TEST(SplitRuns, AnEvenRecordIsOneRunWithItsPeriod) {
  const RecordRuns r = SplitRuns(Record(Grid(5, 0.25)));
  EXPECT_EQ(r.period, 0.25);
  ASSERT_EQ(r.runs.size(), 1u);
  EXPECT_EQ(r.runs[0].begin, 0);
  EXPECT_EQ(r.runs[0].end, 5);
  EXPECT_EQ(r.runs[0].size(), 5);
}

TEST(SplitRuns, SplitsAtEveryGapAndKeepsTheMedianPeriod) {
  // Three runs: 4, 3 and 5 samples at 0.25 s, separated by gaps of 2 s and 0.5 s (the latter two
  // periods: over the threshold).
  VecX t(12);
  t << 0, 0.25, 0.5, 0.75, 2.75, 3.0, 3.25, 3.75, 4.0, 4.25, 4.5, 4.75;
  const RecordRuns r = SplitRuns(Record(t));
  EXPECT_EQ(r.period, 0.25);
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].begin, 0);
  EXPECT_EQ(r.runs[0].end, 4);
  EXPECT_EQ(r.runs[1].begin, 4);
  EXPECT_EQ(r.runs[1].end, 7);
  EXPECT_EQ(r.runs[2].begin, 7);
  EXPECT_EQ(r.runs[2].end, 12);
}

TEST(SplitRuns, AStepOfExactlyOneAndAHalfPeriodsIsNeitherARunNorEvenSpacing) {
  VecX t(6);
  t << 0, 0.25, 0.5, 0.75, 1.125, 1.375;  // 0.375 s = 1.5 periods
  EXPECT_EQ(ErrorOf([&] { SplitRuns(Record(t)); }),
            "rec.csv: the time step at t = 1.125 s is 0.375 s, the record's sample period 0.25 s: samples "
            "must be evenly spaced (a step over 1.5 periods starts a new run)");
  // Just past the threshold it is a gap.
  t(4) = std::nextafter(1.125, 2.0);  // a step one ulp of t over 1.5 periods
  t(5) = t(4) + 0.25;
  EXPECT_EQ(SplitRuns(Record(t)).runs.size(), 2u);
}

TEST(SplitRuns, StepsWithinTheToleranceAreOneRun) {
  VecX t = Grid(6, 0.25);
  t(3) += 0.25 * 0.5 * kRunStepTolerance;  // one step longer and the next shorter by half the tolerance
  EXPECT_EQ(SplitRuns(Record(t)).runs.size(), 1u);
  t(3) += 0.25 * 2.0 * kRunStepTolerance;
  EXPECT_TRUE(Contains(ErrorOf([&] { SplitRuns(Record(t)); }), "must be evenly spaced"));
}

TEST(SplitRuns, NeedsThreeSamples) {
  EXPECT_EQ(ErrorOf([&] { SplitRuns(Record(Grid(2, 0.25))); }), "rec.csv: 2 samples; at least 3 are needed");
}

TEST(ConcatenateRuns, SplitRunsGivesTheRunsBack) {
  std::vector<IdentificationData> runs = {Record(Grid(50, 0.01), 2, "a"), Record(Grid(1, 0.01), 2, "b"),
                                          Record(Grid(30, 0.01), 2, "c")};
  for (int i = 0; i < 3; ++i) runs[static_cast<std::size_t>(i)].commands.setConstant(i + 1.0);
  const IdentificationData d = ConcatenateRuns(runs, "joined");
  EXPECT_EQ(d.source, "joined");
  ASSERT_EQ(d.samples(), 81);
  EXPECT_EQ(d.channels, runs[0].channels);
  // Each run starts kRunGap_s after the previous one's last sample.
  EXPECT_NEAR(d.t(50), 0.49 + kRunGap_s, 1e-12);
  EXPECT_NEAR(d.t(51), d.t(50) + kRunGap_s, 1e-12);
  const RecordRuns r = SplitRuns(d);
  EXPECT_NEAR(r.period, 0.01, 1e-12);
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[1].size(), 1);
  for (std::size_t i = 0; i < 3; ++i) {
    const RecordRun& run = r.runs[i];
    EXPECT_EQ(run.size(), runs[i].samples());
    EXPECT_TRUE(Near(d.commands.middleCols(run.begin, run.size()), runs[i].commands, 0.0));
    EXPECT_TRUE(Near(d.values.middleCols(run.begin, run.size()), runs[i].values, 0.0));
    EXPECT_TRUE(HasConstantCommands(d, run));
  }
}

TEST(ConcatenateRuns, RefusesRunsThatWouldNotSplitOrDoNotMatch) {
  EXPECT_EQ(ErrorOf([] { ConcatenateRuns({}, "joined"); }), "joined: no runs to put in one record");
  // At a 1 s sample period the 1 s gap is one period: the runs would read as one.
  EXPECT_TRUE(Contains(ErrorOf([] {
                         ConcatenateRuns({Record(Grid(3, 1.0)), Record(Grid(3, 1.0))}, "j");
                       }),
                       "j: run 2 starts 1 s after run 1"));
  IdentificationData other = Record(Grid(3, 0.01));
  other.units = {"rad"};
  EXPECT_TRUE(Contains(ErrorOf([&] {
                         ConcatenateRuns({Record(Grid(3, 0.01)), other}, "j");
                       }),
                       "run 2 (rec.csv) has other channels, units or thrusters than run 1"));
  EXPECT_TRUE(Contains(ErrorOf([&] {
                         ConcatenateRuns({Record(Grid(3, 0.01)), Record(Grid(3, 0.01), 3)}, "j");
                       }),
                       "other channels, units or thrusters"));
  EXPECT_EQ(ErrorOf([&] {
              ConcatenateRuns({Record(Grid(3, 0.01)), Record(VecX())}, "j");
            }),
            "j: run 2 has no samples");
}

TEST(UnwrapAngle, UndoesManyWrapsEitherWay) {
  // A heading turning 0.5 rad per sample through ten turns each way, as an IMU reports it.
  for (const double rate : {0.5, -0.5, 3.0, -3.0}) {
    const int n = static_cast<int>(std::ceil(20.0 * kPi / std::abs(rate))) + 1;
    const VecX truth = VecX::LinSpaced(n, 0.2, 0.2 + rate * (n - 1));
    VecX wrapped(n);
    for (int k = 0; k < n; ++k) wrapped(k) = WrapAngle(truth(k));
    EXPECT_GT((wrapped - truth).cwiseAbs().maxCoeff(), 19.0 * kPi) << rate;
    EXPECT_TRUE(Near(UnwrapAngle(wrapped), truth, 1e-9)) << rate;
  }
}

TEST(UnwrapAngle, KeepsTheFirstSampleAndAContinuousSignal) {
  VecX a(4);
  a << 3.0, -3.0, -2.9, 3.1;  // +0.28 rad across the wrap, then back across it
  VecX expected(4);
  expected << 3.0, -3.0 + 2.0 * kPi, -2.9 + 2.0 * kPi, 3.1;
  EXPECT_TRUE(Near(UnwrapAngle(a), expected, 1e-15));
  VecX start(3);
  start << -3.0, -2.0, -1.0;  // no wrap: unchanged, whatever the first value
  EXPECT_TRUE(Near(UnwrapAngle(start), start, 0.0));
  EXPECT_EQ(UnwrapAngle(VecX()).size(), 0);
  EXPECT_TRUE(Near(UnwrapAngle(VecX::Constant(1, 7.0)), VecX::Constant(1, 7.0), 0.0));
}

TEST(RecordedWrench, IsTheThrustMapRowTimesTheCommands) {
  const Model model = MakeModel(BenchmarkVehicle());
  const int n = BenchmarkVehicle().thruster_count();
  IdentificationData d = Record(Grid(4, 0.25), n);
  d.commands = test::RandomMatrix(n, 4);
  for (int dof = 0; dof < 6; ++dof) {
    EXPECT_TRUE(Near(RecordedWrench(model, d, dof),
                     VecX((model.thrust_map * d.commands).row(dof).transpose()), 1e-12));
  }
  EXPECT_EQ(ErrorOf([&] { RecordedWrench(model, Record(Grid(4, 0.25), n + 1), 5); }),
            fmt::format("rec.csv: {} command columns, but the vehicle has {} thrusters", n + 1, n));
  EXPECT_TRUE(Contains(ErrorOf([&] { RecordedWrench(model, d, 6); }), "degree of freedom 6 is not 0..5"));
}

TEST(HasConstantCommands, ComparesEverySampleWithTheFirst) {
  IdentificationData d = Record(Grid(6, 0.25), 2);
  d.commands.setConstant(1.3);
  EXPECT_TRUE(HasConstantCommands(d, {0, 6}));
  d.commands(1, 4) = std::nextafter(1.3, 2.0);
  EXPECT_FALSE(HasConstantCommands(d, {0, 6}));
  EXPECT_TRUE(HasConstantCommands(d, {0, 4}));  // the change is outside this run
  EXPECT_TRUE(HasConstantCommands(d, {4, 5}));  // one sample is constant
}

TEST(TailBegin, TwoSecondsAtOneHundredHertzAreTwoHundredSamples) {
  const VecX t = Grid(2000, 0.01);  // 0 .. 19.99 s
  const RecordRun all{0, 2000};
  EXPECT_EQ(all.end - TailBegin(t, all, 2.0), 200);
  EXPECT_EQ(all.end - TailBegin(t, all, 1.0), 100);
  EXPECT_EQ(TailBegin(t, all, 100.0), 0);  // longer than the run: all of it
  const RecordRun part{500, 800};          // 5 .. 7.99 s
  EXPECT_EQ(TailBegin(t, part, 1.0), 700);
  EXPECT_EQ(TailBegin(t, RecordRun{3, 3}, 1.0), 3);
  EXPECT_NEAR(RunDuration(t, part), 2.99, 1e-12);
  EXPECT_EQ(RunDuration(t, RecordRun{7, 8}), 0.0);
}

TEST(TailMean, AveragesTheLastWindowOfTheRecord) {
  IdentificationData d = Record(Grid(11, 0.25));  // 0 .. 2.5 s, r = 0, 0.1, ..., 1
  EXPECT_NEAR(TailMean(d, "r", 1.0), (0.7 + 0.8 + 0.9 + 1.0) / 4.0, 1e-15);
  EXPECT_NEAR(TailMean(d, "r", 10.0), 0.5, 1e-15);
  EXPECT_TRUE(Contains(ErrorOf([&] { TailMean(d, "q", 1.0); }), "q"));
}

TEST(SimulateHeadingRuns, RestartsFromTheMeasuredRateAtEveryRun) {
  const HeadingModel m;  // the book's Eq. 3.29
  const int n = 300;
  VecX r = VecX::Zero(n), moment(n);
  moment.head(100).setConstant(10.0);
  moment.segment(100, 120).setConstant(-5.0);
  moment.tail(80).setConstant(2.0);
  r(100) = 0.4;
  r(220) = -0.3;
  RecordRuns runs;
  runs.period = 0.01;
  runs.runs = {{0, 100}, {100, 220}, {220, 300}};
  const VecX out = SimulateHeadingRuns(m, r, moment, runs);
  ASSERT_EQ(out.size(), n);
  for (const RecordRun& run : runs.runs) {
    EXPECT_EQ(out(run.begin), r(run.begin));
    EXPECT_TRUE(Near(VecX(out.segment(run.begin, run.size())),
                     SimulateHeading(m, r(run.begin), moment.segment(run.begin, run.size()), 0.01), 0.0));
  }
  // One run over the whole record carries the rate across the boundaries instead.
  RecordRuns one = runs;
  one.runs = {{0, n}};
  EXPECT_GT(std::abs(SimulateHeadingRuns(m, r, moment, one)(100) - 0.4), 0.1);
  EXPECT_TRUE(Contains(ErrorOf([&] { SimulateHeadingRuns(m, r, VecX::Zero(n - 1), runs); }),
                       "299 moments for 300 yaw-rate samples"));
  one.runs = {{0, n + 1}};
  EXPECT_TRUE(Contains(ErrorOf([&] { SimulateHeadingRuns(m, r, moment, one); }), "is not within the 300"));
}

}  // namespace
}  // namespace rovbench
