#include "rovbench/sim/simulator.h"

#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <chrono>
#include <cmath>
#include <functional>

#include "rovbench/model/errors.h"

namespace rovbench {

namespace odeint = boost::numeric::odeint;

// std::array keeps the state on the stack with odeint's default range algebra; the Eigen
// adaptor's resizing machinery is not needed for a fixed 12-state system.
using State = std::array<double, 12>;

void CheckEulerSingularity(const Model& model, double t, double theta) {
  // |theta| < pi/2 - 0.01 settles the common case with one compare; only outside it is the
  // cosine needed (theta may have wrapped past +-pi).
  constexpr double kThetaSafe = 1.5607963267948966;  // pi/2 - 0.01 [rad]
  if (std::abs(theta) >= kThetaSafe && std::abs(std::cos(theta)) < model.euler_margin_cos) {
    throw RunError(
        fmt::format("Euler kinematics singular at t = {:.6g} s: theta = {:.6g} rad ({:.4g} deg) is within "
                    "0.01 rad of +-90 deg",
                    t, theta, theta * 180.0 / 3.14159265358979323846));
  }
}

Vec6 DisturbanceBodyWrench(const Disturbance& d, double t, const Vec6& eta) {
  const Vec6 w = d.At(t);
  if (d.frame == Disturbance::Frame::Body || d.kind == Disturbance::Kind::None) return w;
  const Mat3 Rt = RotationBodyToNed<double>(eta.tail<3>()).transpose();
  Vec6 b;
  b.head<3>() = Rt * w.head<3>();
  b.tail<3>() = Rt * w.tail<3>();
  return b;
}

namespace {

struct Segment {
  double start = 0.0;
  double end = 0.0;
  bool constant_wrench = false;  // thrust and disturbance fixed on the segment
  Vec6 tau = Vec6::Zero();       // the fixed wrench when constant_wrench
};

// The right-hand side seen by odeint: the model plus the inputs of the current segment.
class Rhs {
 public:
  Rhs(const Model& model, const Scenario& sc)
      : model_(model), sc_(sc), cmd_(model.vehicle.thruster_count()) {}

  void SetSegment(const Segment& s) { seg_ = s; }

  void operator()(const State& xs, State& dxs, double t) {
    ++evaluations_;
    const Eigen::Map<const Vec12> x(xs.data());
    CheckEulerSingularity(model_, t, x(4));
    Vec6 tau;
    if (seg_.constant_wrench) {
      tau = seg_.tau;
    } else {
      sc_.inputs.AtInSegment(t, seg_.start, seg_.end, &cmd_);
      tau = ThrusterWrench(model_, cmd_, &sat_) + DisturbanceBodyWrench(sc_.environment.disturbance,
                                                                        std::clamp(t, seg_.start, seg_.end),
                                                                        x.head<6>());
    }
    Eigen::Map<Vec12>(dxs.data()) = StateDerivative<double>(model_, x, tau, sc_.environment.current_ned_m_s);
  }

  long evaluations() const { return evaluations_; }

