#include "rovbench/identification/record_fits.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

void CheckDof(int dof) {
  if (dof < 0 || dof > 5) throw InputError(fmt::format("degree of freedom {} is not 0..5 (u..r)", dof));
}

}  // namespace

bool IsSteadyRateRecord(const IdentificationData& d, const RecordRuns& runs, double window_s) {
  return runs.runs.size() >= 3 && std::all_of(runs.runs.begin(), runs.runs.end(), [&](const RecordRun& run) {
           return run.size() > 0 && HasConstantCommands(d, run) && RunDuration(d.t, run) > window_s;
         });
}

std::vector<SteadyRatePoint> SteadyRatePoints(const IdentificationData& d, const RecordRuns& runs,
                                              const VecX& rate, const VecX& moment, double window_s) {
  if (!std::isfinite(window_s) || window_s <= 0.0) {
    throw InputError(fmt::format("{}: the steady window must be a positive number of seconds, got {}",
                                 d.source, window_s));
  }
  if (rate.size() != d.samples() || moment.size() != d.samples()) {
    throw InputError(fmt::format("{}: {} rates and {} moments for {} samples", d.source, rate.size(),
                                 moment.size(), d.samples()));
  }
  std::vector<SteadyRatePoint> points;
  for (std::size_t i = 0; i < runs.runs.size(); ++i) {
    const RecordRun& run = runs.runs[i];
    if (run.begin < 0 || run.end > d.samples() || run.size() <= 0) {
      throw InputError(fmt::format("{}: run {} [{}, {}) is not within the {} samples", d.source, i + 1,
                                   run.begin, run.end, d.samples()));
    }
    if (!HasConstantCommands(d, run)) {
      throw InputError(fmt::format(
          "{}: run {} (t = {} .. {} s): the commands change within the run; the steady-state fit needs "
          "constant commands",
          d.source, i + 1, d.t(run.begin), d.t(run.end - 1)));
    }
    if (RunDuration(d.t, run) <= window_s) {
      throw InputError(fmt::format("{}: run {} lasts {} s, not longer than the steady window {} s", d.source,
                                   i + 1, RunDuration(d.t, run), window_s));
    }
    SteadyRatePoint p;
    double sum = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    int count = 0;
    for (Eigen::Index k = TailBegin(d.t, run, window_s); k < run.end; ++k) {
      sum += rate(k);
      lo = std::min(lo, rate(k));
      hi = std::max(hi, rate(k));
      ++count;
    }
    p.rate = sum / count;
    p.moment = moment(run.begin);
    p.rate_range = hi - lo;
    points.push_back(p);
  }
  return points;
}

double RestoringStiffness(const Vehicle& vehicle, int dof) {
  CheckDof(dof);
  if (dof != 3 && dof != 4) return 0.0;
  return std::max(0.0, vehicle.r_g_m(2) * vehicle.weight_N - vehicle.r_b_m(2) * vehicle.buoyancy_N);
}

double SteadySpeed(const Vehicle& vehicle, int dof, double force) {
  CheckDof(dof);
  const double a = vehicle.quadratic_damping(dof, dof), b = vehicle.linear_damping(dof, dof);
  const double f = std::abs(force);
  double s = 0.0;
  if (a > 0.0) {
    s = 2.0 * f / (b + std::sqrt(b * b + 4.0 * a * f));  // the positive root, without cancellation
  } else if (b > 0.0) {
    s = f / b;
  } else {
    return std::numeric_limits<double>::infinity();
  }
  return std::copysign(s, force);
}

std::vector<ClampedDamping> ClampNegativeDamping(std::map<int, double>* damping) {
  std::vector<ClampedDamping> clamped;
  for (auto& [dof, value] : *damping) {
    if (!(value < 0.0)) continue;  // a NaN is no damping at all, not a negative one: left for the caller
    clamped.push_back({dof, value});
    value = 0.0;
  }
  return clamped;
}

}  // namespace rovbench
