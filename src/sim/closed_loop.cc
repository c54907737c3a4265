#include "rovbench/sim/closed_loop.h"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "controller_step.h"
#include "rovbench/common/errors.h"
#include "rovbench/common/random.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"

namespace rovbench {

const char* ObservationName(Observation o) {
  switch (o) {
    case Observation::State:
      return "state";
    case Observation::NoisyState:
      return "noisy_state";
    case Observation::SensorsEkf:
      return "sensors+ekf";
  }
  return "?";
}

std::string DescribePlantOptions(const Model& model, const ClosedLoopScenario& s) {
  std::vector<std::string> parts;
  std::vector<std::string> kinds;
  for (const ThrusterModel& m : model.vehicle.thruster_models) {
    if (m.IsIdeal()) continue;
    const std::string k =
        std::string(ThrusterKindName(m.kind)) + (m.kind == ThrusterModel::Kind::Static ? " map" : "");
    if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) kinds.push_back(k);
  }
  for (const std::string& k : kinds) parts.push_back(k + " thrusters");
  for (const ThrusterFault& f : s.faults) {
    parts.push_back(fmt::format(
        "T{} {}{} at {:g} s", f.thruster + 1, FaultKindName(f.kind),
        f.kind == ThrusterFault::Kind::Degraded ? fmt::format(" to {:g}", f.factor) : "", f.at_s));
  }
  if (s.fault_aware)
    parts.push_back(fmt::format("fault-aware allocation, {:g} s detection", s.detection_delay_s));
  const CurrentVariation& cv = s.environment.current_variation;
  if (cv.gauss_markov) parts.push_back(fmt::format("Gauss-Markov current (seed {})", cv.seed));
  if (!cv.profile_depth_m.empty()) parts.push_back("current depth profile");
  if (s.environment.tether) {
    parts.push_back(
        fmt::format("tether {:g} m, {} nodes", s.environment.tether->length_m, s.environment.tether->nodes));
  }
  // Noise on the state is the book-era option and stays out of the line (reports unchanged).
  if (s.observation == Observation::SensorsEkf) parts.push_back("observation sensors+ekf");
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i == 0 ? "" : "; ") + parts[i];
  return out;
}

void ValidateClosedLoopScenario(const ClosedLoopScenario& s, const std::string& source) {
  const std::string at = source.empty() ? "" : source + ": ";
  auto positive = [&](double v, const char* key) {
    if (!std::isfinite(v) || v <= 0.0)
      throw InputError(fmt::format("{}{}: must be a positive finite number, got {}", at, key, v));
  };
  positive(s.duration_s, "duration_s");
  positive(s.control_period_s, "control_period_s");
  if (s.plant_substeps < 1 || s.plant_substeps > kMaxPlantSubsteps) {
    throw InputError(fmt::format("{}plant_substeps: must be an integer in [1, {}], got {}", at,
                                 kMaxPlantSubsteps, s.plant_substeps));
  }
  ValidateSolverOptions(s.plant_solver, at + "plant_solver", false);
  if (!s.initial_state.allFinite()) throw InputError(at + "initial_state: contains a non-finite number");
  if (!s.reference.IsFinite()) throw InputError(at + "reference: contains a non-finite number");
  if (!s.noise_std.allFinite() || (s.noise_std.array() < 0.0).any()) {
    throw InputError(at + "noise_std: must be finite and non-negative");
  }
  ValidateEnvironment(s.environment, source.empty() ? "scenario" : source);
  CheckTetherReach(s.environment, s.initial_state, source.empty() ? "scenario" : source);
  if (s.observation == Observation::SensorsEkf) {
    ValidateNavigationSensors(s.sensors, s.control_period_s, at + "observation.sensors");
    ValidateNavigationFilterOptions(s.filter, at + "observation.filter");
    if (s.initial_estimate && !s.initial_estimate->allFinite())
      throw InputError(at + "observation.initial_estimate: contains a non-finite number");
  }
  if (!s.fault_priorities.allFinite() || (s.fault_priorities.array() <= 0.0).any())
    throw InputError(at + "allocation.priorities: must be 6 positive finite numbers [X Y Z K M N]");
  if (!std::isfinite(s.detection_delay_s) || s.detection_delay_s < 0.0) {
    throw InputError(fmt::format("{}allocation.detection_delay_s: must be finite and >= 0, got {} [s]", at,
                                 s.detection_delay_s));
  }
}

ClosedLoopResult RunClosedLoop(const Model& model, Controller& controller, const Allocator& allocator,
                               const ClosedLoopScenario& sc) {
  ClosedLoopResult r;
  RunClosedLoop(model, controller, allocator, sc, &r);
  return r;
}

