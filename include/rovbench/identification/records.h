// A measurement record as the identification methods read it: its runs and its channels.
//
// A record (rovbench/identification/experiments.h: IdentificationData; the file format is
// rovbench/io/identification_data.h, docs/file-formats.md) holds one run or several one after
// another. The data format has no run column (its units have none for a run number), so a run is
// marked by time alone: a time step longer than kRunSplitPeriods sample periods starts a new run.
// ConcatenateRuns, which `rovbench experiment yaw-steady` writes its runs with, and SplitRuns, which
// every method reading a record calls, are the two sides of that one contract.
#pragma once

#include <string>
#include <vector>

#include "rovbench/identification/experiments.h"
#include "rovbench/identification/methods.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/types.h"

namespace rovbench {

// ---------------------------------------------------------------------------------------------
// Runs

/// A time step longer than this many sample periods (the record's median step) starts a new run.
/// 1.5 lies halfway between an ordinary step and a step over one missing sample (2 periods).
inline constexpr double kRunSplitPeriods = 1.5;

/// Within a run the steps equal the sample period to this fraction of it: the simulations that
/// draw the fits (SimulateHeave, SimulateHeading) step at the sample period.
inline constexpr double kRunStepTolerance = 1e-6;

/// The time [s] ConcatenateRuns adds between one run's last sample and the next run's own t = 0.
/// At the book's 100 Hz that is 100 periods, far over kRunSplitPeriods.
inline constexpr double kRunGap_s = 1.0;

/// True when a time step `step_s` [s] in a record of sample period `period_s` [s] starts a new run:
/// step_s > kRunSplitPeriods * period_s. A step of exactly 1.5 periods does not.
bool StartsNewRun(double step_s, double period_s);

/// Samples [begin, end) of a record.
struct RecordRun {
  Eigen::Index begin = 0, end = 0;
  Eigen::Index size() const { return end - begin; }
};

struct RecordRuns {
  double period = 0.0;          ///< the record's sample period [s]: the median time step
  std::vector<RecordRun> runs;  ///< in time order, covering every sample
};

/// Splits `d` into runs where StartsNewRun. InputError naming d.source for fewer than 3 samples, or
/// for a step within a run that differs from the period by more than kRunStepTolerance of it (the
/// message gives its time, the step and the period).
RecordRuns SplitRuns(const IdentificationData& d);

/// The runs in one record, one after another: run i + 1's times are offset so that its first
/// sample comes kRunGap_s after run i's last, so SplitRuns gives the runs back. Channel names and
/// units are the first run's; source = `source`. InputError for no runs, an empty run, runs whose
/// channels, units or thruster counts differ, or a run whose sample period is so long that
/// kRunGap_s would not split it from the previous one.
IdentificationData ConcatenateRuns(const std::vector<IdentificationData>& runs, const std::string& source);

// ---------------------------------------------------------------------------------------------
// Channels

/// An angle channel [rad] made continuous again: an IMU reports psi in (-pi, pi], so every jump of
/// more than pi between two samples is taken as a wrap and undone by a multiple of 2 pi. Correct
/// while the true angle moves less than pi per sample. The first sample is kept as it is.
VecX UnwrapAngle(const VecX& angle);

/// The body force [N] or moment [N m] along degree of freedom `dof` (0..5, u..r) of the recorded
/// commands: tau = T f_T u (Eq. 3.8). The commands are as applied, so saturation is already in them.
/// One entry per sample.
VecX RecordedWrench(const Model& model, const IdentificationData& d, int dof);

/// The time [s] from the first to the last sample of `run` in the sample times `t`; 0 for a run of
/// one sample. InputError for an empty run.
double RunDuration(const VecX& t, const RecordRun& run);

/// True when every command of `run` equals its first sample's, exactly (a step test's commands).
bool HasConstantCommands(const IdentificationData& d, const RecordRun& run);

/// The first sample of the last `window_s` [s] of `run` (t_end its last sample's time): the first
/// with t >= t_end - window_s + 1e-9 |t_end|. The margin leaves out a sample at exactly
/// t_end - window_s whichever way the time column rounded, so that a 2 s window at 100 Hz holds 200
/// samples. A run shorter than the window gives run.begin; an empty run, run.end.
Eigen::Index TailBegin(const VecX& t, const RecordRun& run, double window_s);

/// The mean of channel `channel` over the last `window_s` [s] of the whole record (TailBegin):
/// what a run settled to.
double TailMean(const IdentificationData& d, const std::string& channel, double window_s);

/// The yaw rate r [rad/s] of the heading model driven by the recorded moment N [N m], restarted
/// from the measured r at the first sample of every run (a gap has no moment to integrate over):
/// SimulateHeading over each run at runs.period. r, moment: one entry per sample.
VecX SimulateHeadingRuns(const HeadingModel& model, const VecX& r, const VecX& moment,
                         const RecordRuns& runs);

}  // namespace rovbench
