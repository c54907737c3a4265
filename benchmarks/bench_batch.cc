// The batched plant (sim/batch_plant.h): one RK4 step of 0.01 s for B vehicles in lock step, against
// the scalar plant's bare RK4 step (the same four right-hand sides, no simulator bookkeeping) and
// BM_Rk4Step (through the simulator). ns_per_vehicle is the figure to compare; the instruction set
// that ran is in the label.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "rovbench/control/controllers.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/batch_closed_loop.h"
#include "rovbench/sim/batch_plant.h"
#include "rovbench/sim/control_scenario.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"

namespace rovbench {
namespace {

Vec12 Moving() {
  Vec12 x;
  x << 1, 2, 3, 0.05, -0.03, 0.4, 0.3, 0.1, 0.11, 0.02, -0.01, 0.05;
  return x;
}

VecX Heave() {
  VecX u = VecX::Zero(6);
  u(2) = u(3) = 2.0;  // T3 = T4 = 2 V (Sect. 2.7): the vehicles keep moving
  return u;
}

void BM_PlantRk4Step(benchmark::State& st) {
  const Model m = MakeModel(BenchmarkVehicle());
  Environment env;
  env.current_ned_m_s = Vec3(0.1, 0.1, 0);
  Plant plant(m, env);
  plant.HoldCommands(Heave());
  OdeState x = plant.InitialState(Moving());
  Rk4Integrator<> rk4;
  double t = 0;
  for (auto _ : st) {
    rk4.Step(plant, x, t, 0.01);
    t += 0.01;
    benchmark::DoNotOptimize(x.data());
  }
  st.counters["ns_per_vehicle"] = benchmark::Counter(
      static_cast<double>(st.iterations()) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlantRk4Step);

void BM_BatchRk4Step(benchmark::State& st) {
  const int B = static_cast<int>(st.range(0));
  // B drawn vehicles (+-30 % added mass and damping), each in its own current.
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Model> models;
  std::vector<Environment> envs;
  for (int b = 0; b < B; ++b) {
    Vehicle v = BenchmarkVehicle();
    for (int i = 0; i < 6; ++i) {
      v.added_mass(i, i) *= 1 + 0.3 * u(rng);
      v.linear_damping(i, i) *= 1 + 0.3 * u(rng);
      v.quadratic_damping(i, i) *= 1 + 0.3 * u(rng);
    }
    models.push_back(MakeModel(v));
    Environment e;
    e.current_ned_m_s = Vec3(0.2 * u(rng), 0.2 * u(rng), 0);
    envs.push_back(e);
  }
  BatchPlant p(models, envs);
  for (int b = 0; b < B; ++b) {
    p.SetState(b, Moving());
    p.HoldCommands(b, Heave());
  }
  double t = 0;
  for (auto _ : st) {
    p.Step(t, 0.01, 1);
    t += 0.01;
  }
  benchmark::DoNotOptimize(p.State(0));
  st.SetItemsProcessed(st.iterations() * B);
  st.counters["ns_per_vehicle"] =
      benchmark::Counter(static_cast<double>(st.iterations()) * B * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.SetLabel(BatchPlant::InstructionSet());
}
BENCHMARK(BM_BatchRk4Step)->Arg(8)->Arg(64)->Arg(1024);

// The book's 300 s task in closed loop with the tuned PID-P and the pseudo-inverse, B vehicles at
// once (sim/batch_closed_loop.h): controller, allocation, metrics and plant on the lanes. Against
// BM_ClosedLoop300s_PidP (one vehicle, logging every sample) and BM_Rk4Plant300s (bare RK4).
void BM_BatchClosedLoop300s_PidP(benchmark::State& st) {
  const int B = static_cast<int>(st.range(0));
  const Model m = MakeModel(BenchmarkVehicle());
  const Allocator allocator(m, AllocationMethod::PseudoInverse);
  const ClosedLoopScenario sc = BookTaskScenario();
  std::vector<PidPController> controllers(static_cast<std::size_t>(B),
                                          PidPController(m, PidPGains::Tuned(m)));
  std::vector<BatchLane> lanes;
  for (int b = 0; b < B; ++b) {
    Environment env;
    env.current_ned_m_s = Vec3(0.01 * b, 0.0, 0.0);  // lanes that differ
    lanes.push_back({&m, &controllers[static_cast<std::size_t>(b)], &allocator, env, Vec12::Zero()});
  }
  for (auto _ : st) benchmark::DoNotOptimize(RunBatchClosedLoop(sc, lanes));
  st.counters["ms_per_vehicle"] =
      benchmark::Counter(1e-3 * static_cast<double>(B) * static_cast<double>(st.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.SetLabel(BatchPlant::InstructionSet());
}
BENCHMARK(BM_BatchClosedLoop300s_PidP)->Arg(8)->Arg(64)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rovbench
