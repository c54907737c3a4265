#include "rovbench/identification/records.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "rovbench/common/errors.h"

namespace rovbench {

bool StartsNewRun(double step_s, double period_s) { return step_s > kRunSplitPeriods * period_s; }

RecordRuns SplitRuns(const IdentificationData& d) {
  const Eigen::Index n = d.samples();
  if (n < 3) throw InputError(fmt::format("{}: {} samples; at least 3 are needed", d.source, n));
  std::vector<double> steps(static_cast<std::size_t>(n - 1));
  for (Eigen::Index k = 1; k < n; ++k) steps[static_cast<std::size_t>(k - 1)] = d.t(k) - d.t(k - 1);
  // The median, not the mean: the gaps between runs must not move the period they are measured by.
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  RecordRuns r;
  r.period = sorted[sorted.size() / 2];
  Eigen::Index begin = 0;
  for (Eigen::Index k = 1; k < n; ++k) {
    const double h = steps[static_cast<std::size_t>(k - 1)];
    if (StartsNewRun(h, r.period)) {
      r.runs.push_back({begin, k});
      begin = k;
    } else if (std::abs(h - r.period) > kRunStepTolerance * r.period) {
      throw InputError(fmt::format(
          "{}: the time step at t = {} s is {} s, the record's sample period {} s: samples must be evenly "
          "spaced (a step over 1.5 periods starts a new run)",
          d.source, d.t(k), h, r.period));
    }
  }
  r.runs.push_back({begin, n});
  return r;
}

IdentificationData ConcatenateRuns(const std::vector<IdentificationData>& runs, const std::string& source) {
  if (runs.empty()) throw InputError(fmt::format("{}: no runs to put in one record", source));
  const IdentificationData& first = runs.front();
  Eigen::Index n = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const IdentificationData& e = runs[i];
    if (e.samples() == 0) throw InputError(fmt::format("{}: run {} has no samples", source, i + 1));
    if (e.channels != first.channels || e.units != first.units ||
        e.thruster_count() != first.thruster_count()) {
      throw InputError(fmt::format(
          "{}: run {} ({}) has other channels, units or thrusters than run 1 ({}): one record has one header",
          source, i + 1, e.source, first.source));
    }
    n += e.samples();
  }
  IdentificationData d;
  d.source = source;
  d.channels = first.channels;
  d.units = first.units;
  d.t.resize(n);
  d.commands.resize(first.thruster_count(), n);
  d.values.resize(first.channel_count(), n);
  Eigen::Index at = 0;
  double offset = 0.0, previous_step = 0.0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const IdentificationData& e = runs[i];
    const Eigen::Index k = e.samples();
    d.t.segment(at, k) = e.t.array() + offset;
    // The joint must read as a gap at the sample period of either run beside it, or SplitRuns
    // would join the two (or, short of 1.5 periods, reject the record as unevenly spaced).
    const double step = k >= 2 ? e.t(1) - e.t(0) : 0.0;
    if (at > 0) {
      const double joint = d.t(at) - d.t(at - 1), period = std::max(previous_step, step);
      if (!StartsNewRun(joint, period)) {
        throw InputError(fmt::format(
            "{}: run {} starts {} s after run {}, not over {} sample periods of {} s: the runs would read "
            "as one",
            source, i + 1, joint, i, kRunSplitPeriods, period));
      }
    }
    d.commands.middleCols(at, k) = e.commands;
    d.values.middleCols(at, k) = e.values;
    offset = d.t(at + k - 1) + kRunGap_s;
    previous_step = step;
    at += k;
  }
  return d;
}

VecX UnwrapAngle(const VecX& a) {
  VecX out = a;
  double shift = 0.0;
  for (Eigen::Index k = 1; k < a.size(); ++k) {
    const double jump = a(k) - a(k - 1);
    if (jump > std::numbers::pi) shift -= 2.0 * std::numbers::pi;
    if (jump < -std::numbers::pi) shift += 2.0 * std::numbers::pi;
    out(k) = a(k) + shift;
  }
  return out;
}

VecX RecordedWrench(const Model& model, const IdentificationData& d, int dof) {
  if (dof < 0 || dof > 5) throw InputError(fmt::format("degree of freedom {} is not 0..5 (u..r)", dof));
  if (d.thruster_count() != model.thrust_map.cols()) {
    throw InputError(fmt::format("{}: {} command columns, but the vehicle has {} thrusters", d.source,
                                 d.thruster_count(), model.thrust_map.cols()));
  }
  return (model.thrust_map.row(dof) * d.commands).transpose();
}

double RunDuration(const VecX& t, const RecordRun& run) {
  if (run.size() <= 0) throw InputError(fmt::format("run [{}, {}) has no samples", run.begin, run.end));
  return t(run.end - 1) - t(run.begin);
}

bool HasConstantCommands(const IdentificationData& d, const RecordRun& run) {
  for (Eigen::Index k = run.begin + 1; k < run.end; ++k) {
    if (d.commands.col(k) != d.commands.col(run.begin)) return false;
  }
  return true;
}

Eigen::Index TailBegin(const VecX& t, const RecordRun& run, double window_s) {
  if (run.size() <= 0) return run.end;
  const double t_end = t(run.end - 1);
  Eigen::Index k = run.begin;
  while (k < run.end && t(k) < t_end - window_s + 1e-9 * std::abs(t_end)) ++k;
  return k;
}

double TailMean(const IdentificationData& d, const std::string& channel, double window_s) {
  const VecX x = d.Channel(channel);
  if (x.size() == 0) throw InputError(fmt::format("{}: no samples", d.source));
  const RecordRun all{0, x.size()};
  const Eigen::Index begin = TailBegin(d.t, all, window_s);
  // Summed in order, as the summaries printed from it always were.
  double sum = 0.0;
  for (Eigen::Index k = begin; k < all.end; ++k) sum += x(k);
  return sum / static_cast<double>(all.end - begin);
}

VecX SimulateHeadingRuns(const HeadingModel& model, const VecX& r, const VecX& moment,
                         const RecordRuns& runs) {
  if (moment.size() != r.size()) {
    throw InputError(
        fmt::format("heading model: {} moments for {} yaw-rate samples", moment.size(), r.size()));
  }
  VecX out(r.size());
  for (const RecordRun& run : runs.runs) {
    if (run.begin < 0 || run.end > r.size() || run.size() <= 0) {
      throw InputError(fmt::format("heading model: run [{}, {}) is not within the {} samples", run.begin,
                                   run.end, r.size()));
    }
    out.segment(run.begin, run.size()) =
        SimulateHeading(model, r(run.begin), moment.segment(run.begin, run.size()), runs.period);
  }
  return out;
}

}  // namespace rovbench
