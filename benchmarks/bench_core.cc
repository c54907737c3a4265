// make bench: speed of the model and the integrators (Google Benchmark). Targets and measured
// figures are in docs/performance.md.
#include <benchmark/benchmark.h>

#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/plant.h"
#include "rovbench/sim/simulator.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

Vec12 MovingState() {
  Vec12 x;
  x << 1, 2, 3, 0.05, -0.03, 0.4, 0.3, 0.1, 0.11, 0.02, -0.01, 0.05;
  return x;
}

void BM_Rhs(benchmark::State& st) {
  const Model& m = Bench();
  Vec12 x = MovingState();
  const Vec6 tau = Vec6::Constant(3.0);
  const Vec3 current = Vec3::Zero();
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    Vec12 d = StateDerivative<double>(m, x, tau, current);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_Rhs);

void BM_RhsWithCurrent(benchmark::State& st) {
  const Model& m = Bench();
  Vec12 x = MovingState();
  const Vec6 tau = Vec6::Constant(3.0);
  const Vec3 current(0.3, -0.2, 0.0);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    Vec12 d = StateDerivative<double>(m, x, tau, current);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_RhsWithCurrent);

// The plant's right-hand side as the integrators call it: the held wrench, the Euler check and the
// dynamics (BM_Rhs plus what the plant adds per evaluation).
void BM_PlantRhs(benchmark::State& st) {
  const Environment env;
  Plant plant(Bench(), env);
  VecX u = VecX::Zero(6);
  u(2) = u(3) = 2.0;
  plant.HoldCommands(u);
  OdeState x = plant.InitialState(MovingState()), dx(x.size());
  for (auto _ : st) {
    benchmark::DoNotOptimize(x.data());
    plant(x, dx, 1.0);
    benchmark::DoNotOptimize(dx.data());
  }
}
BENCHMARK(BM_PlantRhs);

Scenario OpenLoop300(SolverKind k) {
  Scenario sc;
  sc.duration_s = 300.0;
  sc.sample_time_s = 0.1;
  VecX c = VecX::Zero(6);
  c(2) = c(3) = 2.0;  // T3 = T4 = 2 V (Sect. 2.7)
  sc.inputs = InputSchedule::Constant(c);
  sc.solver.kind = k;
  sc.solver.rk4_step_s = 0.01;
  return sc;
}

void BM_Rk4Step(benchmark::State& st) {
  // One 0.01 s RK4 step, through the simulator (4 right-hand sides and the bookkeeping).
  Scenario sc = OpenLoop300(SolverKind::Rk4);
  sc.duration_s = 0.01;
  sc.sample_time_s = 0.01;
  sc.initial_state = MovingState();
  for (auto _ : st) {
    SimulationResult r = Simulate(Bench(), sc);
    benchmark::DoNotOptimize(r.states.data());
  }
}
BENCHMARK(BM_Rk4Step);

// Runs reuse one result buffer, as a Monte Carlo loop does.
void RunOpenLoop(benchmark::State& st, SolverKind k) {
  const Scenario sc = OpenLoop300(k);
  SimulationResult r;
  for (auto _ : st) {
    Simulate(Bench(), sc, &r);
    benchmark::DoNotOptimize(r.states.data());
  }
  st.counters["rhs_evals"] = static_cast<double>(r.rhs_evaluations);
  st.counters["steps"] = static_cast<double>(r.steps);
}

void BM_OpenLoop300s_Dopri5(benchmark::State& st) { RunOpenLoop(st, SolverKind::Dopri5); }
BENCHMARK(BM_OpenLoop300s_Dopri5)->Unit(benchmark::kMillisecond);

// A fresh result per run: the allocation and first touch of 3001 x 18 doubles included.
void BM_OpenLoop300s_Dopri5_FreshResult(benchmark::State& st) {
  const Scenario sc = OpenLoop300(SolverKind::Dopri5);
  for (auto _ : st) {
    SimulationResult r = Simulate(Bench(), sc);
    benchmark::DoNotOptimize(r.states.data());
  }
}
BENCHMARK(BM_OpenLoop300s_Dopri5_FreshResult)->Unit(benchmark::kMillisecond);

void BM_OpenLoop300s_Rk4(benchmark::State& st) { RunOpenLoop(st, SolverKind::Rk4); }
BENCHMARK(BM_OpenLoop300s_Rk4)->Unit(benchmark::kMillisecond);

