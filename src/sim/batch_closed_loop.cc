#include "rovbench/sim/batch_closed_loop.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <typeinfo>

#include "batch_failure.h"
#include "batch_kernel.h"
#include "controller_step.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/controllers.h"
#include "rovbench/sim/batch_plant.h"
#include "rovbench/sim/plant.h"

namespace rovbench {

namespace batch_detail {

extern template void LoopKernel::operator()<xsimd::sse2>(xsimd::sse2, const LoopView*, const SampleIn*) const;
extern template void LoopKernel::operator()<xsimd::avx2>(xsimd::avx2, const LoopView*, const SampleIn*) const;
extern template void LoopKernel::operator()<xsimd::avx512f>(xsimd::avx512f, const LoopView*,
                                                            const SampleIn*) const;

struct PlantAccess {
  static BatchPlant::Data& Of(BatchPlant& p) { return p.d_; }
  static int Isa(const BatchPlant& p) { return p.isa_; }  // batch_plant.cc: 0 SSE2, 1 AVX2, 2 AVX-512
};

}  // namespace batch_detail

namespace {

using batch_detail::LoopView;
using batch_detail::SampleIn;

// Row k of lane b in a packed array of `rows` rows (batch_kernel.h's layout).
std::size_t At(std::size_t rows, std::size_t k, std::size_t b) { return ((b / 8) * rows + k) * 8 + b % 8; }

// The run's sample grid, as RunClosedLoop has it.
struct Grid {
  double Ts = 0.0, h = 0.0, t_end = 0.0;
  long N = 0;
  int substeps = 1;
  Vec6 target = Vec6::Zero();
  explicit Grid(const ClosedLoopScenario& sc) {
    Ts = sc.control_period_s;
    N = static_cast<long>(std::floor(sc.duration_s / Ts * (1.0 + 1e-12))) + 1;
    substeps = sc.plant_substeps;
    h = Ts / substeps;
    t_end = static_cast<double>(N - 1) * Ts;
    target = sc.reference.At(t_end).eta;
  }
  double t(long k) const { return static_cast<double>(k) * Ts; }
};

std::string FailureReason(unsigned char kind, double t, const std::string& controller) {
  if (kind != 3) return sim_detail::LaneFailureText(kind, t);
  return fmt::format(
      "controller '{}' returned a non-finite wrench at t = {:.6g} s; it was not sent to the thrusters",
      controller, t);
}

int LawOf(const Controller& c) {
  if (typeid(c) == typeid(PidPController)) return batch_detail::kLawPidP;
  if (typeid(c) == typeid(PdGravityController)) return batch_detail::kLawPdGravity;
  if (typeid(c) == typeid(BacksteppingController)) return batch_detail::kLawBackstepping;
  return -1;
}

std::vector<Model> Plants(const std::vector<BatchLane>& lanes, const std::vector<int>& idx) {
  std::vector<Model> m;
  m.reserve(idx.size());
  for (int i : idx) m.push_back(*lanes[static_cast<std::size_t>(i)].plant);
  return m;
}

std::vector<Environment> Environments(const std::vector<BatchLane>& lanes, const std::vector<int>& idx) {
  std::vector<Environment> e;
  e.reserve(idx.size());
  for (int i : idx) e.push_back(lanes[static_cast<std::size_t>(i)].environment);
  return e;
}

// The lanes of one vectorised law: controller, allocation and metrics on the lanes (batch_kernel.h).
// The log of sample k's reference and time, shared by every lane, and room for the rest.
void StartLog(const Grid& g, int n, ClosedLoopResult* r) {
  const auto N = static_cast<Eigen::Index>(g.N);
  r->t.resize(N);
  r->states.resize(12, N);
  r->commands.resize(n, N);
  r->reference.resize(6, N);
  r->tau_demand.resize(6, N);
  r->tau_unmet.resize(6, N);
  r->saturated_samples = 0;
}

// A failed lane's log ends at its last sample.
void CutLog(long samples, ClosedLoopResult* r) {
  const auto k = static_cast<Eigen::Index>(samples);
  r->t.conservativeResize(k);
  for (MatX* m : {&r->states, &r->commands, &r->reference, &r->tau_demand, &r->tau_unmet})
    m->conservativeResize(Eigen::NoChange, k);
}

void RunVectorised(const ClosedLoopScenario& sc, const Grid& g, int law, const std::vector<BatchLane>& lanes,
                   const std::vector<int>& idx, bool record, std::vector<BatchLaneResult>* results) {
  BatchPlant plant(Plants(lanes, idx), Environments(lanes, idx));
  BatchPlant::Data& d = batch_detail::PlantAccess::Of(plant);
  const int L = plant.size(), n = plant.thrusters();
  const auto P = static_cast<std::size_t>(d.padded), un = static_cast<std::size_t>(n);
  for (int b = 0; b < L; ++b)
    plant.SetState(b, lanes[static_cast<std::size_t>(idx[static_cast<std::size_t>(b)])].initial_state);
  const std::size_t gain_rows = law == batch_detail::kLawPidP ? 30 : 12;
  std::vector<double> gains(gain_rows * P), dm(36 * P), ddl(36 * P), ddq(36 * P), dg(4 * P), pinv(6 * un * P),
      amap(6 * un * P), alo(un * P), ahi(un * P), pmap(6 * un * P), plo(un * P), phi(un * P), dist(6 * P),
      integral(6 * P, 0.0), hold(P, 0.0), acc(batch_detail::kAccRows * P, 0.0), u_log(record ? un * P : 0),
      tau_log(record ? 6 * P : 0), unmet_log(record ? 6 * P : 0);
  for (std::size_t b = 0; b < P; ++b) {
    const BatchLane& lane =
        lanes[static_cast<std::size_t>(idx[std::min(b, static_cast<std::size_t>(L - 1))])];
    const Controller& c = *lane.controller;
    const Model* design = nullptr;
    auto put6 = [&](std::vector<double>& v, std::size_t rows, std::size_t first, const Vec6& x) {
      for (std::size_t i = 0; i < 6; ++i) v[At(rows, first + i, b)] = x(static_cast<Eigen::Index>(i));
    };
    if (law == batch_detail::kLawPidP) {
      const auto& pid = static_cast<const PidPController&>(c);
      const PidPGains& k = pid.gains();
      design = &pid.model();
      Vec6 bound;
      for (int i = 0; i < 6; ++i) {
        bound(i) =
            k.outer_ki(i) > 0.0 ? k.integral_limit / k.outer_ki(i) : std::numeric_limits<double>::infinity();
      }
      put6(gains, 30, 0, k.outer_kp);
      put6(gains, 30, 6, k.outer_ki);
      put6(gains, 30, 12, k.outer_kd);
      put6(gains, 30, 18, k.inner_kp);
      put6(gains, 30, 24, bound);
    } else if (law == batch_detail::kLawPdGravity) {
      const auto& pd = static_cast<const PdGravityController&>(c);
      design = &pd.model();
      put6(gains, 12, 0, pd.gains().kp);
      put6(gains, 12, 6, pd.gains().kd);
    } else {
      const auto& bs = static_cast<const BacksteppingController&>(c);
      design = &bs.model();
      put6(gains, 12, 0, bs.gains().k1);
      put6(gains, 12, 6, bs.gains().k2);
    }
    const Vehicle& dv = design->vehicle;
    for (std::size_t i = 0; i < 6; ++i) {
      for (std::size_t j = 0; j < 6; ++j) {
        const auto r = static_cast<Eigen::Index>(i), s = static_cast<Eigen::Index>(j);
        dm[At(36, 6 * i + j, b)] = design->M(r, s);
        ddl[At(36, 6 * i + j, b)] = dv.linear_damping(r, s);
        ddq[At(36, 6 * i + j, b)] = dv.quadratic_damping(r, s);
      }
    }
    const double W = dv.weight_N, B = dv.buoyancy_N;
    dg[At(4, 0, b)] = W - B;
    dg[At(4, 1, b)] = dv.r_g_m.x() * W - dv.r_b_m.x() * B;
    dg[At(4, 2, b)] = dv.r_g_m.y() * W - dv.r_b_m.y() * B;
    dg[At(4, 3, b)] = dv.r_g_m.z() * W - dv.r_b_m.z() * B;
    const Allocator& a = *lane.allocator;
    const Model& am = a.model();
    const Model& pm = *lane.plant;
    for (std::size_t j = 0; j < un; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      for (std::size_t i = 0; i < 6; ++i) {
        const auto ii = static_cast<Eigen::Index>(i);
        pinv[At(6 * un, 6 * j + i, b)] = a.inverse()(jj, ii);
        amap[At(6 * un, un * i + j, b)] = am.thrust_map(ii, jj);
        pmap[At(6 * un, un * i + j, b)] = pm.thrust_map(ii, jj);
      }
      alo[At(un, j, b)] = am.vehicle.command_min_V(jj);
      ahi[At(un, j, b)] = am.vehicle.command_max_V(jj);
      plo[At(un, j, b)] = pm.vehicle.command_min_V(jj);
      phi[At(un, j, b)] = pm.vehicle.command_max_V(jj);
    }
    const Disturbance& dis = lane.environment.disturbance;
    put6(dist, 6, 0, dis.kind == Disturbance::Kind::Constant ? dis.constant : Vec6::Zero());
    for (std::size_t i = 0; i < 6; ++i)
      acc[At(batch_detail::kAccRows, batch_detail::kAccLastOutside + i, b)] = -1.0;
  }
  const LoopView lv{
      batch_detail::View{P, d.x.data(), d.tau.data(), d.m_inv.data(), d.m_rb.data(), d.m_a.data(),
                         d.d_l.data(), d.d_q.data(), d.restoring.data(), d.current.data(), d.ok.data(),
                         d.fail_time.data(), d.fail_kind.data(), d.margin_cos, nullptr},
      law,
      n,
      gains.data(),
      dm.data(),
      ddl.data(),
      ddq.data(),
      dg.data(),
      pinv.data(),
      amap.data(),
      alo.data(),
      ahi.data(),
      pmap.data(),
      plo.data(),
      phi.data(),
      dist.data(),
      integral.data(),
      hold.data(),
      acc.data(),
      record ? u_log.data() : nullptr,
      record ? tau_log.data() : nullptr,
      record ? unmet_log.data() : nullptr};
  std::vector<ClosedLoopResult*> logs;
  std::vector<long> logged(static_cast<std::size_t>(L), 0);
  if (record) {
    for (int b = 0; b < L; ++b) {
      ClosedLoopResult* r = &(*results)[static_cast<std::size_t>(idx[static_cast<std::size_t>(b)])].log;
      StartLog(g, n, r);
      logs.push_back(r);
    }
  }
  SampleIn s{};
  for (int i = 0; i < 6; ++i) s.target[i] = g.target(i);
  s.h = g.h;
  s.substeps = g.substeps;
  long ss_count = 0;
  const int isa = batch_detail::PlantAccess::Isa(plant);
  for (long k = 0; k < g.N; ++k) {
    s.k = k;
    s.t = g.t(k);
    s.t_prev = k > 0 ? g.t(k - 1) : 0.0;
    s.ctrl_dt = k == 0 ? 0.0 : g.Ts;
    s.last = k + 1 == g.N;
    s.ss_window = s.t >= 0.9 * g.t_end;
    ss_count += s.ss_window ? 1 : 0;
    const Reference ref = sc.reference.At(s.t);
    for (int i = 0; i < 6; ++i) {
      s.ref[i] = ref.eta(i);
      s.ref[6 + i] = ref.eta_dot(i);
      s.ref[12 + i] = ref.eta_ddot(i);
    }
    if (record) {
      for (int b = 0; b < L; ++b) {
        const auto lane = static_cast<std::size_t>(b);
        if (d.ok[lane] == 0.0) continue;
        ClosedLoopResult& r = *logs[lane];
        const auto c = static_cast<Eigen::Index>(k);
        r.t(c) = s.t;
        r.reference.col(c) = ref.eta;
        for (std::size_t i = 0; i < 12; ++i) r.states(static_cast<Eigen::Index>(i), c) = d.x[At(12, i, lane)];
      }
    }
    switch (isa) {
      case 2:
        batch_detail::LoopKernel{}(xsimd::avx512f{}, &lv, &s);
        break;
      case 1:
        batch_detail::LoopKernel{}(xsimd::avx2{}, &lv, &s);
        break;
      default:
        batch_detail::LoopKernel{}(xsimd::sse2{}, &lv, &s);
        break;
    }
    if (record) {
      for (int b = 0; b < L; ++b) {
        const auto lane = static_cast<std::size_t>(b);
        if (logged[lane] != k) continue;  // stopped before this sample
        // A lane stopped by this sample's wrench logs nothing for it (the scalar loop throws there);
        // one stopped in the step after it has logged the sample.
        if (d.ok[lane] == 0.0 && d.fail_kind[lane] == 3 && d.fail_time[lane] == s.t) continue;
        ClosedLoopResult& r = *logs[lane];
        const auto c = static_cast<Eigen::Index>(k);
        for (std::size_t j = 0; j < un; ++j)
          r.commands(static_cast<Eigen::Index>(j), c) = u_log[At(un, j, lane)];
        for (std::size_t i = 0; i < 6; ++i) {
          r.tau_demand(static_cast<Eigen::Index>(i), c) = tau_log[At(6, i, lane)];
          r.tau_unmet(static_cast<Eigen::Index>(i), c) = unmet_log[At(6, i, lane)];
        }
        logged[lane] = k + 1;
      }
    }
  }
  using batch_detail::AccRow;
  for (int b = 0; b < L; ++b) {
    const auto lane = static_cast<std::size_t>(b);
    BatchLaneResult& r = (*results)[static_cast<std::size_t>(idx[lane])];
    r.vectorised = true;
    r.final_state = plant.State(b);
    if (record) {
      CutLog(logged[lane], &r.log);
      r.log.saturated_samples =
          static_cast<long>(acc[At(batch_detail::kAccRows, batch_detail::kAccSaturated, lane)]);
    }
    if (d.ok[lane] == 0.0) {
      r.reason = FailureReason(d.fail_kind[lane], d.fail_time[lane],
                               lanes[static_cast<std::size_t>(idx[lane])].controller->name());
      continue;
    }
    auto A = [&](int row) { return acc[At(batch_detail::kAccRows, static_cast<std::size_t>(row), lane)]; };
    // MetricStream::Finish on the lane's sums.
    ClosedLoopMetrics& m = r.metrics;
    for (int i = 0; i < 6; ++i) {
      DofMetrics& dm6 = m.dof[static_cast<std::size_t>(i)];
      dm6.iae = A(batch_detail::kAccIae + i);
      dm6.ise = A(batch_detail::kAccIse + i);
      dm6.itae = A(batch_detail::kAccItae + i);
      dm6.error_2norm = std::sqrt(dm6.ise);
      const double step = A(batch_detail::kAccStep + i);
      dm6.steady_state_error = ss_count > 0 ? A(batch_detail::kAccSsSum + i) / static_cast<double>(ss_count)
                                            : A(batch_detail::kAccEPrev + i);
      dm6.has_step = std::abs(step) > 1e-9;
      if (dm6.has_step) {
        dm6.overshoot_pct = 100.0 * A(batch_detail::kAccPast + i) / std::abs(step);
        const double last = A(batch_detail::kAccLastOutside + i);
        dm6.settling_time_s = last < 0.0                             ? 0.0
                              : last == static_cast<double>(g.N - 1) ? std::numeric_limits<double>::infinity()
                                                                     : A(batch_detail::kAccSettle + i);
      }
    }
    m.position_iae = A(batch_detail::kAccPosIae);
    m.position_error_2norm = std::sqrt(A(batch_detail::kAccPosIse));
    const double e0 = A(batch_detail::kAccEPrev), e1 = A(batch_detail::kAccEPrev + 1),
                 e2 = A(batch_detail::kAccEPrev + 2);
    m.position_error_final = std::sqrt(e0 * e0 + e1 * e1 + e2 * e2);
    m.effort_abs = A(batch_detail::kAccEffortAbs);
    m.effort_sq = A(batch_detail::kAccEffortSq);
    r.saturated_samples = static_cast<long>(A(batch_detail::kAccSaturated));
    m.time_saturated_s = static_cast<double>(r.saturated_samples) * g.Ts;
    m.max_abs_roll = A(batch_detail::kAccMaxRoll);
    m.max_abs_pitch = A(batch_detail::kAccMaxPitch);
    r.ok = true;
  }
}

// Any other controller, per lane at each sample, on the batched plant.
void RunPerLane(const ClosedLoopScenario& sc, const Grid& g, const std::vector<BatchLane>& lanes,
                const std::vector<int>& idx, bool record, std::vector<BatchLaneResult>* results) {
  BatchPlant plant(Plants(lanes, idx), Environments(lanes, idx));
  const int L = plant.size(), n = plant.thrusters();
  std::vector<MetricStream> streams;
  std::vector<AllocationResult> alloc(static_cast<std::size_t>(L));
  std::vector<char> alive(static_cast<std::size_t>(L), 1);
  std::vector<long> saturated(static_cast<std::size_t>(L), 0);
  streams.reserve(static_cast<std::size_t>(L));
  auto lane_of = [&](int b) -> const BatchLane& {
    return lanes[static_cast<std::size_t>(idx[static_cast<std::size_t>(b)])];
  };
  auto result_of = [&](int b) -> BatchLaneResult& {
    return (*results)[static_cast<std::size_t>(idx[static_cast<std::size_t>(b)])];
  };
  // Stop however the run ends, as RunClosedLoop's guard does.
  struct StopAll {
    std::vector<Controller*> started;
    ~StopAll() {
      for (Controller* c : started) c->Stop();
    }
  } stop_all;
  for (int b = 0; b < L; ++b) {
    plant.SetState(b, lane_of(b).initial_state);
    streams.emplace_back(g.target, g.t_end);
    Controller& c = *lane_of(b).controller;
    c.Reset();
    c.Start(ControllerRunInfo{sc.name, g.Ts, n});
    stop_all.started.push_back(&c);
    if (record) StartLog(g, n, &result_of(b).log);
  }
  std::vector<long> logged(static_cast<std::size_t>(L), 0);
  for (long k = 0; k < g.N; ++k) {
    const double t = g.t(k);
    const Reference ref = sc.reference.At(t);
    for (int b = 0; b < L; ++b) {
      const auto u = static_cast<std::size_t>(b);
      if (!alive[u]) continue;
      if (plant.failed(b)) {
        result_of(b).reason = plant.failure(b);
        alive[u] = 0;
        continue;
      }
      const Vec12 x = plant.State(b);
      Vec6 tau;
      try {
        tau = sim_detail::ControllerStep(*lane_of(b).plant, *lane_of(b).controller, *lane_of(b).allocator, t,
                                         k == 0 ? 0.0 : g.Ts, x, ref, &alloc[u]);
      } catch (const RunError& e) {
        result_of(b).reason = e.what();
        result_of(b).final_state = x;
        alive[u] = 0;
        plant.HoldCommands(b, VecX::Zero(n));
        continue;
      }
      plant.HoldCommands(b, alloc[u].command_V);
      streams[u].Add(t, x.head<6>(), ref.eta, alloc[u].command_V);
      saturated[u] += alloc[u].saturated ? 1 : 0;
      if (record) {
        ClosedLoopResult& r = result_of(b).log;
        const auto c = static_cast<Eigen::Index>(k);
        r.t(c) = t;
        r.states.col(c) = x;
        r.commands.col(c) = alloc[u].command_V;
        r.reference.col(c) = ref.eta;
        r.tau_demand.col(c) = tau;
        r.tau_unmet.col(c) = alloc[u].unmet;
        r.saturated_samples = saturated[u];
        logged[u] = k + 1;
      }
    }
    if (k + 1 < g.N) plant.Step(t, g.h, g.substeps);
  }
  for (int b = 0; b < L; ++b) {
    const auto u = static_cast<std::size_t>(b);
    BatchLaneResult& r = result_of(b);
    if (record) CutLog(logged[u], &r.log);
    if (!alive[u]) continue;
    r.final_state = plant.State(b);
    if (plant.failed(b)) {
      r.reason = plant.failure(b);
      continue;
    }
    r.ok = true;
    r.saturated_samples = saturated[u];
    r.metrics = streams[u].Finish(saturated[u], g.Ts);
  }
}

}  // namespace

std::string UnbatchableScenario(const ClosedLoopScenario& s) {
  if (!s.faults.empty()) return "thruster faults";
  if (s.observation == Observation::SensorsEkf) return "the sensors and navigation filter";
  if (!s.noise_std.isZero(0.0)) return "measurement noise";
  if (s.plant_solver.kind != SolverKind::Rk4) return "the DOPRI5 plant solver";
  return "";
}

bool VectorisedLaw(const Controller& controller, const Allocator& allocator) {
  return LawOf(controller) >= 0 && allocator.method() != AllocationMethod::Constrained &&
         !allocator.fault_aware() && allocator.capability().rank == 6;
}

std::vector<BatchLaneResult> RunBatchClosedLoop(const ClosedLoopScenario& sc,
                                                const std::vector<BatchLane>& lanes, bool record_logs) {
  ValidateClosedLoopScenario(sc);
  const std::string why = UnbatchableScenario(sc);
  if (!why.empty()) {
    throw InputError(fmt::format(
        "batched closed loop: the scenario has {}, which does not batch; run it with RunClosedLoop", why));
  }
  std::vector<BatchLaneResult> results(lanes.size());
  if (lanes.empty()) return results;
  std::vector<std::vector<int>> by_law(3);
  std::vector<int> per_lane;
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const BatchLane& l = lanes[i];
    if (l.plant == nullptr || l.controller == nullptr || l.allocator == nullptr)
      throw InputError(
          fmt::format("batched closed loop: lane {} lacks its plant, controller or allocator", i));
    if (l.allocator->model().vehicle.thruster_count() != l.plant->vehicle.thruster_count()) {
      throw InputError(
          fmt::format("batched closed loop: lane {}: the allocator has {} thrusters, the plant {}", i,
                      l.allocator->model().vehicle.thruster_count(), l.plant->vehicle.thruster_count()));
    }
    ValidateEnvironment(l.environment, fmt::format("batched closed loop: lane {}", i));
    if (!l.initial_state.allFinite())
      throw InputError(fmt::format("batched closed loop: lane {}: the initial state is not finite", i));
    try {
      // A start at the Euler singularity fails at t = 0, with the scalar loop's message.
      CheckEulerSingularity(*l.plant, 0.0, l.initial_state(4));
    } catch (const RunError& e) {
      results[i].reason = e.what();
      results[i].final_state = l.initial_state;
      continue;
    }
    // A plant with thruster dynamics runs per lane: the vectorised laws hold a wrench, not commands.
    const int law =
        l.plant->ideal_thrusters && VectorisedLaw(*l.controller, *l.allocator) ? LawOf(*l.controller) : -1;
    (law >= 0 ? by_law[static_cast<std::size_t>(law)] : per_lane).push_back(static_cast<int>(i));
  }
  const Grid g(sc);
  for (int law = 0; law < 3; ++law) {
    if (!by_law[static_cast<std::size_t>(law)].empty())
      RunVectorised(sc, g, law, lanes, by_law[static_cast<std::size_t>(law)], record_logs, &results);
  }
  if (!per_lane.empty()) RunPerLane(sc, g, lanes, per_lane, record_logs, &results);
  return results;
}

}  // namespace rovbench