 private:
  const Model& model_;
  const Scenario& sc_;
  Segment seg_;
  VecX cmd_, sat_;  // reused buffers: no allocation per evaluation
  long evaluations_ = 0;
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

std::vector<Segment> Segments(const Model& model, const Scenario& sc) {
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

  const bool dist_fixed = d.kind == Disturbance::Kind::None ||
                          (d.kind == Disturbance::Kind::Constant && d.frame == Disturbance::Frame::Body);
  const bool input_fixed =
      sc.inputs.interpolation == InputSchedule::Interpolation::Previous || sc.inputs.times_s.size() == 1;
  std::vector<Segment> segs;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    Segment s;
    s.start = cuts[i];
    s.end = cuts[i + 1];
    s.constant_wrench = dist_fixed && input_fixed;
    if (s.constant_wrench) {
      s.tau = ThrusterWrench(model, sc.inputs.At(s.start), nullptr) + d.At(s.start);
    }
    segs.push_back(s);
  }
  return segs;
}

void CheckFinite(const State& x, double t) {
  for (int i = 0; i < 12; ++i) {
    if (!std::isfinite(x[static_cast<std::size_t>(i)])) {
      throw RunError(fmt::format("the state became non-finite at t = {:.6g} s ({} = {})", t, kStateNames[i],
                                 x[static_cast<std::size_t>(i)]));
    }
  }
}

class Recorder {
 public:
  Recorder(const Model& model, const Scenario& sc, SimulationResult* r, const std::vector<double>& times)
      : model_(model),
        sc_(sc),
        r_(r),
        cmd_(model.vehicle.thruster_count()),
        sat_(model.vehicle.thruster_count()) {
    const auto n = static_cast<Eigen::Index>(times.size());
    r_->t = Eigen::Map<const VecX>(times.data(), n);  // resize() below keeps storage of the same size
    r_->states.resize(12, n);
    r_->commands.resize(model.vehicle.thruster_count(), n);
  }
  void Record(Eigen::Index k, const State& x) {
    CheckFinite(x, r_->t(k));
    r_->states.col(k) = Eigen::Map<const Vec12>(x.data());
    sc_.inputs.At(r_->t(k), &cmd_);
    ThrusterWrench(model_, cmd_, &sat_);
    r_->commands.col(k) = sat_;
  }

 private:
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
  const std::vector<Segment> segs = Segments(model, sc);
  Recorder rec(model, sc, &result, times);
  Rhs rhs(model, sc);

  State x;
  Eigen::Map<Vec12>(x.data()) = sc.initial_state;
  std::size_t next = 0;  // next sample to record
  const double eps = 1e-12 * std::max(1.0, sc.duration_s);

  if (sc.solver.kind == SolverKind::Dopri5) {
    auto stepper =
        odeint::make_dense_output(sc.solver.atol, sc.solver.rtol, odeint::runge_kutta_dopri5<State>());
    double dt = std::min(0.01, sc.sample_time_s);
    for (const Segment& seg : segs) {
      rhs.SetSegment(seg);
      stepper.initialize(x, seg.start, std::min(dt, seg.end - seg.start));
      State xs;
      while (next < times.size() && times[next] <= seg.end + eps) {
        const double ts = times[next];
        while (stepper.current_time() < ts - eps) {
          stepper.do_step(std::ref(rhs));
          ++result.steps;
          CheckFinite(stepper.current_state(), stepper.current_time());
        }
        if (std::abs(ts - stepper.current_time()) <= eps) {
          xs = stepper.current_state();
        } else {
          stepper.calc_state(ts, xs);
        }
        rec.Record(static_cast<Eigen::Index>(next), xs);
        ++next;
      }
      while (stepper.current_time() < seg.end - eps) {
        stepper.do_step(std::ref(rhs));
        ++result.steps;
        CheckFinite(stepper.current_state(), stepper.current_time());
      }
      if (std::abs(seg.end - stepper.current_time()) <= eps) {
        x = stepper.current_state();
      } else {
        stepper.calc_state(seg.end, x);
      }
      dt = stepper.current_time_step();
    }
  } else {
    odeint::runge_kutta4<State> stepper;
    const double h = sc.solver.rk4_step_s;
    double t = 0.0;
    auto advance_to = [&](double stop) {
      const double span = stop - t;
      if (span <= eps) return;
      const long n = std::max(1L, static_cast<long>(std::ceil(span / h - 1e-9)));
      const double he = span / static_cast<double>(n);
      for (long i = 0; i < n; ++i) {
        stepper.do_step(std::ref(rhs), x, t, he);
        t = (i + 1 == n) ? stop : t + he;
        ++result.steps;
      }
      CheckFinite(x, t);
    };
    for (const Segment& seg : segs) {
      rhs.SetSegment(seg);
      while (next < times.size() && times[next] <= seg.end + eps) {
        advance_to(times[next]);
        rec.Record(static_cast<Eigen::Index>(next), x);
        ++next;
      }
      advance_to(seg.end);
    }
  }
  result.rhs_evaluations = rhs.evaluations();
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

}  // namespace rovbench
