// The benchmark suite (docs/suite.md): the whole of v1 for one controller, on 2 worker threads as the
// issue's "under 60 s on 2 cores" goal states it, with the PID-P baseline runs a `suite run` makes for
// its report, and without writing files (their cost is in docs/performance.md). The Python and exec
// controllers' costs per step are in the same document.
#include <benchmark/benchmark.h>

#include <string>

#include "rovbench/io/suite_yaml.h"
#include "rovbench/suite/suite.h"

namespace rovbench {
namespace {

void BM_SuiteV1(benchmark::State& st, const std::string& type) {
  const Suite suite = LoadSuite(std::string(ROVBENCH_SOURCE_DIR) + "/suites/rovbench-v1.yaml");
  ControllerSpec spec;
  spec.type = type;
  SuiteRunOptions o;
  o.threads = 2;
  for (auto _ : st) {
    const SuiteResult r = RunSuite(suite, spec, ControllerIdentity{type, "built-in", type, "", {}, ""}, o);
    benchmark::DoNotOptimize(r.scorecard.score);
  }
}
BENCHMARK_CAPTURE(BM_SuiteV1, pid - p, std::string("pid-p"))
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_SuiteV1, mpc, std::string("mpc"))
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_SuiteV1, fuzzy, std::string("fuzzy"))
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace rovbench
