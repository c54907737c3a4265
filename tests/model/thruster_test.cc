// Thruster models (model/thruster.h): the steady maps (dead zone, reverse ratio, tabulated curve),
// the first-order lag's 63.2 % at one time constant through the plant's integrator, the propeller
// model's steady thrust equal to its curve and its speed-dependent lag, and validation messages.
#include "rovbench/model/thruster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rovbench/common/errors.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"

namespace rovbench {
namespace {

ThrusterModel FirstOrder(double tc) {
  ThrusterModel m;
  m.kind = ThrusterModel::Kind::FirstOrder;
  m.time_constant_s = tc;
  return m;
}

ThrusterModel Propeller(double tc, double c, double f_ref) {
  ThrusterModel m;
  m.kind = ThrusterModel::Kind::Propeller;
  m.time_constant_s = tc;
  m.thrust_coefficient_N_s2 = c;
  m.reference_thrust_N = f_ref;
  return m;
}

std::string Message(const ThrusterModel& m) {
  try {
    ValidateThrusterModel(m, "v.yaml", "thrusters.dynamics[2]");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SteadyThrust, LinearDeadZoneAndReverseRatio) {
  ThrusterModel m;
  EXPECT_EQ(SteadyThrust(m, 2.0, 3.0), 6.0);  // f_T u, the book
  EXPECT_EQ(SteadyThrust(m, 2.0, -3.0), -6.0);
  m.dead_zone_V = 0.5;
  m.reverse_ratio = 0.8;
  EXPECT_EQ(SteadyThrust(m, 2.0, 0.4), 0.0);
  EXPECT_EQ(SteadyThrust(m, 2.0, -0.5), 0.0);
  EXPECT_DOUBLE_EQ(SteadyThrust(m, 2.0, 3.0), 5.0);          // 2 (3 - 0.5)
  EXPECT_DOUBLE_EQ(SteadyThrust(m, 2.0, -3.0), -0.8 * 5.0);  // reverse: 0.8 of forward
  EXPECT_FALSE(m.IsIdeal());
}

TEST(SteadyThrust, TabulatedCurveInterpolatesAndHoldsItsEnds) {
  ThrusterModel m;
  m.curve_V = {-10, 0, 5, 10};
  m.curve_N = {-30, 0, 20, 50};
  EXPECT_DOUBLE_EQ(SteadyThrust(m, 1.0, 2.5), 10.0);
  EXPECT_DOUBLE_EQ(SteadyThrust(m, 1.0, 7.5), 35.0);
  EXPECT_DOUBLE_EQ(SteadyThrust(m, 1.0, -5.0), -15.0);
  EXPECT_EQ(SteadyThrust(m, 1.0, 20.0), 50.0);
  EXPECT_EQ(SteadyThrust(m, 1.0, -20.0), -30.0);
  EXPECT_EQ(SteadyThrust(m, 1.0, 5.0), 20.0);  // a knot exactly
}

// One thruster of the benchmark with a model, the others ideal; T1 driven at a constant command.
Model WithThruster(const ThrusterModel& t) {
  Vehicle v = BenchmarkVehicle();
  v.thruster_models.assign(6, ThrusterModel{});
  v.thruster_models[0] = t;
  return MakeModel(v, "test");
}

// The thrust of T1 after `seconds` of a held command, integrated with RK4 at step h.
double ThrustAfter(const Model& model, double command_V, double seconds, double h) {
  const Environment env;
  Plant plant(model, env);
  VecX u = VecX::Zero(6);
  u(0) = command_V;
  plant.HoldCommands(u);
  OdeState x = plant.InitialState(Vec12::Zero());
  Rk4Integrator<> rk4;
  const int steps = static_cast<int>(std::lround(seconds / h));
  rk4.Steps(plant, x, 0.0, h, steps);
  VecX thrust;
  plant.Thrust(x, &thrust);
  return thrust(0);
}

TEST(FirstOrderThruster, ReachesSixtyThreePercentAtOneTimeConstant) {
  const Model model = WithThruster(FirstOrder(0.2));
  // RK4 at h = 1 ms on a lag of 0.2 s: local error (h / T)^5 / 120 ~ 2.6e-17 per step, so the
  // thrust matches 1 - e^-1 of the 40 N step to 1e-9 N (rounding over 200 steps).
  const double f = ThrustAfter(model, 40.0, 0.2, 1e-3);
  EXPECT_NEAR(f, 40.0 * (1.0 - std::exp(-1.0)), 1e-9);
  EXPECT_NEAR(f / 40.0, 0.632, 1e-3);
  // The plant's state is the thrust itself and starts at zero thrust.
  const Environment env;
  Plant plant(model, env);
  EXPECT_EQ(plant.layout().thrusters, 1);
  EXPECT_EQ(plant.ExtensionStateNames(), std::vector<std::string>{"thrust1_N"});
}

TEST(FirstOrderThruster, RateLimitBoundsTheSlope) {
  ThrusterModel m = FirstOrder(0.05);
  m.rate_limit_N_s = 100.0;
  const Model model = WithThruster(m);
  // Unlimited, a 40 N step would be within 1 % after 0.25 s; at 100 N/s it needs 0.4 s, and at
  // 0.1 s it has exactly 10 N (the limit holds while the lag's rate 800 N/s exceeds it).
  EXPECT_NEAR(ThrustAfter(model, 40.0, 0.1, 1e-3), 10.0, 1e-9);
}

TEST(PropellerThruster, SteadyThrustEqualsTheCurve) {
  ThrusterModel m = Propeller(0.1, 4e-4, 50.0);
  m.curve_V = {-100, -1, 1, 100};
  m.curve_N = {-40, 0, 0, 50};
  const Model model = WithThruster(m);
  // After 30 s (the lag at 25 N is 0.1 sqrt(50/25) = 0.14 s) the thrust equals the curve to 1e-9.
  for (double u : {60.0, -50.0, 100.0}) {
    EXPECT_NEAR(ThrustAfter(model, u, 30.0, 1e-3), SteadyThrust(m, 1.0, u), 1e-9) << "u = " << u;
  }
}

TEST(PropellerThruster, LagIsTheTimeConstantAtTheReferenceThrust) {
  // Linearised about n_0 the lag is 1 / (2 b |n_0|); at the reference thrust that is T_c. A small
  // step about it (50 -> 51 N) must reach 63.2 % of the step at T_c within 1 % of the step (the
  // nonlinearity over a 2 % step moves the lag by about 1 %).
  const ThrusterModel m = Propeller(0.1, 4e-4, 50.0);
  const double b = PropellerDrag(m);
  EXPECT_NEAR(1.0 / (2.0 * b * ThrusterStateForThrust(m, 50.0)), 0.1, 1e-12);
  double n = ThrusterStateForThrust(m, 50.0);
  const double h = 1e-4;
  for (int k = 0; k < 1000; ++k) {  // 0.1 s of explicit RK4 on the scalar equation
    auto f = [&](double s) { return ThrusterStateRate(m, s, 51.0); };
    const double k1 = f(n), k2 = f(n + 0.5 * h * k1), k3 = f(n + 0.5 * h * k2), k4 = f(n + h * k3);
    n += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_NEAR(ThrustFromState(m, n) - 50.0, 1.0 - std::exp(-1.0), 0.01);
}

TEST(ThrusterModels, StaticReproducesTheIdealPlantBitForBit) {
  // A vehicle whose models are all the default static one is the book's plant: same fast path.
  Vehicle v = BenchmarkVehicle();
  v.thruster_models.assign(6, ThrusterModel{});
  const Model a = MakeModel(v, "a"), b = MakeModel(BenchmarkVehicle(), "b");
  EXPECT_TRUE(a.ideal_thrusters);
  const Environment env;
  Plant pa(a, env), pb(b, env);
  const VecX u = (VecX(6) << 10, -20, 30, 5, -7, 3).finished();
  pa.HoldCommands(u);
  pb.HoldCommands(u);
  OdeState xa = pa.InitialState(Vec12::Zero()), xb = xa;
  Rk4Integrator<> rk4;
  rk4.Steps(pa, xa, 0.0, 0.01, 500);
  rk4.Steps(pb, xb, 0.0, 0.01, 500);
  EXPECT_EQ(xa, xb);
}

TEST(ThrusterModels, ValidationNamesTheKey) {
  EXPECT_NE(Message(FirstOrder(-0.1))
                .find("v.yaml: thrusters.dynamics[2].time_constant_s: must be > 0, got -0.1 [s]"),
            std::string::npos);
  EXPECT_NE(Message(Propeller(0.1, 0.0, 50)).find("thrust_coefficient_N_s2: must be > 0"), std::string::npos);
  EXPECT_NE(Message(Propeller(0.1, 1e-4, -1)).find("reference_thrust_N: must be > 0"), std::string::npos);
  ThrusterModel m;
  m.curve_V = {0, 0};
  m.curve_N = {0, 1};
  EXPECT_NE(Message(m).find("thrust_curve.voltage_V: must be strictly increasing"), std::string::npos);
  m.curve_V = {0, 1};
  m.dead_zone_V = 0.1;
  EXPECT_NE(Message(m).find("already holds the dead zone"), std::string::npos);
  ThrusterModel d;
  d.dead_zone_V = -1;
  EXPECT_NE(Message(d).find("dead_zone_V: must be >= 0"), std::string::npos);
  ThrusterModel r;
  r.reverse_ratio = 0;
  EXPECT_NE(Message(r).find("reverse_ratio: must be > 0"), std::string::npos);
  Vehicle v = BenchmarkVehicle();
  v.thruster_models.assign(5, ThrusterModel{});
  EXPECT_THROW(MakeModel(v, "v"), InputError);
}

}  // namespace
}  // namespace rovbench
