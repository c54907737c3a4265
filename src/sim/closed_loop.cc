#include "rovbench/sim/closed_loop.h"

#include <fmt/format.h>
#include <chrono>
#include <cmath>

#include "rovbench/common/errors.h"
#include "rovbench/common/random.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"

namespace rovbench {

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
  const bool noisy = !sc.noise_std.isZero(0.0);

  controller.Reset();
  Plant plant(model, sc.environment);
  OdeState x = plant.InitialState(sc.initial_state);
  AllocationResult a;
  Rk4Integrator<> rk4;
  Dopri5Integrator<> dopri(sc.plant_solver.atol, sc.plant_solver.rtol);
  const bool adaptive = sc.plant_solver.kind == SolverKind::Dopri5;
  const double h = Ts / sc.plant_substeps;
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
    const Reference ref = sc.reference.At(t);
    const Vec6 tau = controller.Update(t, k == 0 ? 0.0 : Ts, measured, ref);
    for (int i = 0; i < 6; ++i) {
      if (!std::isfinite(tau(i))) {
        throw RunError(
            fmt::format("controller '{}' returned a non-finite wrench at t = {:.6g} s (component {} = {}); "
                        "it was not sent to the thrusters",
                        controller.name(), t, i + 1, tau(i)));
      }
    }
    allocator.Allocate(tau, &a);
    controller.OnSaturation(a.unmet);
    // Zero-order hold: the commands of sample k drive the plant over [t_k, t_k+1).
    plant.HoldCommands(a.command_V);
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
      rk4.Steps(plant, x, t, h, sc.plant_substeps);
    }
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

}  // namespace rovbench
