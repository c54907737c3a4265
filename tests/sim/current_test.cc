// Time- and depth-varying currents (sim/current.h): the rate the model needs against a finite
// difference, the model's response to an accelerating current against the added-mass law, the
// Gauss-Markov process's statistics, limits and seeding, and the reduction to the constant current.
#include "rovbench/sim/current.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"
#include "test_util.h"

namespace rovbench {
namespace {

CurrentVariation Varying() {
  CurrentVariation v;
  v.gauss_markov = true;
  v.speed = {
      .mean = 0.3, .time_constant_s = 60.0, .noise_intensity = 0.01, .min = 0.0, .max = 1.0, .initial = 0.2};
  v.direction = {
      .mean = 0.5, .time_constant_s = 120.0, .noise_intensity = 0.02, .min = -3, .max = 3, .initial = 0.4};
  v.step_s = 1.0;
  v.seed = 42;
  v.profile_depth_m = {0.0, 10.0, 50.0};
  v.profile_factor = {1.0, 0.8, 0.2};
  return v;
}

TEST(CurrentField, RateMatchesAFiniteDifferenceAlongThePath) {
  CurrentField field(Vec3::Zero(), Varying());
  // A path descending at 0.4 m/s through the profile's first segment; inside a knot interval the
  // current is smooth (linear in t, piecewise linear in z), so the central difference with h = 1e-4 s
  // is exact up to rounding: 1e-10 m/s^2 covers it.
  for (double t : {0.3, 3.7, 12.5, 25.2}) {
    const double z_dot = 0.4, h = 1e-4;
    auto z = [&](double s) { return 2.0 + z_dot * s; };
    Vec3 v0, r0, vp, rp, vm, rm;
    field.At(t, z(t), z_dot, &v0, &r0);
    field.At(t + h, z(t + h), z_dot, &vp, &rp);
    field.At(t - h, z(t - h), z_dot, &vm, &rm);
    EXPECT_TRUE(test::Near(r0, Vec3((vp - vm) / (2 * h)), 1e-10)) << "t = " << t;
    EXPECT_EQ(v0(2), 0.0);
  }
}

TEST(CurrentField, ProfileScalesTheConstantCurrentWithDepth) {
  CurrentVariation v;
  v.profile_depth_m = {0.0, 20.0};
  v.profile_factor = {1.0, 0.5};
  CurrentField field(Vec3(0.2, 0.1, 0.0), v);
  Vec3 vel, rate;
  field.At(5.0, 10.0, 2.0, &vel, &rate);
  EXPECT_TRUE(test::Near(vel, Vec3(0.15, 0.075, 0.0), 1e-15));
  // d/dt = f'(z) z_dot v_c0 = (-0.5 / 20) * 2 * v_c0.
  EXPECT_TRUE(test::Near(rate, Vec3(-0.01, -0.005, 0.0), 1e-15));
  field.At(5.0, 30.0, 2.0, &vel, &rate);  // below the table: the last factor holds
  EXPECT_TRUE(test::Near(vel, Vec3(0.1, 0.05, 0.0), 1e-15));
  EXPECT_TRUE(rate.isZero(0.0));
}

TEST(CurrentDynamics, AnAcceleratingCurrentDragsTheVehicleByItsAddedMass) {
  // Moving with the water (nu_r = 0), level, not rotating: no damping and no Coriolis force, so
  // M_RB nu_dot + M_A (nu_dot - nu_c_dot) = 0 gives u_dot = m_A / (m + m_A) a per axis (diagonal
  // M): the added-mass (Froude-Krylov-free) reaction of Fossen 2011 Eq. 10.1. To rounding.
  const Model model = MakeModel(BenchmarkVehicle(), "benchmark");
  const Vec3 vc(0.3, -0.1, 0.0), a(0.02, 0.05, 0.0);
  Vec12 x = Vec12::Zero();
  x.segment<3>(6) = vc;
  // Restoring is zero at phi = theta = 0 with W = B; heave stays 0.
  const Vec12 f = StateDerivative<double>(model, x, Vec6::Zero(), vc, a);
  const Vehicle& v = model.vehicle;
  EXPECT_NEAR(f(6), v.added_mass(0, 0) / (v.mass_kg + v.added_mass(0, 0)) * a(0), 1e-15);
  EXPECT_NEAR(f(7), v.added_mass(1, 1) / (v.mass_kg + v.added_mass(1, 1)) * a(1), 1e-15);
  // The constant current's derivative is unchanged by a zero rate (bit for bit).
  EXPECT_EQ(StateDerivative<double>(model, x, Vec6::Zero(), vc, Vec3::Zero()),
            StateDerivative<double>(model, x, Vec6::Zero(), vc));
}

TEST(CurrentField, GaussMarkovHasItsStationaryStatisticsAndLimits) {
  CurrentVariation v;
  v.gauss_markov = true;
  // Stationary std q sqrt(T / 2) = 0.02 sqrt(5) = 0.0447 m/s about 0.5; limits far away.
  v.speed = {
      .mean = 0.5, .time_constant_s = 10.0, .noise_intensity = 0.02, .min = 0.0, .max = 2.0, .initial = 0.5};
  v.direction = {
      .mean = 0.0, .time_constant_s = 10.0, .noise_intensity = 0.0, .min = -1, .max = 1, .initial = 0.0};
  v.step_s = 1.0;
  CurrentField field(Vec3::Zero(), v);
  const int n = 200000;  // 20000 time constants: ~10000 independent samples, std error of the std ~0.7 %
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double s = field.Speed(k);
    sum += s;
    sum2 += s * s;
  }
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.5, 0.002);                           // ~5 standard errors of the mean (0.0045 / 100)
  EXPECT_NEAR(std, 0.02 * std::sqrt(5.0), 0.0447 * 0.04);  // 4 % (~5 standard errors)
  EXPECT_EQ(field.Direction(1234.5), 0.0);                 // no noise: stays at its mean

