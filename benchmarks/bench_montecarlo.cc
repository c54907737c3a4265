// make bench: speed of the Monte Carlo study (docs/montecarlo.md, docs/batch.md). The target is
// 10,000 samples of the book's 300 s PID-P task at 100 Hz in at most 15 s on the project's 2-core
// machine with 2 threads (issue 16; 60 s before, on the scalar loop); one iteration here runs 128
// samples, and `s_per_10k` extrapolates from them. No BENCHMARK_MAIN here: the file joins
// the rovbench_bench executable, whose main is in bench_core.cc.
#include <benchmark/benchmark.h>

#include "rovbench/study/montecarlo.h"

namespace rovbench {
namespace {

// The default study: the book's task (x_d = y_d = 2 m, 300 s, 100 Hz, RK4 0.01 s), the tuned PID-P,
// +-30 % uniform on the 13 added-mass and damping coefficients; range(0) worker threads, range(1) the
// batch (0 auto, -1 off: the scalar loop).
void BM_MonteCarlo_PidP300s(benchmark::State& st) {
  MonteCarloOptions o;
  o.samples = 128;
  o.threads = static_cast<int>(st.range(0));
  o.batch = st.range(1);
  double samples = 0.0;
  for (auto _ : st) {
    const MonteCarloResult r = RunMonteCarlo(o);
    benchmark::DoNotOptimize(r.samples.data());
    samples += static_cast<double>(o.samples);
  }
  st.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
  st.counters["s_per_10k"] =
      benchmark::Counter(samples / 1e4, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MonteCarlo_PidP300s)
    ->ArgNames({"threads", "batch"})
    ->Args({1, kBatchAuto})
    ->Args({2, kBatchAuto})
    ->Args({2, kBatchOff})
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// What a sample costs besides its closed-loop run: the draw, the plant model, the controller.
void BM_MonteCarlo_SampleSetup(benchmark::State& st) {
  const MonteCarloOptions o;
  const Model nominal = MakeModel(o.vehicle);
  const auto params = ResolveUncertainty(o.uncertainty, o.vehicle, o.scenario);
  std::uint64_t i = 0;
  for (auto _ : st) {
    std::mt19937_64 rng(SampleSeed(o.seed, i++));
    const DrawnSample d = Draw(params, o.vehicle, o.scenario, rng);
    const Model plant = MakeModel(d.vehicle);
    const auto controller = MakeController(o.controllers[0], nominal);
    benchmark::DoNotOptimize(plant.M_inv.data());
    benchmark::DoNotOptimize(controller.get());
  }
}
BENCHMARK(BM_MonteCarlo_SampleSetup)->Unit(benchmark::kMicrosecond);

// The metrics of one 300 s run (30,001 samples), which every sample computes after its run: the
// study's one-pass RunMetrics (arg 1) against ComputeMetrics (arg 0), which it reproduces bit for bit.
// Alone in a loop ComputeMetrics's two 2.9 MB temporaries stay mapped; between closed-loop runs, as in a
// study, they are faulted in afresh each time, and it measured 10-18 ms a sample (docs/montecarlo.md).
void BM_MonteCarlo_Metrics300s(benchmark::State& st) {
  const MonteCarloOptions o;
  const Model m = MakeModel(o.vehicle);
  const auto c = MakeController(o.controllers[0], m);
  const Allocator a(m, o.allocation);
  const ClosedLoopResult r = RunClosedLoop(m, *c, a, o.scenario);
  const bool one_pass = st.range(0) == 1;
  for (auto _ : st) {
    const MetricValues v = one_pass ? RunMetrics(r, o.scenario.control_period_s)
                                    : ExtractMetrics(ComputeMetrics(r, o.scenario.control_period_s));
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(BM_MonteCarlo_Metrics300s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rovbench
