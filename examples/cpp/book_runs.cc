// Two of the book's runs through the installed library: the open-loop heave run of Sect. 2.7
// (T3 = T4 = 2 V for 300 s) and the tuned PID-P on the Chapter 4 task (x_d = y_d = 2 m).
#include <cstdio>

#include "rovbench/rovbench.h"

int main() {
  using namespace rovbench;
  const Model model = MakeModel(BenchmarkVehicle());

  Scenario open_loop;  // 300 s, results every 0.1 s, the book's ode45 tolerances
  open_loop.inputs = InputSchedule::Constant((VecX(6) << 0, 0, 2, 2, 0, 0).finished());
  const SimulationResult r = Simulate(model, open_loop);
  const Eigen::Index last = r.samples() - 1;
  std::printf("open loop: t = %.1f s, z = %.4f m, w = %.4f m/s\n", r.t(last), r.states(2, last),
              r.states(8, last));

  const ClosedLoopScenario task = BookTaskScenario();
  const auto controller = MakeController("pid-p", model);
  const Allocator allocator(model, AllocationMethod::PseudoInverse);
  const ClosedLoopResult c = RunClosedLoop(model, *controller, allocator, task);
  const ClosedLoopMetrics m = ComputeMetrics(c, task.control_period_s);
  const Eigen::Index end = c.samples() - 1;
  std::printf("pid-p: x = %.4f m, y = %.4f m, final position error %.2e m, x IAE %.4f m s\n",
              c.states(0, end), c.states(1, end), m.position_error_final, m.dof[0].iae);
  return 0;
}
