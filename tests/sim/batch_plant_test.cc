#include "rovbench/sim/batch_plant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"
#include "sim/batch_test_util.h"
#include "test_util.h"

namespace rovbench {
namespace {

struct LaneSetup {
  Model model;
  Environment env;
  Vec12 x0 = Vec12::Zero();
  std::vector<VecX> commands;  // one per 10 s segment
};

std::vector<LaneSetup> Lanes(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<LaneSetup> lanes;
  for (int b = 0; b < n; ++b) {
    LaneSetup l{MakeModel(b == 0 ? BenchmarkVehicle() : test::RandomVehicle(rng)), {}, Vec12::Zero(), {}};
    l.env.current_ned_m_s = b % 3 == 0 ? Vec3::Zero() : Vec3(0.3 * u(rng), 0.3 * u(rng), 0.05 * u(rng));
    if (b % 4 == 1) {
      l.env.disturbance.kind = Disturbance::Kind::Constant;
      l.env.disturbance.constant << 5 * u(rng), 5 * u(rng), 3 * u(rng), 0.5 * u(rng), 0.5 * u(rng), u(rng);
    }
    for (int i = 3; i < 6; ++i) l.x0(i) = 0.2 * u(rng);
    for (int i = 6; i < 12; ++i) l.x0(i) = 0.1 * u(rng);
    for (int k = 0; k < 30; ++k) {
      VecX c(6);
      for (int j = 0; j < 6; ++j) c(j) = (k % 7 == 3 ? 120.0 : 20.0) * u(rng);  // some past the 100 V limit
      l.commands.push_back(c);
    }
    lanes.push_back(std::move(l));
  }
  return lanes;
}

// 300 s: commands held for 10 s each, RK4 at 0.01 s.
constexpr int kSegments = 30, kStepsPerSegment = 1000;
constexpr double kH = 0.01;

// A batch of the lanes, each at its initial state.
BatchPlant MakeBatch(const std::vector<LaneSetup>& lanes) {
  std::vector<Model> models;
  std::vector<Environment> envs;
  for (const LaneSetup& l : lanes) {
    models.push_back(l.model);
    envs.push_back(l.env);
  }
  BatchPlant p(models, envs);
  for (int b = 0; b < p.size(); ++b) p.SetState(b, lanes[static_cast<std::size_t>(b)].x0);
  return p;
}

std::vector<Vec12> RunBatch(const std::vector<LaneSetup>& lanes) {
  BatchPlant p = MakeBatch(lanes);
  for (int k = 0; k < kSegments; ++k) {
    for (int b = 0; b < p.size(); ++b) p.HoldCommands(b, lanes[static_cast<std::size_t>(b)].commands[k]);
    p.Step(k * kStepsPerSegment * kH, kH, kStepsPerSegment);
  }
  std::vector<Vec12> out;
  for (int b = 0; b < p.size(); ++b) {
    EXPECT_FALSE(p.failed(b)) << p.failure(b);
    out.push_back(p.State(b));
  }
  return out;
}

Vec12 RunScalar(const LaneSetup& l) {
  Plant plant(l.model, l.env);
  OdeState x = plant.InitialState(l.x0);
  Rk4Integrator<> rk4;
  for (int k = 0; k < kSegments; ++k) {
    plant.HoldCommands(l.commands[k]);
    rk4.Steps(plant, x, k * kStepsPerSegment * kH, kH, kStepsPerSegment);
  }
  return Eigen::Map<const Vec12>(x.data());
}

class BatchPlantIsa : public test::BatchIsaTest {};

TEST_P(BatchPlantIsa, EveryLaneFollowsTheScalarPlantOver300s) {
  ASSERT_EQ(BatchPlant::InstructionSet(), GetParam());
  // The benchmark ROV and 10 random vehicles, with currents, disturbances and saturating commands.
  // Tolerance 1e-12 of the state's size: the vector sin/cos and the operation order differ from the
  // scalar plant's in the last bit of a step (about 1e-16), and 30,000 steps of this damped system
  // keep the difference below 1e-12 (measured: about 1e-14).
  const std::vector<LaneSetup> lanes = Lanes(11, 7);
  const std::vector<Vec12> batch = RunBatch(lanes);
  double worst = 0.0;
  for (std::size_t b = 0; b < lanes.size(); ++b) {
    const Vec12 ref = RunScalar(lanes[b]);
    const double scale = std::max(1.0, ref.cwiseAbs().maxCoeff());
    const double err = (batch[b] - ref).cwiseAbs().maxCoeff() / scale;
    worst = std::max(worst, err);
    EXPECT_LE(err, 1e-12) << "lane " << b << ": " << batch[b].transpose() << "\nscalar " << ref.transpose();
    // The run went somewhere: the lane moved and rotated.
    EXPECT_GT(ref.head<3>().norm(), 0.5) << b;
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST_P(BatchPlantIsa, ALaneDoesNotDependOnTheBatchSizeOrItsPosition) {
  const std::vector<LaneSetup> lanes = Lanes(17, 11);
  const std::vector<Vec12> all = RunBatch(lanes);
  // Lane 5 alone, and lane 5 first in a batch of 3 of the others reversed.
  const std::vector<Vec12> alone = RunBatch({lanes[5]});
  const std::vector<Vec12> moved = RunBatch({lanes[5], lanes[16], lanes[9]});
  EXPECT_EQ(alone[0], all[5]);  // bit for bit
  EXPECT_EQ(moved[0], all[5]);
  EXPECT_EQ(moved[1], all[16]);
  EXPECT_EQ(moved[2], all[9]);
}

// Thruster models on some lanes (model/thruster.h): first-order lags with and without a rate limit,
// propellers, static maps with a dead zone and reverse ratio, a tabulated curve; mixed with ideal
// lanes. Each lane follows the scalar Plant, thruster states included, to the same 1e-12 as above;
// an ideal lane gives the same bits whether or not its batch has thruster dynamics.
Vehicle WithThrusters(int variant) {
  Vehicle v = BenchmarkVehicle();
  v.thruster_models.assign(6, ThrusterModel{});
  for (int j = 0; j < 6; ++j) {
    ThrusterModel& m = v.thruster_models[static_cast<std::size_t>(j)];
    switch ((j + variant) % 5) {
      case 0:
        m.kind = ThrusterModel::Kind::FirstOrder;
        m.time_constant_s = 0.15 + 0.05 * variant;
        break;
      case 1:
        m.kind = ThrusterModel::Kind::FirstOrder;
        m.time_constant_s = 0.3;
        m.rate_limit_N_s = 20.0;
        break;
      case 2:
        m.kind = ThrusterModel::Kind::Propeller;
        m.time_constant_s = 0.2;
        m.thrust_coefficient_N_s2 = 0.002;
        m.reference_thrust_N = 20.0;
        break;
      case 3:
        m.dead_zone_V = 3.0;
        m.reverse_ratio = 0.7;
        break;
      default:
        m.curve_V = {-100.0, -10.0, 0.0, 10.0, 100.0};
        m.curve_N = {-35.0, -4.0, 0.0, 5.0, 45.0};
        break;
    }
  }
  return v;
}

TEST_P(BatchPlantIsa, ThrusterDynamicsFollowTheScalarPlantOver300s) {
  std::vector<LaneSetup> lanes = Lanes(9, 3);
  for (int b = 1; b < 9; b += 2) lanes[static_cast<std::size_t>(b)].model = MakeModel(WithThrusters(b));
  BatchPlant p = MakeBatch(lanes);
  std::vector<Plant> plants;
  plants.reserve(lanes.size());  // a Plant is not moved once made (it points into itself)
  std::vector<OdeState> xs;
  for (const LaneSetup& l : lanes) {
    plants.emplace_back(l.model, l.env);
    xs.push_back(plants.back().InitialState(l.x0));
  }
  // One integrator per lane: odeint's steppers size their scratch for the first state they see.
  std::vector<Rk4Integrator<>> rk4(lanes.size());
  for (int k = 0; k < kSegments; ++k) {
    for (std::size_t b = 0; b < lanes.size(); ++b) {
      p.HoldCommands(static_cast<int>(b), lanes[b].commands[static_cast<std::size_t>(k)]);
      plants[b].HoldCommands(lanes[b].commands[static_cast<std::size_t>(k)]);
      rk4[b].Steps(plants[b], xs[b], k * kStepsPerSegment * kH, kH, kStepsPerSegment);
    }
    p.Step(k * kStepsPerSegment * kH, kH, kStepsPerSegment);
  }
  for (std::size_t b = 0; b < lanes.size(); ++b) {
    ASSERT_FALSE(p.failed(static_cast<int>(b))) << p.failure(static_cast<int>(b));
    const Vec12 ref = Eigen::Map<const Vec12>(xs[b].data());
    const double scale = std::max(1.0, ref.cwiseAbs().maxCoeff());
    EXPECT_LE((p.State(static_cast<int>(b)) - ref).cwiseAbs().maxCoeff() / scale, 1e-12) << "lane " << b;
    if (b % 2 == 1) {
      // The thruster states, in Plant's order (one per thruster with a state).
      const VecX s = p.ThrusterStates(static_cast<int>(b));
      int e = 12;
      for (int j = 0; j < 6; ++j) {
        if (!lanes[b].model.vehicle.thruster_models[static_cast<std::size_t>(j)].HasState()) continue;
        const double want = xs[b][static_cast<std::size_t>(e++)];
        EXPECT_NEAR(s(j), want, 1e-12 * std::max(1.0, std::abs(want))) << "lane " << b << ", thruster " << j;
      }
      EXPECT_EQ(e, static_cast<int>(xs[b].size()));
    }
  }
  // The lags matter: a lane with thrusters differs from the same vehicle without them.
  LaneSetup plain = lanes[1];
  plain.model = MakeModel(BenchmarkVehicle());
  EXPECT_GT((RunBatch({plain})[0] - p.State(1)).norm(), 1e-3);
  // Ideal lanes are the same bits in a batch with thruster dynamics as without.
  EXPECT_EQ(RunBatch({lanes[0]})[0], p.State(0));
  EXPECT_EQ(RunBatch({lanes[2], lanes[4]})[1], p.State(4));
}

INSTANTIATE_TEST_SUITE_P(Isa, BatchPlantIsa, ::testing::Values("avx512f", "avx2", "sse2"));

TEST(BatchPlant, ALaneThatFailsStopsAloneWithItsTime) {
  std::vector<LaneSetup> lanes = Lanes(3, 3);
  lanes[1].x0.setZero();
  lanes[1].x0(4) = 1.5;   // pitch near pi/2 ...
  lanes[1].x0(10) = 2.0;  // ... and pitching up fast
  BatchPlant p = MakeBatch(lanes);
  p.Step(0.0, kH, 200);
  EXPECT_TRUE(p.failed(1));
  EXPECT_NE(p.failure(1).find("Euler kinematics singular at t = "), std::string::npos) << p.failure(1);
  EXPECT_LT(std::abs(std::cos(p.State(1)(4))), 1.0);  // kept its last good state (finite)
  EXPECT_TRUE(p.State(1).allFinite());
  EXPECT_FALSE(p.failed(0)) << p.failure(0);
  EXPECT_FALSE(p.failed(2)) << p.failure(2);
}

TEST(BatchPlant, OptionsThatDoNotBatchAreRefusedByName) {
  const Model book = MakeModel(BenchmarkVehicle());
  Environment tether;
  tether.tether = TetherParameters{};
  try {
    BatchPlant({book, book}, {Environment{}, tether});
    ADD_FAILURE() << "a tether was batched";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lane 1: a tether does not batch"), std::string::npos) << e.what();
  }
  Environment sinus;
  sinus.disturbance.kind = Disturbance::Kind::Sinusoid;
  EXPECT_NE(UnbatchableOption(book, sinus).find("not constant"), std::string::npos);
  Vehicle dyn = BenchmarkVehicle();
  dyn.thruster_models.assign(6, ThrusterModel{});
  dyn.thruster_models[0].kind = ThrusterModel::Kind::FirstOrder;
  dyn.thruster_models[0].time_constant_s = 0.2;
  EXPECT_EQ(UnbatchableOption(MakeModel(dyn), Environment{}), "");  // thruster dynamics batch
  EXPECT_EQ(UnbatchableOption(book, Environment{}), "");
  // A lane with thruster dynamics cannot join a batch built without them.
  BatchPlant ideal({book, book}, {Environment{}, Environment{}});
  EXPECT_THROW(ideal.Replace(1, MakeModel(dyn), Environment{}), InputError);
  EXPECT_THROW(BatchPlant({}, {}), InputError);
  EXPECT_THROW(BatchPlant({book}, {}), InputError);
  BatchPlant p({book}, {Environment{}});
  EXPECT_THROW(p.HoldCommands(0, VecX::Zero(4)), InputError);
  EXPECT_THROW(p.Step(0.0, -0.01, 1), InputError);
}

TEST(BatchPlant, ReportsTheInstructionSetItRunsOn) {
  const std::string isa = BatchPlant::InstructionSet();
  EXPECT_TRUE(isa == "avx512f" || isa == "avx2" || isa == "sse2") << isa;
  EXPECT_EQ(BatchPlant::LaneWidth(), isa == "avx512f" ? 8 : isa == "avx2" ? 4 : 2);
  setenv("ROVBENCH_SIMD", "sse2", 1);
  EXPECT_EQ(BatchPlant::InstructionSet(), "sse2");
  setenv("ROVBENCH_SIMD", "neon", 1);
  EXPECT_THROW(BatchPlant::InstructionSet(), InputError);
  unsetenv("ROVBENCH_SIMD");
}

}  // namespace
}  // namespace rovbench
