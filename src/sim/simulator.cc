#include "rovbench/sim/simulator.h"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "rovbench/common/errors.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"

namespace rovbench {

namespace {

struct Segment {
  double start = 0.0;
  double end = 0.0;
  bool constant_wrench = false;  // thrust and disturbance fixed on the segment: held by the plant
};

std::vector<double> SampleTimes(const Scenario& sc) {
  std::vector<double> t;
  const double T = sc.duration_s, h = sc.sample_time_s;
  const auto n = static_cast<long>(std::floor(T / h * (1.0 + 1e-12)));
  t.reserve(static_cast<std::size_t>(n) + 2);
  for (long k = 0; k <= n; ++k) t.push_back(static_cast<double>(k) * h);
  if (T - t.back() > 1e-9 * std::max(1.0, T)) t.push_back(T);
  return t;
}

std::vector<Segment> Segments(const Scenario& sc) {
  std::vector<double> cuts = {0.0, sc.duration_s};
  auto add = [&](const std::vector<double>& ts) {
    for (double t : ts) {
      if (t > 0.0 && t < sc.duration_s) cuts.push_back(t);
    }
  };
  add(sc.inputs.times_s);  // kinks of a Linear schedule are worth a restart too
  const Disturbance& d = sc.environment.disturbance;
  if (d.kind == Disturbance::Kind::Table) add(d.times_s);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  const bool dist_fixed = d.FixedInBody();
  const bool input_fixed =
      sc.inputs.interpolation == InputSchedule::Interpolation::Previous || sc.inputs.times_s.size() == 1;
  std::vector<Segment> segs;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    Segment s;
    s.start = cuts[i];
    s.end = cuts[i + 1];
    s.constant_wrench = dist_fixed && input_fixed;
    segs.push_back(s);
  }
  return segs;
}

class Recorder {
 public:
  Recorder(const Plant& plant, const Scenario& sc, SimulationResult* r, const std::vector<double>& times)
      : plant_(plant),
        model_(plant.model()),
        sc_(sc),
        r_(r),
        cmd_(model_.vehicle.thruster_count()),
        sat_(model_.vehicle.thruster_count()) {
    const auto n = static_cast<Eigen::Index>(times.size());
    r_->t = Eigen::Map<const VecX>(times.data(), n);  // resize() below keeps storage of the same size
    r_->states.resize(12, n);
    r_->commands.resize(model_.vehicle.thruster_count(), n);
    r_->extension.resize(plant.layout().extension(), n);
    r_->extension_names = plant.ExtensionStateNames();
  }
  void Record(Eigen::Index k, const OdeState& x) {
    plant_.CheckFinite(x, r_->t(k));
    r_->states.col(k) = Eigen::Map<const Vec12>(x.data());
    sc_.inputs.At(r_->t(k), &cmd_);
    ThrusterWrench(model_, cmd_, &sat_);
    r_->commands.col(k) = sat_;
    for (Eigen::Index e = 0; e < r_->extension.rows(); ++e)
      r_->extension(e, k) = x[static_cast<std::size_t>(12 + e)];
  }

 private:
  const Plant& plant_;
  const Model& model_;
  const Scenario& sc_;
  SimulationResult* r_;
  VecX cmd_, sat_;
};

}  // namespace

SimulationResult Simulate(const Model& model, const Scenario& sc) {
  SimulationResult r;
  Simulate(model, sc, &r);
  return r;
}

void Simulate(const Model& model, const Scenario& sc, SimulationResult* out) {
  const auto wall0 = std::chrono::steady_clock::now();
  SimulationResult& result = *out;
  result.steps = 0;
  const std::vector<double> times = SampleTimes(sc);
  const std::vector<Segment> segs = Segments(sc);
  Plant plant(model, sc.environment);
  Recorder rec(plant, sc, &result, times);
  // A segment starts where the inputs or the disturbance may jump: the plant holds its commands
  // when nothing varies on it, else follows the schedule inside it.
  auto enter = [&](const Segment& seg) {
    if (seg.constant_wrench) {
      plant.HoldCommands(sc.inputs.At(seg.start));
    } else {
      plant.FollowSchedule(sc.inputs, seg.start, seg.end);
    }
  };
  auto check = [&](const OdeState& xs, double t) { plant.CheckFinite(xs, t); };

  OdeState x = plant.InitialState(sc.initial_state);
  std::size_t next = 0;  // next sample to record
  const double eps = 1e-12 * std::max(1.0, sc.duration_s);

  if (sc.solver.kind == SolverKind::Dopri5) {
    Dopri5Integrator<> dopri(sc.solver.atol, sc.solver.rtol);
    double dt = std::min(0.01, sc.sample_time_s);
    OdeState xs(x.size());
    for (const Segment& seg : segs) {
      enter(seg);
      dopri.Initialize(x, seg.start, std::min(dt, seg.end - seg.start));
      while (next < times.size() && times[next] <= seg.end + eps) {
        result.steps += dopri.StepUntil(plant, times[next], eps, check);
        dopri.StateAt(times[next], eps, xs);
        rec.Record(static_cast<Eigen::Index>(next), xs);
        ++next;
      }
      result.steps += dopri.StepUntil(plant, seg.end, eps, check);
      dopri.StateAt(seg.end, eps, x);
      dt = dopri.step_size();
    }
  } else {
    Rk4Integrator<> rk4;
    double t = 0.0;
    // A stiff plant (a tether) caps the step below its stable step (docs/tether.md).
    const double rk4_step = std::min(sc.solver.rk4_step_s, 0.95 * plant.StableStep());
    auto advance_to = [&](double stop) {
      if (stop - t <= eps) return;
      result.steps += rk4.Advance(plant, x, t, stop, rk4_step);
      t = stop;
      plant.CheckFinite(x, t);
    };
    for (const Segment& seg : segs) {
      enter(seg);
      while (next < times.size() && times[next] <= seg.end + eps) {
        advance_to(times[next]);
        rec.Record(static_cast<Eigen::Index>(next), x);
        ++next;
      }
      advance_to(seg.end);
    }
  }
  result.rhs_evaluations = plant.evaluations();
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

}  // namespace rovbench
