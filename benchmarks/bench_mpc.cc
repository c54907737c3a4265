// make bench: one MPC step (docs/performance.md). Registered into the rovbench_bench executable.
#include <benchmark/benchmark.h>

#include "rovbench/control/mpc_controllers.h"

namespace rovbench {
namespace {

const Model& MpcBench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

Reference Target() {
  Reference r;
  r.eta << 2, 2, 0, 0, 0, 0;
  return r;
}

// One centralised MPC step (one QP) at horizon N, Nc = 5 moves of 6 commands, far from the target
// so that the command limits are active and the QP solver runs (the worst case; near the target the
// unconstrained optimum is feasible and a step is one Cholesky solve).
void BM_MpcStep(benchmark::State& st) {
  MpcGains g;
  g.horizon = static_cast<int>(st.range(0));
  MpcController c(MpcBench(), g);
  const Vec12 x = Vec12::Zero();
  double t = 0.0;
  for (auto _ : st) {
    c.Reset();  // keeps the step's work the same: the first, constrained solve
    Vec6 tau = c.Update(t, 0.1, x, Target());
    benchmark::DoNotOptimize(tau);
  }
  st.counters["qp"] = c.stats().solves - c.stats().unconstrained;
}
BENCHMARK(BM_MpcStep)->Arg(10)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

// The same QP with each ALGLIB solver (BLEIC and dense IPM also handle rate limits).
void BM_MpcQpSolver(benchmark::State& st, MpcSolver solver) {
  MpcGains g;
  g.solver = solver;
  MpcController c(MpcBench(), g);
  for (auto _ : st) {
    c.Reset();
    Vec6 tau = c.Update(0.0, 0.1, Vec12::Zero(), Target());
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK_CAPTURE(BM_MpcQpSolver, quickqp, MpcSolver::QuickQp)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MpcQpSolver, bleic, MpcSolver::Bleic)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MpcQpSolver, dense_ipm, MpcSolver::DenseIpm)->Unit(benchmark::kMicrosecond);

// A step near the target (the common case in a run): the unconstrained optimum is feasible.
void BM_MpcStepUnconstrained(benchmark::State& st) {
  MpcController c(MpcBench(), MpcGains{});
  Vec12 x = Vec12::Zero();
  x(0) = 1.98;
  x(1) = 2.01;
  for (auto _ : st) {
    c.Reset();
    Vec6 tau = c.Update(0.0, 0.1, x, Target());
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK(BM_MpcStepUnconstrained)->Unit(benchmark::kMicrosecond);

// One decentralised step: six two-state loops.
void BM_MpcDecentralisedStep(benchmark::State& st) {
  DecentralisedMpcController c(MpcBench(), MpcGains{});
  for (auto _ : st) {
    c.Reset();
    Vec6 tau = c.Update(0.0, 0.1, Vec12::Zero(), Target());
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK(BM_MpcDecentralisedStep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rovbench
