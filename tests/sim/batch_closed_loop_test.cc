#include "rovbench/sim/batch_closed_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/control/controllers.h"
#include "rovbench/control/factory.h"
#include "rovbench/model/thruster.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/batch_plant.h"
#include "rovbench/sim/control_scenario.h"
#include "sim/batch_test_util.h"
#include "test_util.h"

namespace rovbench {
namespace {

// A PID-P that the batched loop does not recognise as its own law (typeid differs), so that it runs
// per lane: the same law through the other engine.
class PerLanePid : public PidPController {
 public:
  using PidPController::PidPController;
};

// A controller that allocates itself (output Commands): per lane, saturated by the harness only.
class CommandsPd : public Controller {
 public:
  explicit CommandsPd(const Model& m)
      : pd_(m, PdGravityGains{}), alloc_(m, AllocationMethod::PseudoInverse) {}
  std::string name() const override { return "commands-pd"; }
  ControllerOutput output() const override { return ControllerOutput::Commands; }
  void Reset() override {}
  Vec6 Update(double, double, const Vec12&, const Reference&) override { return Vec6::Zero(); }
  VecX UpdateCommands(double t, double dt, const Vec12& x, const Reference& r) override {
    return alloc_.Allocate(pd_.Update(t, dt, x, r)).command_V;
  }

