// The dynamics layer on its own: the state derivative of the benchmark ROV at rest with the heave
// thrusters at 2 V (Eq. 1.45 with tau = T F_T u_bar).
#include <cstdio>

#include "rovbench/model/dynamics.h"

int main() {
  using namespace rovbench;
  const Model model = MakeModel(BenchmarkVehicle());
  const Vec6 tau = ThrusterWrench(model, (VecX(6) << 0, 0, 2, 2, 0, 0).finished(), nullptr);
  const Vec12 xdot = StateDerivative<double>(model, Vec12::Zero(), tau, Vec3::Zero());
  std::printf("heave thrust %.3f N, w_dot = %.5f m/s^2\n", tau(2), xdot(8));
  return 0;
}