void RunClosedLoop(const Model& model, Controller& controller, const Allocator& allocator,
                   const ClosedLoopScenario& sc, ClosedLoopResult* out) {
  ValidateClosedLoopScenario(sc);
  ValidateFaults(sc.faults, model.vehicle.thruster_count(), "scenario");
  const auto wall0 = std::chrono::steady_clock::now();
  const double Ts = sc.control_period_s;
  const auto N = static_cast<Eigen::Index>(std::floor(sc.duration_s / Ts * (1.0 + 1e-12))) + 1;
  const int n = model.vehicle.thruster_count();
  ClosedLoopResult& r = *out;
  r.saturated_samples = 0;
  // No-ops when `out` is reused for the same task: a fresh 300 s log is 8.9 MB, and first-touch
  // page faults on it cost more than the whole simulation (BM_ClosedLoop300s_PidP_FreshResult).
  r.t.resize(N);
  r.states.resize(12, N);
  r.commands.resize(n, N);
  r.reference.resize(6, N);
  r.tau_demand.resize(6, N);
  r.tau_unmet.resize(6, N);

  NormalGenerator normal(sc.noise_seed);
  const bool ekf = sc.observation == Observation::SensorsEkf;
  const bool noisy = !ekf && !sc.noise_std.isZero(0.0);
  std::optional<SensorSampler> sampler;
  std::optional<NavigationFilter> filter;
  Measurements readings;
  if (ekf) {
    sampler.emplace(sc.sensors, Ts, sc.noise_seed, "observation.sensors");
    filter.emplace(model, sc.filter, sc.sensors, "observation.filter");
    filter->Reset(sc.initial_estimate.value_or(sc.initial_state));
  }
  r.estimate.resize(ekf ? 12 : 0, N);
  r.nees.resize(ekf ? N : 0);

  controller.Reset();
  controller.Start(ControllerRunInfo{sc.name, Ts, n});
  // Stop however the run ends: a controller in another process must not outlive its run.
  struct StopGuard {
    Controller& c;
    ~StopGuard() { c.Stop(); }
  } stop_guard{controller};
  Plant plant(model, sc.environment);
  OdeState x = plant.InitialState(sc.initial_state);
  AllocationResult a;
  // Faults in time order (a stable sort keeps the file's order for equal times); `applied` and
  // `known` count those the plant and the allocator have taken so far.
  std::vector<ThrusterFault> faults = sc.faults;
  std::stable_sort(faults.begin(), faults.end(),
                   [](const ThrusterFault& l, const ThrusterFault& r) { return l.at_s < r.at_s; });
  std::size_t applied = 0, known = 0;
  std::optional<Allocator> aware;  // the fault-aware allocator, once a fault is known
  ThrusterHealth health = ThrusterHealth::Healthy(n);
  r.events.clear();
  const bool log_thrust = !model.ideal_thrusters || !faults.empty() || !plant.ideal();
  r.extension_names = plant.ExtensionStateNames();
  r.extension.resize(plant.layout().extension(), N);
  r.thrust.resize(log_thrust ? n : 0, N);
  VecX thrust_now(n);
  // Samples fall on k Ts up to rounding; a fault at exactly a sample time acts there.
  const double grid_eps = 1e-9 * Ts;
  Rk4Integrator<> rk4;
  Dopri5Integrator<> dopri(sc.plant_solver.atol, sc.plant_solver.rtol);
  const bool adaptive = sc.plant_solver.kind == SolverKind::Dopri5;
  // A stiff plant (a tether's axial waves) needs RK4 steps below its stable step: the substeps
  // grow to the fewest that keep h under 0.95 of it (docs/tether.md).
  int substeps = sc.plant_substeps;
  if (std::isfinite(plant.StableStep())) {
    substeps = std::max(substeps, static_cast<int>(std::ceil(Ts / (0.95 * plant.StableStep()))));
  }
  const double h = Ts / substeps;
  double dopri_dt = h;  // each sample restarts DOPRI5 with the step size the last one ended with
  const double eps = 1e-12 * std::max(1.0, sc.duration_s);
  auto check = [&](const OdeState& xs, double ts) { plant.CheckFinite(xs, ts); };

  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) * Ts;
    plant.CheckFinite(x, t);
    const Eigen::Map<const Vec12> xk(x.data());
    Vec12 measured = xk;
    if (noisy) {
      for (int i = 0; i < 12; ++i) measured(i) += sc.noise_std(i) * normal();
    }
    if (ekf) {
      // Sample, update, let the controller read the estimate; the prediction to t_k+1 follows the
      // allocation, with the wrench the allocator expects the thrusters to give.
      sampler->Sample(static_cast<long>(k), xk, &readings);
      filter->Update(readings);
      measured = filter->state();
      r.estimate.col(k) = measured;
      r.nees(k) = filter->Nees(xk);
    }
    while (applied < faults.size() && faults[applied].at_s <= t + grid_eps) {
      const ThrusterFault& f = faults[applied++];
      plant.ApplyFault(f, x);
      r.events.push_back(
          fmt::format("t = {:g} s: thruster {} {}{}", t, f.thruster + 1, FaultKindName(f.kind),
                      f.kind == ThrusterFault::Kind::Degraded ? fmt::format(" to {:g}", f.factor) : ""));
    }
    if (sc.fault_aware && known < applied && faults[known].at_s + sc.detection_delay_s <= t + grid_eps) {
      plant.Thrust(x, &thrust_now);
      while (known < applied && faults[known].at_s + sc.detection_delay_s <= t + grid_eps) {
        const ThrusterFault& f = faults[known++];
        const bool stuck = f.kind == ThrusterFault::Kind::Stuck;
        health.effectiveness(f.thruster) = f.kind == ThrusterFault::Kind::Degraded ? f.factor : 0.0;
        // The allocator of a stuck thruster knows the thrust it is stuck at (from its speed feedback).
        health.fixed_thrust_N(f.thruster) = stuck ? thrust_now(f.thruster) : 0.0;
      }
      aware.emplace(model, allocator.method(), allocator.weights(), health, sc.fault_priorities);
      r.events.push_back(fmt::format("t = {:g} s: the allocator knows {} fault(s); {}", t, known,
                                     aware->capability().Describe()));
    }
    const Reference ref = sc.reference.At(t);
    const Vec6 tau = sim_detail::ControllerStep(model, controller, aware ? *aware : allocator, t,
                                                k == 0 ? 0.0 : Ts, measured, ref, &a);
    if (ekf) filter->Predict(Ts, a.delivered);
    // Zero-order hold: the commands of sample k drive the plant over [t_k, t_k+1).
    plant.HoldCommands(a.command_V);
    if (log_thrust) {
      plant.Thrust(x, &thrust_now);
      r.thrust.col(k) = thrust_now;
    }
    for (int e = 0; e < plant.layout().extension(); ++e)
      r.extension(e, k) = x[static_cast<std::size_t>(12 + e)];
    r.t(k) = t;
    r.states.col(k) = xk;
    r.commands.col(k) = a.command_V;
    r.reference.col(k) = ref.eta;
    r.tau_demand.col(k) = tau;
    r.tau_unmet.col(k) = a.unmet;
    r.saturated_samples += a.saturated ? 1 : 0;
    if (k + 1 == N) break;
    if (adaptive) {
      const double t1 = static_cast<double>(k + 1) * Ts;
      dopri.Initialize(x, t, dopri_dt);
      dopri.StepUntil(plant, t1, eps, check);
      dopri.StateAt(t1, eps, x);
      dopri_dt = std::min(dopri.step_size(), Ts);
    } else {
      rk4.Steps(plant, x, t, h, substeps);
    }
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

}  // namespace rovbench