 private:
  PdGravityController pd_;
  Allocator alloc_;
};

// Returns NaN from t >= 20 s.
class NanAfter20s : public Controller {
 public:
  std::string name() const override { return "nan-after-20s"; }
  void Reset() override {}
  Vec6 Update(double t, double, const Vec12&, const Reference&) override {
    return Vec6::Constant(t >= 20.0 ? std::numeric_limits<double>::quiet_NaN() : 0.0);
  }
};

// The setup of one lane: a plant (the benchmark or a random vehicle), a current, maybe a constant
// disturbance, an initial attitude and rate.
struct LaneSetup {
  std::unique_ptr<Model> plant;
  Environment env;
  Vec12 x0 = Vec12::Zero();
};

std::vector<LaneSetup> LaneSetups(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<LaneSetup> out;
  for (int b = 0; b < n; ++b) {
    LaneSetup s;
    s.plant = std::make_unique<Model>(MakeModel(b == 0 ? BenchmarkVehicle() : test::RandomVehicle(rng)));
    s.env.current_ned_m_s = b % 3 == 0 ? Vec3::Zero() : Vec3(0.2 * u(rng), 0.2 * u(rng), 0.0);
    if (b % 4 == 1) {
      s.env.disturbance.kind = Disturbance::Kind::Constant;
      s.env.disturbance.constant << 3 * u(rng), 3 * u(rng), 2 * u(rng), 0.2 * u(rng), 0.2 * u(rng),
          0.5 * u(rng);
    }
    for (int i = 3; i < 6; ++i) s.x0(i) = 0.1 * u(rng);
    for (int i = 6; i < 12; ++i) s.x0(i) = 0.05 * u(rng);
    out.push_back(std::move(s));
  }
  return out;
}

std::unique_ptr<Controller> Make(const std::string& type, const Model& design) {
  if (type == "per-lane-pid") return std::make_unique<PerLanePid>(design, PidPGains::Tuned(design));
  if (type == "commands-pd") return std::make_unique<CommandsPd>(design);
  return MakeController(type, design);
}

// The scalar reference: RunClosedLoop of the same lane.
struct Scalar {
  ClosedLoopMetrics metrics;
  Vec12 final_state;
  long saturated = 0;
};
Scalar RunScalar(const ClosedLoopScenario& base, const LaneSetup& s, const std::string& type,
                 const Model& design, const Allocator& allocator) {
  ClosedLoopScenario sc = base;
  sc.environment = s.env;
  sc.initial_state = s.x0;
  const auto c = Make(type, design);
  const ClosedLoopResult r = RunClosedLoop(*s.plant, *c, allocator, sc);
  return {ComputeMetrics(r, sc.control_period_s), r.states.col(r.samples() - 1), r.saturated_samples};
}

// Agreement of two metric sets: each finite value to rel of max(scale, |value|), scale the size of
// the run's state (an error's mean of 0.5 m in a run that drifted 20 m is as uncertain as the 20 m).
// Settling times compare exactly: they are sample times, and a flip would be a 0.01 s jump.
::testing::AssertionResult MetricsNear(const ClosedLoopMetrics& a, const ClosedLoopMetrics& b, double rel,
                                       double scale = 1.0) {
  auto near = [&](double x, double y, const char* what, int i) -> ::testing::AssertionResult {
    if (std::isinf(x) || std::isinf(y)) {
      if (x == y) return ::testing::AssertionSuccess();
    } else if (std::abs(x - y) <= rel * std::max(scale, std::abs(y))) {
      return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << what << "[" << i << "]: " << x << " vs " << y;
  };
  for (int i = 0; i < 6; ++i) {
    const DofMetrics &x = a.dof[static_cast<std::size_t>(i)], &y = b.dof[static_cast<std::size_t>(i)];
    for (auto r : {near(x.iae, y.iae, "iae", i), near(x.ise, y.ise, "ise", i),
                   near(x.itae, y.itae, "itae", i), near(x.overshoot_pct, y.overshoot_pct, "overshoot", i),
                   near(x.steady_state_error, y.steady_state_error, "steady_state_error", i)}) {
      if (!r) return r;
    }
    if (x.has_step != y.has_step) return ::testing::AssertionFailure() << "has_step[" << i << "]";
    if (x.settling_time_s != y.settling_time_s) {
      return ::testing::AssertionFailure()
             << "settling[" << i << "]: " << x.settling_time_s << " vs " << y.settling_time_s;
    }
  }
  for (auto r :
       {near(a.position_iae, b.position_iae, "position_iae", 0),
        near(a.position_error_2norm, b.position_error_2norm, "position_error_2norm", 0),
        near(a.position_error_final, b.position_error_final, "position_error_final", 0),
        near(a.effort_abs, b.effort_abs, "effort_abs", 0), near(a.effort_sq, b.effort_sq, "effort_sq", 0),
        near(a.time_saturated_s, b.time_saturated_s, "time_saturated_s", 0),
        near(a.max_abs_roll, b.max_abs_roll, "max_abs_roll", 0),
        near(a.max_abs_pitch, b.max_abs_pitch, "max_abs_pitch", 0)}) {
    if (!r) return r;
  }
  return ::testing::AssertionSuccess();
}

class BatchClosedLoopIsa : public test::BatchIsaTest {};

// Every law, on the book's 300 s task against random vehicles designed on the nominal one: each lane
// agrees with RunClosedLoop. The yardstick is the loop's own sensitivity: the scalar loop run again
// with one initial velocity moved by 1e-15 m/s. The batch differs from the scalar loop by rounding
// (the vector sin/cos, the operation order) at every sample, and those differences grow as that
// perturbation does: measured, 1e-16 for PID-P, up to 1e-6 for the weakly damped PD and backstepping
// runs drifting in current, and never more than 35 times the perturbed run's divergence. Bound:
// 1e-10 + 100 times it (relative to the state's size), and the same relative bound on the metrics
// (the floor: a sum over 30,000 samples in another order may differ by 3e4 x 1.1e-16, which the loop
// then amplifies a little).
TEST_P(BatchClosedLoopIsa, EveryLawAgreesWithTheScalarLoopOnRandomVehicles) {
  ClosedLoopScenario sc = BookTaskScenario();
  // Under the sanitizers the first 60 s (docs/reliability.md): the same agreement, a fifth of the time.
  if (test::ShortRun()) sc.duration_s = 60.0;
  const Model nominal = MakeModel(BenchmarkVehicle());
  const Allocator allocator(nominal, AllocationMethod::PseudoInverse);
  const std::vector<LaneSetup> setups = LaneSetups(7, 11);
  for (const std::string type : {"pid-p", "pd-gravity", "backstepping", "per-lane-pid", "commands-pd"}) {
    std::vector<std::unique_ptr<Controller>> controllers;
    std::vector<BatchLane> lanes;
    for (const LaneSetup& s : setups) {
      controllers.push_back(Make(type, nominal));
      lanes.push_back({s.plant.get(), controllers.back().get(), &allocator, s.env, s.x0});
    }
    const std::vector<BatchLaneResult> got = RunBatchClosedLoop(sc, lanes);
    ASSERT_EQ(got.size(), setups.size());
    for (std::size_t b = 0; b < setups.size(); ++b) {
      SCOPED_TRACE(type + ", lane " + std::to_string(b));
      const Scalar want = RunScalar(sc, setups[b], type, nominal, allocator);
      LaneSetup moved{std::make_unique<Model>(*setups[b].plant), setups[b].env, setups[b].x0};
      moved.x0(6) += 1e-15;
      const Scalar perturbed = RunScalar(sc, moved, type, nominal, allocator);
      const double size = std::max(1.0, want.final_state.cwiseAbs().maxCoeff());
      const double sensitivity = (perturbed.final_state - want.final_state).cwiseAbs().maxCoeff() / size;
      const double tol = 1e-10 + 100.0 * sensitivity;
      ASSERT_TRUE(got[b].ok) << got[b].reason;
      EXPECT_EQ(got[b].vectorised, type == "pid-p" || type == "pd-gravity" || type == "backstepping");
      EXPECT_TRUE(test::Near(got[b].final_state, want.final_state, tol * size))
          << "sensitivity " << sensitivity;
      EXPECT_TRUE(MetricsNear(got[b].metrics, want.metrics, tol, size)) << "sensitivity " << sensitivity;
      // The same yardstick for the count of saturated samples: a sample whose command sits on a limit
      // flips with the rounding. With gcc (make test) every count is equal; clang's build (make asan)
      // rounds differently, and over 300 s the weakly damped runs differ by some hundred samples in
      // 30,000 (and one scalar run met the Euler singularity at 67 s), so it runs the first 60 s.
      const long flips =
          std::labs(static_cast<long>(perturbed.saturated) - static_cast<long>(want.saturated));
      EXPECT_LE(std::labs(static_cast<long>(got[b].saturated_samples) - static_cast<long>(want.saturated)),
                100 * flips)
          << got[b].saturated_samples << " saturated samples, the scalar loop " << want.saturated
          << ", the perturbed one " << perturbed.saturated;
    }
  }
}

// A lane's result is the same bit for bit alone, in a batch of 11 at position 5, and first of 3.
TEST_P(BatchClosedLoopIsa, ALaneDoesNotDependOnTheBatchSizeOrItsPosition) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 60.0;
  const Model nominal = MakeModel(BenchmarkVehicle());
  const Allocator allocator(nominal, AllocationMethod::PseudoInverse);
  const std::vector<LaneSetup> setups = LaneSetups(11, 5);
  for (const std::string type : {"pid-p", "backstepping", "per-lane-pid"}) {
    auto run = [&](const std::vector<int>& which) {
      std::vector<std::unique_ptr<Controller>> controllers;
      std::vector<BatchLane> lanes;
      for (int i : which) {
        const LaneSetup& s = setups[static_cast<std::size_t>(i)];
        controllers.push_back(Make(type, nominal));
        lanes.push_back({s.plant.get(), controllers.back().get(), &allocator, s.env, s.x0});
      }
      return RunBatchClosedLoop(sc, lanes);
    };
    const BatchLaneResult alone = run({5})[0];
    const BatchLaneResult in11 = run({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10})[5];
    const BatchLaneResult first = run({5, 2, 9})[0];
    for (const BatchLaneResult* r : {&in11, &first}) {
      SCOPED_TRACE(type);
      ASSERT_TRUE(r->ok && alone.ok);
      EXPECT_EQ(std::memcmp(r->final_state.data(), alone.final_state.data(), sizeof(double) * 12), 0);
      EXPECT_EQ(std::memcmp(&r->metrics.position_iae, &alone.metrics.position_iae, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&r->metrics.effort_sq, &alone.metrics.effort_sq, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&r->metrics.dof[1].itae, &alone.metrics.dof[1].itae, sizeof(double)), 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, BatchClosedLoopIsa, ::testing::Values("avx512f", "avx2", "sse2"));

// The weighted inverse is vectorised too; with weights it must still follow the scalar loop.
TEST(BatchClosedLoop, WeightedAllocationAgreesWithTheScalarLoop) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 100.0;
  sc.plant_substeps = 3;
  const Model nominal = MakeModel(BenchmarkVehicle());
  VecX w(6);
  w << 1, 2, 1, 3, 1, 0.5;
  const Allocator allocator(nominal, AllocationMethod::Weighted, w);
  const std::vector<LaneSetup> setups = LaneSetups(3, 2);
  std::vector<std::unique_ptr<Controller>> controllers;
  std::vector<BatchLane> lanes;
  for (const LaneSetup& s : setups) {
    controllers.push_back(MakeController("pid-p", nominal));
    lanes.push_back({s.plant.get(), controllers.back().get(), &allocator, s.env, s.x0});
  }
  const std::vector<BatchLaneResult> got = RunBatchClosedLoop(sc, lanes);
  for (std::size_t b = 0; b < setups.size(); ++b) {
    const Scalar want = RunScalar(sc, setups[b], "pid-p", nominal, allocator);
    ASSERT_TRUE(got[b].ok) << got[b].reason;
    EXPECT_TRUE(got[b].vectorised);
    EXPECT_TRUE(test::Near(got[b].final_state, want.final_state, 1e-9, 1e-9));
    EXPECT_TRUE(MetricsNear(got[b].metrics, want.metrics, 1e-9));
  }
}

// With record_logs every lane's log is RunClosedLoop's (PID-P: rounding only, 1e-12 of the size), in
// both engines; a lane stopped by its controller logs the samples before.
TEST(BatchClosedLoop, RecordedLogsFollowTheScalarLog) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 30.0;
  const Model nominal = MakeModel(BenchmarkVehicle());
  const Allocator allocator(nominal, AllocationMethod::PseudoInverse);
  const std::vector<LaneSetup> setups = LaneSetups(3, 8);
  for (const std::string type : {"pid-p", "per-lane-pid"}) {
    std::vector<std::unique_ptr<Controller>> controllers;
    std::vector<BatchLane> lanes;
    for (const LaneSetup& s : setups) {
      controllers.push_back(Make(type, nominal));
      lanes.push_back({s.plant.get(), controllers.back().get(), &allocator, s.env, s.x0});
    }
    const std::vector<BatchLaneResult> got = RunBatchClosedLoop(sc, lanes, true);
    for (std::size_t b = 0; b < setups.size(); ++b) {
      SCOPED_TRACE(type + ", lane " + std::to_string(b));
      ClosedLoopScenario one = sc;
      one.environment = setups[b].env;
      one.initial_state = setups[b].x0;
      const auto c = Make(type, nominal);
      const ClosedLoopResult want = RunClosedLoop(*setups[b].plant, *c, allocator, one);
      const ClosedLoopResult& log = got[b].log;
      ASSERT_EQ(log.samples(), want.samples());
      EXPECT_EQ(log.t, want.t);
      EXPECT_EQ(log.reference, want.reference);
      EXPECT_TRUE(test::Near(log.states, want.states, 1e-12, 1e-12));
      EXPECT_TRUE(test::Near(log.commands, want.commands, 1e-10, 1e-12));
      EXPECT_TRUE(test::Near(log.tau_demand, want.tau_demand, 1e-10, 1e-12));
      EXPECT_TRUE(test::Near(log.tau_unmet, want.tau_unmet, 1e-10, 1e-12));
      EXPECT_EQ(log.saturated_samples, want.saturated_samples);
      // The metrics of the log are the lane's metrics.
      EXPECT_TRUE(MetricsNear(ComputeMetrics(log, sc.control_period_s), got[b].metrics, 1e-13));
    }
  }
  NanAfter20s bad;
  const std::vector<BatchLaneResult> failed =
      RunBatchClosedLoop(sc, {{&nominal, &bad, &allocator, {}, Vec12::Zero()}}, true);
  ASSERT_FALSE(failed[0].ok);
  EXPECT_EQ(failed[0].log.samples(), 2000);  // t = 0 .. 19.99 s
}

// A plant with thruster dynamics (first-order lags, one with a rate limit, a propeller) runs its
// controller per lane on the batched plant, which integrates the thruster states; it follows the
// scalar loop to PID-P's rounding (1e-12 of the size), and the lags do change the run.
TEST(BatchClosedLoop, ThrusterDynamicsRunPerLaneAndFollowTheScalarLoop) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 100.0;
  Vehicle v = BenchmarkVehicle();
  v.thruster_models.assign(6, ThrusterModel{});
  for (int j = 0; j < 6; ++j) {
    ThrusterModel& m = v.thruster_models[static_cast<std::size_t>(j)];
    m.kind = j == 2 ? ThrusterModel::Kind::Propeller : ThrusterModel::Kind::FirstOrder;
    m.time_constant_s = 0.4;
    if (j == 1) m.rate_limit_N_s = 15.0;
    if (j == 2) {
      m.thrust_coefficient_N_s2 = 0.002;
      m.reference_thrust_N = 20.0;
    }
  }
  const Model lagging = MakeModel(v);
  const Model nominal = MakeModel(BenchmarkVehicle());
  const Allocator allocator(nominal, AllocationMethod::PseudoInverse);
  PidPController a(nominal, PidPGains::Tuned(nominal)), b(nominal, PidPGains::Tuned(nominal));
  Environment current;
  current.current_ned_m_s = Vec3(0.15, -0.1, 0.0);
  const std::vector<BatchLaneResult> got =
      RunBatchClosedLoop(sc, {{&lagging, &a, &allocator, current, Vec12::Zero()},
                              {&nominal, &b, &allocator, current, Vec12::Zero()}});
  ASSERT_TRUE(got[0].ok) << got[0].reason;
  EXPECT_FALSE(got[0].vectorised);
  EXPECT_TRUE(got[1].vectorised);
  ClosedLoopScenario one = sc;
  one.environment = current;
  PidPController c(nominal, PidPGains::Tuned(nominal));
  const ClosedLoopResult want = RunClosedLoop(lagging, c, allocator, one);
  EXPECT_TRUE(test::Near(got[0].final_state, Vec12(want.states.col(want.samples() - 1)), 1e-12, 1e-12));
  EXPECT_TRUE(MetricsNear(got[0].metrics, ComputeMetrics(want, sc.control_period_s), 1e-12));
  EXPECT_GT(std::abs(got[0].metrics.position_iae - got[1].metrics.position_iae), 1e-3);
}

// A failing lane stops alone, with the time in its reason; the constrained allocator is not
// vectorised and runs per lane.
TEST(BatchClosedLoop, AFailingLaneStopsAloneWithItsReason) {
  ClosedLoopScenario sc = BookTaskScenario();
  sc.duration_s = 40.0;
  const Model nominal = MakeModel(BenchmarkVehicle());
  const Allocator allocator(nominal, AllocationMethod::PseudoInverse);
  const Allocator constrained(nominal, AllocationMethod::Constrained);
  PdGravityGains wild;
  wild.kp = Vec6::Constant(std::numeric_limits<double>::max());  // Kp e overflows at once: e(0) = 2 m

  PidPController good1(nominal, PidPGains::Tuned(nominal));
  PdGravityController bad_vec(nominal, wild);
  NanAfter20s bad_lane;
  PidPController good2(nominal, PidPGains::Tuned(nominal));
  Environment still;
  Vec12 moving = Vec12::Zero();
  moving(6) = 0.1;
  const std::vector<BatchLane> lanes = {{&nominal, &good1, &allocator, still, Vec12::Zero()},
                                        {&nominal, &bad_vec, &allocator, still, moving},
                                        {&nominal, &bad_lane, &allocator, still, Vec12::Zero()},
                                        {&nominal, &good2, &constrained, still, Vec12::Zero()}};
  const std::vector<BatchLaneResult> got = RunBatchClosedLoop(sc, lanes);
  EXPECT_TRUE(got[0].ok) << got[0].reason;
  EXPECT_TRUE(got[0].vectorised);
  ASSERT_FALSE(got[1].ok);
  EXPECT_NE(got[1].reason.find("non-finite wrench at t = 0 s"), std::string::npos) << got[1].reason;
  ASSERT_FALSE(got[2].ok);
  EXPECT_NE(got[2].reason.find("non-finite wrench at t = 20 s"), std::string::npos) << got[2].reason;
  EXPECT_TRUE(got[3].ok) << got[3].reason;
  EXPECT_FALSE(got[3].vectorised);
  // The survivors are unaffected: lane 0 as if alone.
  const BatchLaneResult alone = RunBatchClosedLoop(sc, {lanes[0]})[0];
  EXPECT_EQ(std::memcmp(alone.final_state.data(), got[0].final_state.data(), sizeof(double) * 12), 0);
}

TEST(BatchClosedLoop, RefusesWhatDoesNotBatch) {
  const Model nominal = MakeModel(BenchmarkVehicle());
  const Allocator allocator(nominal, AllocationMethod::PseudoInverse);
  PidPController c(nominal, PidPGains::Tuned(nominal));
  ClosedLoopScenario sc = BookTaskScenario();
  sc.faults.push_back(ThrusterFault{});
  EXPECT_THROW(
      {
        try {
          RunBatchClosedLoop(sc, {{&nominal, &c, &allocator, {}, Vec12::Zero()}});
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("thruster faults"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  sc = BookTaskScenario();
  sc.noise_std(0) = 0.01;
  EXPECT_EQ(UnbatchableScenario(sc), "measurement noise");
  EXPECT_THROW(RunBatchClosedLoop(BookTaskScenario(), {{&nominal, nullptr, &allocator, {}, Vec12::Zero()}}),
               InputError);
}

}  // namespace
}  // namespace rovbench
