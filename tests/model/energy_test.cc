// Energy and free oscillations of the full model, integrated with the simulator.
#include <gtest/gtest.h>

#include <cmath>

#include "rovbench/sim/simulator.h"
#include "test_util.h"

namespace rovbench {
namespace {

double TotalEnergy(const Model& m, const Vec12& x) {
  return KineticEnergy(m, x.tail<6>()) + RestoringPotential(m.vehicle, x.head<6>());
}

Scenario FreeRun(const Vec12& x0, double duration, double rtol, double atol) {
  Scenario sc;
  sc.duration_s = duration;
  sc.sample_time_s = 0.05;
  sc.initial_state = x0;
  sc.inputs = InputSchedule::Constant(VecX::Zero(6));
  sc.solver.rtol = rtol;
  sc.solver.atol = atol;
  return sc;
}

Vec12 TumblingStart() {
  Vec12 x0 = Vec12::Zero();
  x0 << 1, -2, 3, 0.3, -0.2, 0.5, 0.8, -0.4, 0.3, 0.6, -0.5, 0.4;
  return x0;
}

TEST(Energy, NeverRisesWithoutInput) {
  const Model m = MakeModel(BenchmarkVehicle());
  const SimulationResult r = Simulate(m, FreeRun(TumblingStart(), 60.0, 1e-9, 1e-12));
  double prev = TotalEnergy(m, r.states.col(0));
  for (int k = 1; k < r.samples(); ++k) {
    const double e = TotalEnergy(m, r.states.col(k));
    // Integration error at rtol 1e-9 is ~1e-9 of the energy (~20 J); allow 1e-7 J.
    EXPECT_LE(e, prev + 1e-7) << "t = " << r.t(k);
    prev = e;
  }
  EXPECT_LT(prev, 0.5 * TotalEnergy(m, r.states.col(0)) + 0.5 * RestoringPotential(m.vehicle, Vec6::Zero()));
}

TEST(Energy, ConservedWithDampingOff) {
  Vehicle v = BenchmarkVehicle();
  v.linear_damping.setZero();
  v.quadratic_damping.setZero();
  const Model m = MakeModel(v);
  const SimulationResult r = Simulate(m, FreeRun(TumblingStart(), 30.0, 1e-10, 1e-12));
  const double e0 = TotalEnergy(m, r.states.col(0));
  double worst = 0.0;
  for (int k = 0; k < r.samples(); ++k)
    worst = std::max(worst, std::abs(TotalEnergy(m, r.states.col(k)) - e0));
  // Local error per step is ~rtol; over ~1e4 steps the drift stays below 1e-6 relative.
  EXPECT_LT(worst / std::abs(e0), 1e-6);
}

struct Oscillation {
  double omega;      // from the mean period between upward zero crossings [rad/s]
  double first_amp;  // largest |phi| in the first 10 s
  double last_amp;   // largest |phi| in the last 10 s
};

Oscillation MeasureRoll(const Model& m, double duration) {
  Vec12 x0 = Vec12::Zero();
  x0(3) = 0.05;  // small pure roll tilt
  Scenario sc = FreeRun(x0, duration, 1e-8, 1e-11);
  sc.sample_time_s = 0.002;  // ~420 samples per period
  const SimulationResult r = Simulate(m, sc);
  std::vector<double> up;
  Oscillation o{0, 0, 0};
  for (int k = 1; k < r.samples(); ++k) {
    const double a = r.states(3, k - 1), b = r.states(3, k);
    if (a < 0 && b >= 0) up.push_back(r.t(k - 1) + (r.t(k) - r.t(k - 1)) * (-a) / (b - a));
    if (r.t(k) < 10) o.first_amp = std::max(o.first_amp, std::abs(b));
    if (r.t(k) > duration - 10) o.last_amp = std::max(o.last_amp, std::abs(b));
  }
  o.omega = 2 * M_PI * static_cast<double>(up.size() - 1) / (up.back() - up.front());
  return o;
}

TEST(Energy, UndampedRollOscillatesAtTheRestoringFrequencyWithConstantAmplitude) {
  const Model m = MakeModel(BenchmarkVehicle());
  const Oscillation o = MeasureRoll(m, 300.0);
  // sqrt(W BG / (I_x + m_A,roll)) = sqrt(735.75 * 0.397 / (2.51 + 2.802)) = 7.4155 rad/s; the
  // 0.05 rad amplitude lowers a pendulum's frequency by A^2/16 = 1.6e-4 relative.
  const double w0 = std::sqrt(735.75 * 0.397 / (2.51 + 2.802));
  EXPECT_NEAR(w0, 7.42, 0.005);
  EXPECT_NEAR(o.omega, w0 * (1 - 0.05 * 0.05 / 16), 1e-3 * w0);
  // No roll damping (docs/model.md, erratum 11): the amplitude after 300 s is the initial one to
  // the integrator's tolerance and the sampling's resolution (|dphi| < 0.5 w0 A dt ~ 1e-3 A).
  EXPECT_NEAR(o.last_amp, 0.05, 2e-4);
  EXPECT_NEAR(o.first_amp, 0.05, 2e-4);
}

TEST(Energy, RollDecaysOnceRollDampingIsAdded) {
  Vehicle v = BenchmarkVehicle();
  v.linear_damping(3, 3) = 1.0;  // K_p = -1 N m s/rad
  const Model m = MakeModel(v);
  const Oscillation o = MeasureRoll(m, 60.0);
  // Decay rate zeta w0 = K_p / (2 (I_x + m_A)) = 0.0941 1/s: after ~55 s, exp(-5.2) = 0.0055.
  EXPECT_LT(o.last_amp, 0.05 * 0.02);
  EXPECT_GT(o.last_amp, 0.05 * 0.001);
}

}  // namespace
}  // namespace rovbench
