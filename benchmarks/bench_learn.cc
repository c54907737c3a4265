// The learning environment (learn/batch_simulator.h): one Step of N envs, each one 0.01 s RK4 step
// of its vehicle plus the action mapping (pseudo-inverse allocation), the reward, the termination
// checks and the observation. items_per_second is env-steps per second; ns_per_env beside
// BM_BatchRk4Step's ns_per_vehicle (bench_batch.cc) is the environment's overhead over the bare
// batched plant. The instruction set that ran is in the label.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "rovbench/learn/batch_simulator.h"

namespace rovbench {
namespace {

void RunSteps(benchmark::State& st, BatchSimulatorOptions o) {
  const int N = static_cast<int>(st.range(0));
  o.num_envs = N;
  BatchSimulator sim(o);
  const auto n = static_cast<std::size_t>(N);
  std::vector<double> obs(n * static_cast<std::size_t>(sim.observation_dim())), final_obs(obs.size()),
      reward(n);
  std::unique_ptr<bool[]> terminated(new bool[n]), truncated(new bool[n]);
  // Actions as a policy would give them: different per env and per step (a table of 16 rows).
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<std::vector<double>> actions(
      16, std::vector<double>(n * static_cast<std::size_t>(sim.action_dim())));
  for (auto& row : actions)
    for (double& a : row) a = u(rng);
  const StepOutput out{obs.data(), reward.data(), terminated.get(), truncated.get(), final_obs.data()};
  sim.Reset(std::nullopt, obs.data());
  std::size_t k = 0;
  for (auto _ : st) {
    sim.Step(actions[k++ % actions.size()].data(), out);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * N);
  st.counters["ns_per_env"] = benchmark::Counter(static_cast<double>(st.iterations()) * N * 1e-9,
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.SetLabel(BatchPlant::InstructionSet());
}

// The setpoint task (the book's), true-state observations, normalised wrench actions.
void BM_BatchSimulatorStep(benchmark::State& st) { RunSteps(st, BatchSimulatorOptions{}); }
BENCHMARK(BM_BatchSimulatorStep)->Arg(64)->Arg(1024);

// Error observations (a rotation per env) and thruster actions, on the waypoint course.
void BM_BatchSimulatorStepErrorThrusters(benchmark::State& st) {
  BatchSimulatorOptions o;
  o.task = LearningTask::Waypoints;
  o.observation = ObservationKind::Error;
  o.action = ActionKind::Thrusters;
  RunSteps(st, o);
}
BENCHMARK(BM_BatchSimulatorStepErrorThrusters)->Arg(1024);

}  // namespace
}  // namespace rovbench
