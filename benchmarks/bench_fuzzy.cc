// The cost of the fuzzy PD controller (Google Benchmark). No BENCHMARK_MAIN here: the file joins an
// executable that has one (bench_core.cc's). Note for a separate executable: Debian's libfuzzylite.so
// exports the fuzzylite console's `main`, so benchmark_main (or gtest_main) must come before it on the
// link line, or that `main` runs instead.
#include <benchmark/benchmark.h>

#include "rovbench/control/fuzzy.h"

namespace rovbench {
namespace {

const Model& FuzzyBench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// One controller update at a moving state, with every input inside the engines' interiors (several
// rules firing), the default gains and the shipped rule bases: four engines, allocation not included.
void BM_FuzzyUpdate(benchmark::State& st) {
  FuzzyController c(FuzzyGains::Tuned(FuzzyBench()));
  Reference ref;
  ref.eta << 1.1, 2.07, 3.03, 0, 0, 0.45;
  Vec12 x;
  x << 1, 2, 3, 0.05, -0.03, 0.4, 0.03, 0.01, 0.011, 0.02, -0.01, 0.05;
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    Vec6 tau = c.Update(t, 0.01, x, ref);
    benchmark::DoNotOptimize(tau);
    t += 0.01;
  }
}
BENCHMARK(BM_FuzzyUpdate);

// One engine (surge) on its normalised inputs: the fuzzylite part of an update, a quarter of it.
void BM_FuzzyEngine(benchmark::State& st) {
  FuzzyController c(FuzzyGains::Tuned(FuzzyBench()));
  double e = 0.3, r = -0.2;
  for (auto _ : st) {
    benchmark::DoNotOptimize(e);
    benchmark::DoNotOptimize(r);
    double u = c.Surface(0, e, r);
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_FuzzyEngine);

// Building a controller: reading and parsing four rule files (what a Monte Carlo loop that builds one
// controller per run pays; copying a built controller clones the engines instead).
void BM_FuzzyConstruct(benchmark::State& st) {
  const FuzzyGains g = FuzzyGains::Tuned(FuzzyBench());
  for (auto _ : st) {
    FuzzyController c(g);
    benchmark::DoNotOptimize(&c);
  }
}
BENCHMARK(BM_FuzzyConstruct)->Unit(benchmark::kMicrosecond);

void BM_FuzzyCopy(benchmark::State& st) {
  const FuzzyController original(FuzzyGains::Tuned(FuzzyBench()));
  for (auto _ : st) {
    FuzzyController c(original);
    benchmark::DoNotOptimize(&c);
  }
}
BENCHMARK(BM_FuzzyCopy)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rovbench