  // Limits: a process driven hard against its upper limit never exceeds it.
  v.speed = {
      .mean = 0.95, .time_constant_s = 10.0, .noise_intensity = 0.5, .min = 0.0, .max = 1.0, .initial = 0.95};
  CurrentField limited(Vec3::Zero(), v);
  for (int k = 0; k < 5000; ++k) {
    ASSERT_LE(limited.Speed(0.5 * k), 1.0);
    ASSERT_GE(limited.Speed(0.5 * k), 0.0);
  }
}

TEST(CurrentField, SameSeedSameRealisationWhateverTheQueryOrder) {
  CurrentField a(Vec3::Zero(), Varying()), b(Vec3::Zero(), Varying());
  Vec3 va, ra, vb, rb;
  b.At(100.0, 1.0, 0.0, &vb, &rb);  // b draws its knots up to 100 s first
  for (double t : {0.0, 17.3, 55.5, 99.9}) {
    a.At(t, 1.0, 0.0, &va, &ra);
    b.At(t, 1.0, 0.0, &vb, &rb);
    EXPECT_EQ(va, vb);
    EXPECT_EQ(ra, rb);
  }
  CurrentVariation other = Varying();
  other.seed = 43;
  CurrentField c(Vec3::Zero(), other);
  a.At(50.0, 1.0, 0.0, &va, &ra);
  c.At(50.0, 1.0, 0.0, &vb, &rb);
  EXPECT_NE(va, vb);
}

TEST(CurrentField, ASlowlyVaryingCurrentReducesToTheConstantOne) {
  // The book's task in the 0.2 m/s north-east current, once constant and once as a Gauss-Markov
  // process with T = 1e6 s starting at the same speed and direction and a tiny noise (stationary
  // std 7e-6 m/s, but over 300 s it moves the speed by ~1e-7 m/s): the runs agree to 1e-5 m.
  const Model model = MakeModel(BenchmarkVehicle(), "benchmark");
  ClosedLoopScenario constant = BookTaskScenario();
  constant.duration_s = 100.0;
  constant.environment.current_ned_m_s = Vec3(0.1414, 0.1414, 0.0);
  ClosedLoopScenario slow = constant;
  slow.environment.current_ned_m_s.setZero();
  CurrentVariation& v = slow.environment.current_variation;
  v.gauss_markov = true;
  const double speed = std::hypot(0.1414, 0.1414), dir = std::atan2(0.1414, 0.1414);
  v.speed = {.mean = speed,
             .time_constant_s = 1e6,
             .noise_intensity = 1e-8,
             .min = 0.0,
             .max = 1.0,
             .initial = speed};
  v.direction = {
      .mean = dir, .time_constant_s = 1e6, .noise_intensity = 1e-8, .min = -4, .max = 4, .initial = dir};
  ControllerSpec spec;
  spec.type = "pid-p";
  const auto c1 = MakeController(spec, model);
  const auto c2 = MakeController(spec, model);
  const Allocator alloc(model, AllocationMethod::PseudoInverse);
  const ClosedLoopResult a = RunClosedLoop(model, *c1, alloc, constant);
  const ClosedLoopResult b = RunClosedLoop(model, *c2, alloc, slow);
  EXPECT_TRUE(test::Near(b.states, a.states, 1e-5));
  // And the current did act: against still water the same run differs by centimetres.
  ClosedLoopScenario still = constant;
  still.environment.current_ned_m_s.setZero();
  const auto c3 = MakeController(spec, model);
  const ClosedLoopResult s = RunClosedLoop(model, *c3, alloc, still);
  EXPECT_GT((s.states - a.states).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(CurrentField, ValidationNamesTheKey) {
  auto message = [](const CurrentVariation& v) {
    try {
      ValidateCurrentVariation(v, "s.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CurrentVariation v = Varying();
  v.speed.time_constant_s = -1;
  EXPECT_NE(message(v).find("current.speed.time_constant_s: must be > 0, got -1 [s]"), std::string::npos)
      << message(v);
  v = Varying();
  v.step_s = 0;
  EXPECT_NE(message(v).find("current.step_s: must be > 0"), std::string::npos);
  v = Varying();
  v.profile_depth_m = {0, 0, 1};
  EXPECT_NE(message(v).find("current.profile.depth_m: must be strictly increasing"), std::string::npos);
  v = Varying();
  v.speed.min = -0.1;
  EXPECT_NE(message(v).find("current.speed.min"), std::string::npos);
  v = Varying();
  v.speed.initial = 5;
  EXPECT_NE(message(v).find("current.speed.initial: must lie within"), std::string::npos);
}

}  // namespace
}  // namespace rovbench
