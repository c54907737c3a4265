#include "rovbench/sim/closed_loop.h"

#include <fmt/format.h>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <chrono>
#include <cmath>
#include <functional>
#include <random>

#include "rovbench/model/errors.h"
#include "rovbench/sim/simulator.h"

namespace rovbench {

namespace {

using State = std::array<double, 12>;

}  // namespace

void ValidateClosedLoopScenario(const ClosedLoopScenario& s, const std::string& source) {
  const std::string at = source.empty() ? "" : source + ": ";
  auto positive = [&](double v, const char* key) {
    if (!std::isfinite(v) || v <= 0.0)
      throw InputError(fmt::format("{}{}: must be a positive finite number, got {}", at, key, v));
  };
  positive(s.duration_s, "duration_s");
  positive(s.control_period_s, "control_period_s");
  if (s.plant_substeps < 1)
    throw InputError(fmt::format("{}plant_substeps: must be >= 1, got {}", at, s.plant_substeps));
  if (!s.initial_state.allFinite()) throw InputError(at + "initial_state: contains a non-finite number");
  if (!s.reference.IsFinite()) throw InputError(at + "reference: contains a non-finite number");
  if (!s.noise_std.allFinite() || (s.noise_std.array() < 0.0).any()) {
    throw InputError(at + "noise_std: must be finite and non-negative");
  }
  if (!s.environment.current_ned_m_s.allFinite())
    throw InputError(at + "current_ned_m_s: contains a non-finite number");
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

  std::mt19937_64 rng(sc.noise_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const bool noisy = !sc.noise_std.isZero(0.0);

  controller.Reset();
  State x;
  Eigen::Map<Vec12>(x.data()) = sc.initial_state;
  Vec6 tau_thrust = Vec6::Zero();
  const Environment& env = sc.environment;
  const Disturbance& dist = env.disturbance;
  // A disturbance that is fixed in the body frame (or absent) is added once per sample, not in each
  // of the four RK4 stages.
  const bool fixed_disturbance =
      dist.kind == Disturbance::Kind::None ||
      (dist.kind == Disturbance::Kind::Constant && dist.frame == Disturbance::Frame::Body);
  const Vec6 fixed_wrench = fixed_disturbance ? DisturbanceBodyWrench(dist, 0.0, Vec6::Zero()) : Vec6::Zero();
  auto rhs = [&](const State& xs, State& dxs, double t) {
    const Eigen::Map<const Vec12> xv(xs.data());
    CheckEulerSingularity(model, t, xv(4));
    const Vec6 tau =
        fixed_disturbance ? tau_thrust : Vec6(tau_thrust + DisturbanceBodyWrench(dist, t, xv.head<6>()));
    Eigen::Map<Vec12>(dxs.data()) = StateDerivative<double>(model, Vec12(xv), tau, env.current_ned_m_s);
  };
  AllocationResult a;
  boost::numeric::odeint::runge_kutta4<State> rk4;
  const double h = Ts / sc.plant_substeps;

  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const Eigen::Map<const Vec12> xk(x.data());
    for (int i = 0; i < 12; ++i) {
      if (!std::isfinite(xk(i))) {
        throw RunError(fmt::format("the state became non-finite at t = {:.6g} s ({})", t, kStateNames[i]));
      }
    }
    Vec12 measured = xk;
    if (noisy) {
      for (int i = 0; i < 12; ++i) measured(i) += sc.noise_std(i) * normal(rng);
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
    tau_thrust = a.delivered + fixed_wrench;
    r.t(k) = t;
    r.states.col(k) = xk;
    r.commands.col(k) = a.command_V;
    r.reference.col(k) = ref.eta;
    r.tau_demand.col(k) = tau;
    r.tau_unmet.col(k) = a.unmet;
    r.saturated_samples += a.saturated ? 1 : 0;
    if (k + 1 < N) {
      for (int s = 0; s < sc.plant_substeps; ++s) rk4.do_step(std::ref(rhs), x, t + s * h, h);
    }
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

}  // namespace rovbench
