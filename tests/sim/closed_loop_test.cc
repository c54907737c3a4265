// The closed-loop harness itself (sim/closed_loop.h), against independent computations: what the
// controller is called with (sampling), what drives the plant between samples (zero-order hold),
// several plant substeps per period, the disturbance on both of the plant's paths (the wrench held
// once, and the one evaluated at every integrator stage), and the measurement noise.
#include "rovbench/sim/closed_loop.h"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <functional>
#include <vector>

#include "rovbench/control/controllers.h"
#include "rovbench/control/factory.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/vehicle.h"
#include "test_util.h"

namespace rovbench {
namespace {

const Model& Bench() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

// One call of a controller as the harness made it.
struct Call {
  double t = 0.0, dt = 0.0;
  Vec12 x = Vec12::Zero();
  Vec6 eta_d = Vec6::Zero();
};

// Records every call and answers the k-th with the k-th wrench of a sequence drawn up front, so that
// the output changes at every sample and a hold of the wrong sample shows in the plant's response.
class WrenchRecorder : public Controller {
 public:
  explicit WrenchRecorder(std::vector<Vec6> w) : wrenches(std::move(w)) {}
  std::string name() const override { return "wrench-recorder"; }
  void Reset() override { calls.clear(); }
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override {
    calls.push_back({t, dt, x, ref.eta});
    return wrenches.at(calls.size() - 1);
  }
  std::vector<Call> calls;
  std::vector<Vec6> wrenches;
};

// The same for a controller that returns thruster commands itself (ControllerOutput::Commands).
class CommandRecorder : public Controller {
 public:
  explicit CommandRecorder(std::vector<VecX> u) : commands(std::move(u)) {}
  std::string name() const override { return "command-recorder"; }
  void Reset() override { calls.clear(); }
  ControllerOutput output() const override { return ControllerOutput::Commands; }
  Vec6 Update(double, double, const Vec12&, const Reference&) override {
    ADD_FAILURE() << "Update called on a Commands controller";
    return Vec6::Zero();
  }
  VecX UpdateCommands(double t, double dt, const Vec12& x, const Reference& ref) override {
    calls.push_back({t, dt, x, ref.eta});
    return commands.at(calls.size() - 1);
  }
  std::vector<Call> calls;
  std::vector<VecX> commands;
};

// Wraps a controller and records what it measured.
class Watch : public Controller {
 public:
  explicit Watch(Controller& c) : c_(c) {}
  std::string name() const override { return c_.name(); }
  void Reset() override {
    c_.Reset();
    seen.clear();
  }
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override {
    seen.push_back(x);
    return c_.Update(t, dt, x, ref);
  }
  void OnAllocation(const AllocationResult& a) override { c_.OnAllocation(a); }
  std::vector<Vec12> seen;

