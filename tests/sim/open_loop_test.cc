// The book's open-loop experiments on the benchmark ROV (Sects. 2.7, 3.7 and 4.1).
#include <gtest/gtest.h>

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "rovbench/analysis/book_linear.h"
#include "rovbench/sim/simulator.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// Mean over the last `span` seconds: pitch has no damping (docs/model.md, erratum 11), so a step
// in pitch moment leaves an oscillation about the trim angle rather than a settled value.
double TailMean(const SimulationResult& r, int row, double span) {
  double sum = 0;
  int n = 0;
  for (int k = 0; k < r.samples(); ++k) {
    if (r.t(k) >= r.t(r.samples() - 1) - span) {
      sum += r.states(row, k);
      ++n;
    }
  }
  return sum / n;
}

double QuadraticRoot(double force, double dl, double dq) {
  return (-dl + std::sqrt(dl * dl + 4 * dq * force)) / (2 * dq);
}

Scenario OpenLoop(std::initializer_list<double> volts, double duration) {
  Scenario sc;
  sc.duration_s = duration;
  sc.sample_time_s = 0.1;
  VecX c(6);
  Eigen::Index i = 0;
  for (double v : volts) c(i++) = v;
  sc.inputs = InputSchedule::Constant(c);
  return sc;  // the book's ode45 settings: rtol 1e-3, atol 1e-6
}

TEST(OpenLoop, HeaveT3T4TwoVoltsSettlesAt0p1109MetresPerSecond) {
  const SimulationResult r = Simulate(Bench(), OpenLoop({0, 0, 2, 2, 0, 0}, 300.0));
  const double w = r.states(8, r.samples() - 1);
  // 4 N = 5.682 w + 273.8 w^2 gives w = 0.11093; the tiny pitch (theta ~ -5e-4 rad from the
  // -0.142 N m of T3, T4) changes it by < 1e-6. Tolerance: the solver's rtol 1e-3 on w.
  EXPECT_NEAR(QuadraticRoot(4.0, 5.682, 273.8), 0.1109, 5e-5);
  EXPECT_NEAR(w, QuadraticRoot(4.0, 5.682, 273.8), 1.2e-4);
  EXPECT_NEAR(TailMean(r, 4, 20.0), -0.142 / (0.397 * 735.75), 5e-5);
  // Nothing drives sway or yaw directly; the product of inertia I_yz = 0.01 kg m^2 couples the
  // pitch oscillation into yaw, ~1e-5 of it.
  EXPECT_NEAR(r.states(7, r.samples() - 1), 0.0, 1e-4);
  EXPECT_NEAR(r.states(11, r.samples() - 1), 0.0, 1e-4);
}

TEST(OpenLoop, LinearModelOfEq42SettlesAt0p704MetresPerSecond) {
  const StateSpace ss = BookVelocityModel(Bench(), 0.001, 0.05);
  VecX u = VecX::Zero(6);
  u(2) = u(3) = 2.0;
  // Exact solution from rest: [x; 1] evolves with expm of the augmented matrix [[A, B u], [0, 0]].
  MatX aug = MatX::Zero(7, 7);
  aug.topLeftCorner(6, 6) = ss.A;
  aug.topRightCorner(6, 1) = ss.B * u;
  const MatX phi = (aug * 300.0).exp();
  const double w = phi(2, 6);
  // 4 N / 5.682 = 0.7040 steady; after 300 s (8.5 heave time constants of 35.4 s) w is within
  // 2e-4 of it. The book's "about 0.6 m/s" gap to the nonlinear model follows.
  EXPECT_NEAR(w, 4.0 / 5.682, 5e-4);
  EXPECT_NEAR(4.0 / 5.682, 0.704, 5e-4);
}

TEST(OpenLoop, T1T2FiveVoltsDiveWithAPitchTrim) {
  const SimulationResult r = Simulate(Bench(), OpenLoop({5, 5, 0, 0, 0, 0}, 300.0));
  const Vec12 xf = r.states.rightCols<1>();
  // T1, T2 tilted 45 deg: tau_z = 10 cos(45 deg) = 7.071 N, tau_theta = 10 * 0.3945 cos(45 deg)
  // = 2.79 N m, sway and yaw cancel.
  const double tz = 10 * std::cos(M_PI / 4), tth = 10 * 0.3945 * std::cos(M_PI / 4);
  EXPECT_NEAR(xf(8), QuadraticRoot(tz, 5.682, 273.8), 3e-4);
  // Pitch trim: restoring 0.397 W sin(theta) balances tau_theta (the Munk moment is ~0 at u ~ 0).
  EXPECT_NEAR(std::sin(TailMean(r, 4, 20.0)), tth / (0.397 * 735.75), 2e-4);
  EXPECT_NEAR(xf(7), 0.0, 1e-4);  // I_yz coupling only, as above
  EXPECT_NEAR(xf(11), 0.0, 1e-4);
  EXPECT_GT(xf(2), 30.0);  // it has dived
}

}  // namespace
}  // namespace rovbench