namespace rovbench::sim_detail {

Vec6 ControllerStep(const Model& model, Controller& controller, const Allocator& allocator, double t,
                    double dt, const Vec12& measured, const Reference& ref, AllocationResult* out) {
  AllocationResult& a = *out;
  if (controller.output() == ControllerOutput::Commands) {
    const int n = model.vehicle.thruster_count();
    const VecX u = controller.UpdateCommands(t, dt, measured, ref);
    if (u.size() != n) {
      throw RunError(
          fmt::format("controller '{}' returned {} thruster commands at t = {:.6g} s; the vehicle has {}",
                      controller.name(), u.size(), t, n));
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(u(i))) {
        throw RunError(
            fmt::format("controller '{}' returned a non-finite command at t = {:.6g} s (thruster {} = {}); "
                        "it was not sent "
                        "to the thrusters",
                        controller.name(), t, i + 1, u(i)));
      }
    }
    // The controller allocates itself: the harness only saturates, and logs the wrench the commands
    // ask for (before saturation) as the demand.
    const Vec6 tau = model.thrust_map * u;
    a.delivered = ThrusterWrench(model, u, &a.command_V);
    a.unmet = tau - a.delivered;
    a.unreachable.setZero();
    a.saturated = (a.command_V.array() >= model.vehicle.command_max_V.array()).any() ||
                  (a.command_V.array() <= model.vehicle.command_min_V.array()).any();
    controller.OnAllocation(a);
    return tau;
  }
  const Vec6 tau = controller.Update(t, dt, measured, ref);
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(tau(i))) {
      throw RunError(
          fmt::format("controller '{}' returned a non-finite wrench at t = {:.6g} s (component {} = {}); "
                      "it was not sent to the thrusters",
                      controller.name(), t, i + 1, tau(i)));
    }
  }
  allocator.Allocate(tau, &a);
  controller.OnAllocation(a);
  return tau;
}

}  // namespace rovbench::sim_detail