// One controller update at a moving state (allocation not included).
void BM_ControllerUpdate(benchmark::State& st, const std::string& name) {
  const auto c = MakeController(name, Bench());
  Reference ref;
  ref.eta(0) = ref.eta(1) = 2.0;
  Vec12 x = MovingState();
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    Vec6 tau = c->Update(t, 0.01, x, ref);
    benchmark::DoNotOptimize(tau);
    t += 0.01;
  }
}
BENCHMARK_CAPTURE(BM_ControllerUpdate, pid - p, std::string("pid-p"));
BENCHMARK_CAPTURE(BM_ControllerUpdate, pd - gravity, std::string("pd-gravity"));
BENCHMARK_CAPTURE(BM_ControllerUpdate, backstepping, std::string("backstepping"));
BENCHMARK_CAPTURE(BM_ControllerUpdate, backstepping - book, std::string("backstepping-book"));

void BM_Allocate(benchmark::State& st, AllocationMethod m) {
  const Allocator a(Bench(), m);
  Vec6 tau;
  tau << 200, -150, 120, 10, -20, 30;  // beyond the limits: the constrained solver works
  for (auto _ : st) {
    benchmark::DoNotOptimize(tau);
    AllocationResult r = a.Allocate(tau);
    benchmark::DoNotOptimize(r.command_V.data());
  }
}
BENCHMARK_CAPTURE(BM_Allocate, pseudoinverse, AllocationMethod::PseudoInverse);
BENCHMARK_CAPTURE(BM_Allocate, constrained, AllocationMethod::Constrained);

// The book's task with the tuned PID-P at 100 Hz for 300 s: 30,000 RK4 steps of 0.01 s.
void BM_ClosedLoop300s_PidP(benchmark::State& st) {
  const auto c = MakeController("pid-p", Bench());
  const Allocator a(Bench(), AllocationMethod::PseudoInverse);
  ClosedLoopScenario sc;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  ClosedLoopResult r;  // reused, as a Monte Carlo loop does
  for (auto _ : st) {
    RunClosedLoop(Bench(), *c, a, sc, &r);
    benchmark::DoNotOptimize(r.states.data());
  }
}
BENCHMARK(BM_ClosedLoop300s_PidP)->Unit(benchmark::kMillisecond);

// The same with a fresh 8.9 MB log per run: the cost of first touching it.
void BM_ClosedLoop300s_PidP_FreshResult(benchmark::State& st) {
  const auto c = MakeController("pid-p", Bench());
  const Allocator a(Bench(), AllocationMethod::PseudoInverse);
  ClosedLoopScenario sc;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  for (auto _ : st) {
    ClosedLoopResult r = RunClosedLoop(Bench(), *c, a, sc);
    benchmark::DoNotOptimize(r.states.data());
  }
}
BENCHMARK(BM_ClosedLoop300s_PidP_FreshResult)->Unit(benchmark::kMillisecond);

// The book's task on scenarios/tether.yaml's 30 m umbilical (20 nodes): the tether's axial waves
// make RK4 substep at 0.95 of its stable step (3 substeps per 0.01 s period; docs/tether.md).
void BM_ClosedLoop300s_PidP_Tether(benchmark::State& st) {
  const auto c = MakeController("pid-p", Bench());
  const Allocator a(Bench(), AllocationMethod::PseudoInverse);
  ClosedLoopScenario sc;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  sc.environment.current_ned_m_s = Vec3(0.1414, 0.1414, 0.0);
  TetherParameters t;
  t.length_m = 30.0;
  t.diameter_m = 0.02;
  t.wet_weight_N_m = 0.1;
  t.axial_stiffness_N = 3.0e5;
  t.damping_N_s = 75.0;
  t.anchor_ned_m = Vec3(-15.0, 0.0, -10.0);
  t.attachment_body_m = Vec3(0.0, 0.0, -0.2);
  sc.environment.tether = t;
  ClosedLoopResult r;
  for (auto _ : st) {
    RunClosedLoop(Bench(), *c, a, sc, &r);
    benchmark::DoNotOptimize(r.states.data());
  }
}
BENCHMARK(BM_ClosedLoop300s_PidP_Tether)->Unit(benchmark::kMillisecond);

// The book's task with first-order thrusters (T_c = 0.2 s) on all six: the plant's general path.
void BM_ClosedLoop300s_PidP_FirstOrderThrusters(benchmark::State& st) {
  Vehicle v = BenchmarkVehicle();
  ThrusterModel m;
  m.kind = ThrusterModel::Kind::FirstOrder;
  m.time_constant_s = 0.2;
  v.thruster_models.assign(6, m);
  const Model model = MakeModel(v, "bench");
  const auto c = MakeController("pid-p", model);
  const Allocator a(model, AllocationMethod::PseudoInverse);
  ClosedLoopScenario sc;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  ClosedLoopResult r;
  for (auto _ : st) {
    RunClosedLoop(model, *c, a, sc, &r);
    benchmark::DoNotOptimize(r.states.data());
  }
}
BENCHMARK(BM_ClosedLoop300s_PidP_FirstOrderThrusters)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rovbench

BENCHMARK_MAIN();