 private:
  Controller& c_;
};

int Samples(const ClosedLoopScenario& sc) {
  return static_cast<int>(std::floor(sc.duration_s / sc.control_period_s * (1.0 + 1e-12))) + 1;
}

std::vector<Vec6> RandomWrenches(int n) {
  // Forces up to 300 N and moments up to 60 N m: some of them beyond what the thrusters can give
  // (100 V at 1 N/V each), so the allocation saturates now and then.
  std::vector<Vec6> w(static_cast<std::size_t>(n));
  for (Vec6& v : w) {
    for (int i = 0; i < 3; ++i) v(i) = test::Uniform(-300.0, 300.0);
    for (int i = 3; i < 6; ++i) v(i) = test::Uniform(-60.0, 60.0);
  }
  return w;
}

std::vector<VecX> RandomCommands(int n, int thrusters) {
  // Up to +-130 V against limits of +-100 V: about a quarter of the commands are clipped.
  std::vector<VecX> u(static_cast<std::size_t>(n), VecX(thrusters));
  for (VecX& v : u) {
    for (int i = 0; i < thrusters; ++i) v(i) = test::Uniform(-130.0, 130.0);
  }
  return u;
}

// A moderate random start: |angles| <= 0.3 rad, |velocities| <= 0.3.
Vec12 RandomStart() {
  Vec12 x;
  for (int i = 0; i < 3; ++i) x(i) = test::Uniform(-2.0, 2.0);
  for (int i = 3; i < 6; ++i) x(i) = test::Uniform(-0.3, 0.3);
  for (int i = 6; i < 12; ++i) x(i) = test::Uniform(-0.3, 0.3);
  return x;
}

// The body-to-NED rotation for ZYX Euler angles (Fossen 2011 Eq. 2.18), written out here rather
// than taken from the library.
Mat3 Rotation(double phi, double theta, double psi) {
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  Mat3 R;
  R << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
      sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,   //
      -st, ct * sf, ct * cf;
  return R;
}

// The body wrench on the vehicle at (t, x) for the held commands u [V].
using WrenchAt = std::function<Vec6(double t, const Vec12& x)>;

// Classical RK4 (the harness's integrator is odeint's runge_kutta4), `steps` equal steps over one
// control period from (t0, x), with the wrench evaluated at each stage's time and state.
Vec12 Rk4Period(const Model& m, Vec12 x, double t0, double period, int steps, const WrenchAt& tau,
                const Vec3& current = Vec3::Zero()) {
  const double h = period / steps;
  auto f = [&](double s, const Vec12& y) { return StateDerivative<double>(m, y, tau(s, y), current); };
  for (int i = 0; i < steps; ++i) {
    const double t = t0 + i * h;
    const Vec12 k1 = f(t, x);
    const Vec12 k2 = f(t + 0.5 * h, x + 0.5 * h * k1);
    const Vec12 k3 = f(t + 0.5 * h, x + 0.5 * h * k2);
    const Vec12 k4 = f(t + h, x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

// The thrusters' wrench for commands u: T f_T clip(u), clipped here by hand.
Vec6 ThrustOf(const Model& m, const VecX& u) {
  const VecX sat = u.cwiseMax(m.vehicle.command_min_V).cwiseMin(m.vehicle.command_max_V);
  return m.vehicle.thruster_matrix * (m.vehicle.thruster_gain * sat);
}

// The largest difference between the logged state at t_k+1 and one period of RK4 from the logged
// state at t_k under `tau_for(k)`, over every period of the run.
double WorstPeriodError(const Model& m, const ClosedLoopResult& r, double Ts, int steps,
                        const std::function<WrenchAt(int k)>& tau_for) {
  double worst = 0.0;
  for (int k = 0; k + 1 < r.samples(); ++k) {
    const Vec12 next = Rk4Period(m, r.states.col(k), r.t(k), Ts, steps, tau_for(k));
    worst = std::max(worst, (next - r.states.col(k + 1)).cwiseAbs().maxCoeff());
  }
  return worst;
}

// One period of RK4 repeats the harness's arithmetic up to the order of a few sums: ~1e-15 on
// states of order 1. 1e-11 leaves room and is still 1e5 times below what a wrong hold or a missing
// disturbance changes (each test measures that contrast).
constexpr double kPeriodTol = 1e-11;

ClosedLoopScenario ShortScenario(double Ts, double duration) {
  ClosedLoopScenario sc;
  sc.duration_s = duration;
  sc.control_period_s = Ts;
  sc.initial_state = RandomStart();
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 1, -1, 0.5, 0, 0, 0.3).finished());
  return sc;
}

TEST(ClosedLoopSampling, TheControllerSeesTheStateAtEachSampleOnly) {
  ClosedLoopScenario sc = ShortScenario(0.05, 3.0);
  sc.plant_substeps = 3;  // substeps must not add controller calls
  const int N = Samples(sc);
  ASSERT_EQ(N, 61);  // 3 s / 0.05 s, plus the sample at t = 0
  WrenchRecorder c(RandomWrenches(N));
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(Bench(), c, alloc, sc);
  ASSERT_EQ(r.samples(), N);
  ASSERT_EQ(static_cast<int>(c.calls.size()), N);  // once per sample, not per substep
  EXPECT_EQ(Vec12(r.states.col(0)), sc.initial_state);
  for (int k = 0; k < N; ++k) {
    const Call& call = c.calls[static_cast<std::size_t>(k)];
    SCOPED_TRACE(k);
    // t_k = k Ts up to the rounding of one product (1e-12 s).
    EXPECT_NEAR(call.t, k * sc.control_period_s, 1e-12);
    EXPECT_EQ(r.t(k), call.t);
    EXPECT_NEAR(call.dt, k == 0 ? 0.0 : sc.control_period_s, 1e-15);
    // Noise-free observation: exactly the logged true state at t_k, and the reference at t_k.
    EXPECT_EQ(call.x, Vec12(r.states.col(k)));
    EXPECT_EQ(call.eta_d, Vec6(r.reference.col(k)));
    // The logged demand is what the controller returned then; the logged commands its allocation.
    EXPECT_EQ(Vec6(r.tau_demand.col(k)), c.wrenches[static_cast<std::size_t>(k)]);
    const AllocationResult a = alloc.Allocate(c.wrenches[static_cast<std::size_t>(k)]);
    EXPECT_EQ(VecX(r.commands.col(k)), a.command_V);
    EXPECT_EQ(Vec6(r.tau_unmet.col(k)), a.unmet);
  }
  // The draws saturate some samples and not others, so both kinds of allocation were compared.
  EXPECT_GT(r.saturated_samples, 0);
  EXPECT_LT(r.saturated_samples, N);
}

TEST(ClosedLoopHold, EachSamplesCommandsDriveThePlantUntilTheNextSample) {
  // The k-th commands, held constant over [t_k, t_k+1), must carry the logged state at t_k to the
  // logged state at t_k+1. The commands change at every sample, so holding the next sample's
  // commands, or ramping between the two, would not.
  const ClosedLoopScenario sc = ShortScenario(0.05, 3.0);
  const int N = Samples(sc);
  const int n = Bench().vehicle.thruster_count();
  CommandRecorder c(RandomCommands(N, n));
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(Bench(), c, alloc, sc);
  ASSERT_EQ(static_cast<int>(c.calls.size()), N);
  ASSERT_EQ(r.samples(), N);
  int clipped = 0;
  for (int k = 0; k < N; ++k) {
    const Call& call = c.calls[static_cast<std::size_t>(k)];
    const VecX& u = c.commands[static_cast<std::size_t>(k)];
    SCOPED_TRACE(k);
    EXPECT_EQ(call.x, Vec12(r.states.col(k)));
    EXPECT_NEAR(call.t, k * sc.control_period_s, 1e-12);
    // Logged: the returned commands clipped to the limits (exactly), and as the demand the wrench
    // the unclipped commands ask for (one 6 x n product: rounding, 1e-12 relative).
    const VecX sat = u.cwiseMax(Bench().vehicle.command_min_V).cwiseMin(Bench().vehicle.command_max_V);
    EXPECT_EQ(VecX(r.commands.col(k)), sat);
    EXPECT_TRUE(test::Near(Vec6(r.tau_demand.col(k)), Vec6(Bench().thrust_map * u), 1e-12, 1e-12));
    clipped += sat != u ? 1 : 0;
  }
  EXPECT_GT(clipped, 0);
  EXPECT_EQ(r.saturated_samples, clipped);  // a clipped command sits on its limit
  const double Ts = sc.control_period_s;
  const double held = WorstPeriodError(Bench(), r, Ts, 1, [&](int k) -> WrenchAt {
    const Vec6 w = ThrustOf(Bench(), r.commands.col(k));
    return [w](double, const Vec12&) { return w; };
  });
  EXPECT_LT(held, kPeriodTol);
  // Contrasts: the next sample's commands, or a linear ramp between the two, miss by far more.
  const double next = WorstPeriodError(Bench(), r, Ts, 1, [&](int k) -> WrenchAt {
    const Vec6 w = ThrustOf(Bench(), r.commands.col(k + 1));
    return [w](double, const Vec12&) { return w; };
  });
  const double ramp = WorstPeriodError(Bench(), r, Ts, 1, [&](int k) -> WrenchAt {
    const Vec6 w0 = ThrustOf(Bench(), r.commands.col(k)), w1 = ThrustOf(Bench(), r.commands.col(k + 1));
    const double t0 = r.t(k);
    return [w0, w1, t0, Ts](double t, const Vec12&) -> Vec6 { return w0 + (t - t0) / Ts * (w1 - w0); };
  });
  EXPECT_GT(next, 1e4 * kPeriodTol) << "the check cannot tell the hold from holding the next sample";
  EXPECT_GT(ramp, 1e4 * kPeriodTol) << "the check cannot tell the hold from a ramp";
}

TEST(ClosedLoopHold, PlantSubstepsIntegrateThePeriodInEqualSteps) {
  // 0.1 s periods of 5 RK4 substeps against 0.02 s periods of one step each with every command
  // repeated five times: the same steps of the same held commands, so the same states at 0.1 k.
  ClosedLoopScenario coarse = ShortScenario(0.1, 2.0);
  coarse.plant_substeps = 5;
  ClosedLoopScenario fine = coarse;
  fine.control_period_s = 0.02;
  fine.plant_substeps = 1;
  const int n = Bench().vehicle.thruster_count();
  const int N = Samples(coarse);
  ASSERT_EQ(N, 21);
  ASSERT_EQ(Samples(fine), 101);
  const std::vector<VecX> u = RandomCommands(N, n);
  std::vector<VecX> repeated;
  for (int j = 0; j < Samples(fine); ++j) repeated.push_back(u[static_cast<std::size_t>(j / 5)]);
  CommandRecorder a(u), b(repeated);
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult rc = RunClosedLoop(Bench(), a, alloc, coarse);
  const ClosedLoopResult rf = RunClosedLoop(Bench(), b, alloc, fine);
  ASSERT_EQ(static_cast<int>(a.calls.size()), N);  // the substeps call no controller
  for (int k = 0; k < N; ++k) {
    // The same arithmetic but for the time argument, which this plant does not use: rounding only.
    EXPECT_TRUE(test::Near(Vec12(rc.states.col(k)), Vec12(rf.states.col(5 * k)), 1e-12, 1e-12)) << k;
  }
  // An independent RK4 with 5 steps per period reproduces each period; with one step it does not.
  auto held = [&](int k) -> WrenchAt {
    const Vec6 w = ThrustOf(Bench(), rc.commands.col(k));
    return [w](double, const Vec12&) { return w; };
  };
  EXPECT_LT(WorstPeriodError(Bench(), rc, 0.1, 5, held), kPeriodTol);
  EXPECT_GT(WorstPeriodError(Bench(), rc, 0.1, 1, held), 1e3 * kPeriodTol)
      << "one step per period gives the same states: the substeps are not seen";
}

// The disturbances of the two paths of the plant: a constant body-frame wrench is added into the
// held wrench once per sample (Disturbance::FixedInBody); any other is evaluated at each RK4 stage,
// at the stage's time and (earth frame) attitude.
struct DisturbanceCase {
  const char* name;
  Disturbance d;
  bool fixed;
};

std::vector<DisturbanceCase> DisturbanceCases() {
  std::vector<DisturbanceCase> cases;
  Disturbance body;
  body.kind = Disturbance::Kind::Constant;
  body.frame = Disturbance::Frame::Body;
  body.constant << 20, -15, 10, 2, -3, 4;
  cases.push_back({"constant body wrench", body, true});
  Disturbance earth = body;
  earth.frame = Disturbance::Frame::Earth;
  earth.constant << 30, 20, -10, 1, -2, 5;
  cases.push_back({"constant earth wrench", earth, false});
  Disturbance sine;
  sine.kind = Disturbance::Kind::Sinusoid;
  sine.frame = Disturbance::Frame::Body;
  sine.offset << 5, 0, -5, 0, 0, 1;
  sine.amplitude << 40, 30, 20, 3, 3, 6;
  sine.frequency_rad_s << 3, 5, 2, 4, 6, 3;
  sine.phase_rad << 0, 1, 2, 0.5, 0, -1;
  cases.push_back({"sinusoidal body wrench", sine, false});
  return cases;
}

// The disturbance in the body frame at (t, x), computed here from the definition (sim/scenario.h):
// Constant or offset + amplitude sin(frequency t + phase), earth-frame ones rotated by R(eta)'.
Vec6 BodyDisturbance(const Disturbance& d, double t, const Vec12& x) {
  Vec6 w = d.constant;
  if (d.kind == Disturbance::Kind::Sinusoid) {
    for (int i = 0; i < 6; ++i)
      w(i) = d.offset(i) + d.amplitude(i) * std::sin(d.frequency_rad_s(i) * t + d.phase_rad(i));
  }
  if (d.frame == Disturbance::Frame::Body) return w;
  const Mat3 Rt = Rotation(x(3), x(4), x(5)).transpose();
  Vec6 b;
  b << Rt * w.head<3>(), Rt * w.tail<3>();
  return b;
}

TEST(ClosedLoopDisturbance, BothPlantPathsAgreeWithAnIndependentIntegration) {
  // Each case on the book's plant (ideal thrusters) and on the general plant (a fault makes the
  // plant leave its fast path: thruster 2 lost from t = 0, so its thrust is zero throughout).
  const int n = Bench().vehicle.thruster_count();
  for (const DisturbanceCase& dc : DisturbanceCases()) {
    for (const bool fault : {false, true}) {
      SCOPED_TRACE(std::string(dc.name) + (fault ? ", general plant" : ", book plant"));
      ClosedLoopScenario sc = ShortScenario(0.05, 2.0);
      sc.plant_substeps = 2;
      sc.environment.disturbance = dc.d;
      ASSERT_EQ(dc.d.FixedInBody(), dc.fixed);
      if (fault)
        sc.faults.push_back(ThrusterFault{.thruster = 1, .at_s = 0.0, .kind = ThrusterFault::Kind::Lost});
      const int N = Samples(sc);
      CommandRecorder c(RandomCommands(N, n));
      const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
      const ClosedLoopResult r = RunClosedLoop(Bench(), c, alloc, sc);
      ASSERT_EQ(r.samples(), N);
      auto thrust = [&](int k) {
        VecX sat = r.commands.col(k);
        sat = sat.cwiseMax(Bench().vehicle.command_min_V).cwiseMin(Bench().vehicle.command_max_V);
        VecX f = Bench().vehicle.thruster_gain * sat;
        if (fault) f(1) = 0.0;
        return Vec6(Bench().vehicle.thruster_matrix * f);
      };
      const Disturbance d = dc.d;
      const double at_stages = WorstPeriodError(Bench(), r, 0.05, 2, [&](int k) -> WrenchAt {
        const Vec6 w = thrust(k);
        return [w, d](double t, const Vec12& x) -> Vec6 { return w + BodyDisturbance(d, t, x); };
      });
      EXPECT_LT(at_stages, kPeriodTol);
      // Contrasts: without the disturbance, and with it frozen at the sample's time and state.
      const double without = WorstPeriodError(Bench(), r, 0.05, 2, [&](int k) -> WrenchAt {
        const Vec6 w = thrust(k);
        return [w](double, const Vec12&) { return w; };
      });
      EXPECT_GT(without, 1e4 * kPeriodTol);
      if (!dc.fixed) {
        const double frozen = WorstPeriodError(Bench(), r, 0.05, 2, [&](int k) -> WrenchAt {
          const Vec6 w = thrust(k) + BodyDisturbance(d, r.t(k), r.states.col(k));
          return [w](double, const Vec12&) { return w; };
        });
        EXPECT_GT(frozen, 100.0 * kPeriodTol) << "the check cannot tell per-stage evaluation from a held one";
      }
      if (dc.d.frame == Disturbance::Frame::Earth) {
        // And the rotation matters: the earth wrench taken as a body wrench misses.
        Disturbance as_body = d;
        as_body.frame = Disturbance::Frame::Body;
        const double unrotated = WorstPeriodError(Bench(), r, 0.05, 2, [&](int k) -> WrenchAt {
          const Vec6 w = thrust(k);
          return
              [w, as_body](double t, const Vec12& x) -> Vec6 { return w + BodyDisturbance(as_body, t, x); };
        });
        EXPECT_GT(unrotated, 1e3 * kPeriodTol);
      }
    }
  }
}

TEST(ClosedLoopNoise, TheControllerSeesNoiseOfTheConfiguredSizeAndThePlantDoesNot) {
  ClosedLoopScenario sc;
  sc.duration_s = 20.0;
  sc.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  sc.observation = Observation::NoisyState;
  // Different sizes per state, and none on z and w: those must reach the controller untouched.
  sc.noise_std << 0.02, 0.01, 0.0, 0.002, 0.003, 0.01, 0.005, 0.004, 0.0, 0.001, 0.002, 0.003;
  sc.noise_seed = 7;
  const auto pid = MakeController("pid-p", Bench());
  Watch watch(*pid);
  const Allocator alloc(Bench(), AllocationMethod::PseudoInverse);
  const ClosedLoopResult r = RunClosedLoop(Bench(), watch, alloc, sc);
  const int N = r.samples();
  ASSERT_EQ(N, 2001);
  ASSERT_EQ(static_cast<int>(watch.seen.size()), N);
  MatX noise(12, N);
  for (int k = 0; k < N; ++k) noise.col(k) = watch.seen[static_cast<std::size_t>(k)] - r.states.col(k);
  // (N - 1) s^2 / sigma^2 is chi-squared with N - 1 degrees of freedom for Gaussian white noise;
  // the central 1 - 1e-6 interval per state (ten states: a false alarm below 1e-5 overall). With
  // N = 2001 that is about +-11 % on the variance, so a sigma off by 10 % in either direction fails.
  const boost::math::chi_squared chi2(N - 1);
  const double lo = boost::math::quantile(chi2, 0.5e-6), hi = boost::math::quantile(chi2, 1.0 - 0.5e-6);
  for (int i = 0; i < 12; ++i) {
    SCOPED_TRACE(i);
    const double sigma = sc.noise_std(i);
    if (sigma == 0.0) {
      EXPECT_EQ(noise.row(i).cwiseAbs().maxCoeff(), 0.0);
      continue;
    }
    const double mean = noise.row(i).mean();
    const double ss = (noise.row(i).array() - mean).square().sum();
    EXPECT_GT(ss / (sigma * sigma), lo);
    EXPECT_LT(ss / (sigma * sigma), hi);
    // Zero mean: within 5 standard errors (two-sided 6e-7).
    EXPECT_LT(std::abs(mean), 5.0 * sigma / std::sqrt(N));
    // White: the lag-1 correlation within 5 / sqrt(N) of zero.
    double lag = 0.0;
    for (int k = 1; k < N; ++k) lag += (noise(i, k) - mean) * (noise(i, k - 1) - mean);
    EXPECT_LT(std::abs(lag / ss), 5.0 / std::sqrt(N));
  }
  // The noise reached the controller: a noiseless run of the same controller commands otherwise.
  ClosedLoopScenario clean = sc;
  clean.noise_std.setZero();
  clean.observation = Observation::State;
  const ClosedLoopResult rc = RunClosedLoop(Bench(), *pid, alloc, clean);
  EXPECT_GT((rc.commands - r.commands).cwiseAbs().maxCoeff(), 1.0);
  // And only the controller: replaying the noisy run's commands on a noiseless loop gives its true
  // states exactly (the same plant, the same commands, the same arithmetic).
  std::vector<VecX> replay;
  for (int k = 0; k < N; ++k) replay.push_back(r.commands.col(k));
  CommandRecorder player(replay);
  const ClosedLoopResult rp = RunClosedLoop(Bench(), player, alloc, clean);
  EXPECT_EQ(rp.states, r.states);
  EXPECT_EQ(rp.commands, r.commands);
}

}  // namespace
}  // namespace rovbench
