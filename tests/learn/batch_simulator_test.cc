#include "rovbench/learn/batch_simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/sim/integrator.h"
#include "rovbench/sim/plant.h"
#include "test_util.h"

// Counts the heap allocations of the calls under test: every operator new of libstdc++ and every
// Eigen allocation goes through malloc, which an executable may interpose on glibc. Not under the
// sanitizers, which interpose malloc themselves.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define ROVBENCH_COUNT_MALLOC 0
#else
#define ROVBENCH_COUNT_MALLOC 1
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_mallocs{0};
}  // namespace
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
#endif

namespace rovbench {
namespace {

// Buffers for one Step of `sim`, with every optional output.
struct Buffers {
  explicit Buffers(const BatchSimulator& sim)
      : n(sim.num_envs()),
        d(sim.observation_dim()),
        obs(static_cast<std::size_t>(n * d)),
        final_obs(static_cast<std::size_t>(n * d), std::nan("")),
        reward(static_cast<std::size_t>(n)),
        ret(static_cast<std::size_t>(n), std::nan("")),
        terminated(new bool[static_cast<std::size_t>(n)]),
        truncated(new bool[static_cast<std::size_t>(n)]),
        length(static_cast<std::size_t>(n), -1),
        why(static_cast<std::size_t>(n), 255) {}
  ~Buffers() {
    delete[] terminated;
    delete[] truncated;
  }
  Buffers(const Buffers&) = delete;
  Buffers& operator=(const Buffers&) = delete;
  StepOutput Out() {
    return {obs.data(),       reward.data(), terminated,    truncated,
            final_obs.data(), ret.data(),    length.data(), why.data()};
  }
  Eigen::Map<const VecX> Obs(int e) const { return {obs.data() + e * d, d}; }
  Eigen::Map<const VecX> Final(int e) const { return {final_obs.data() + e * d, d}; }
  int n, d;
  std::vector<double> obs, final_obs, reward, ret;
  bool *terminated, *truncated;
  std::vector<int> length;
  std::vector<std::uint8_t> why;
};

// A fixed sequence of actions: smooth per env, some entries past +-1 (clipped), changing every step,
// at 0.3-1.8 rad/s: below the undamped roll mode of the benchmark ROV (about 7 rad/s).
std::vector<double> Actions(int n, int dim, int k, double amplitude = 0.7) {
  std::vector<double> a(static_cast<std::size_t>(n * dim));
  for (int e = 0; e < n; ++e)
    for (int j = 0; j < dim; ++j)
      a[static_cast<std::size_t>(e * dim + j)] =
          amplitude * std::sin(0.003 * k * (j + 1) + 0.7 * e + j) + (j == e % dim ? 0.6 : 0.0);
  return a;
}

BatchSimulatorOptions Basic(int n) {
  BatchSimulatorOptions o;
  o.num_envs = n;
  o.max_episode_steps = 100000;
  o.distance_limit_m = std::numeric_limits<double>::infinity();
  o.tilt_limit_rad = 1.5;  // the benchmark ROV has no roll damping: the test actions rock it
  return o;
}

// The scalar path for one env: Plant + Rk4Integrator with the commands the action asks for, mapped
// here independently of the simulator (the documented mapping).
Vec12 ScalarRun(const BatchSimulatorOptions& o, const BatchSimulator& sim, int env, int steps,
                std::vector<Vec12>* path) {
  const Model model = MakeModel(o.vehicle);
  Plant plant(model, o.environment);
  OdeState x = plant.InitialState(Vec12::Zero());
  Rk4Integrator<> rk4;
  const Allocator alloc(model, AllocationMethod::PseudoInverse);
  const int n = model.vehicle.thruster_count();
  for (int k = 0; k < steps; ++k) {
    const std::vector<double> a = Actions(o.num_envs, sim.action_dim(), k);
    VecX u(n);
    if (o.action == ActionKind::Wrench) {
      Vec6 tau;
      for (int j = 0; j < 6; ++j)
        tau(j) = std::clamp(a[static_cast<std::size_t>(env * 6 + j)], -1.0, 1.0) * sim.wrench_scale()(j);
      u = alloc.Allocate(tau).command_V;
    } else {
      for (int i = 0; i < n; ++i) {
        const double c = std::clamp(a[static_cast<std::size_t>(env * n + i)], -1.0, 1.0);
        u(i) = c >= 0 ? c * model.vehicle.command_max_V(i) : -c * model.vehicle.command_min_V(i);
      }
    }
    plant.HoldCommands(u);
    rk4.Step(plant, x, k * o.control_period_s, o.control_period_s);
    path->push_back(Eigen::Map<const Vec12>(x.data()));
  }
  return path->back();
}

TEST(BatchSimulator, EachLaneFollowsTheScalarPlantAndRk4) {
  // Both action kinds, in a current with a body disturbance, 3000 steps (30 s) of changing actions.
  // Tolerance 1e-12 of the state's size: the batched plant agrees with the scalar one to about 1e-16
  // per step (vector sin/cos, operation order; tests/sim/batch_plant_test.cc bounds 300 s at 1e-12),
  // and the wrench here is the same T F_T u to the last bit or two. Measured: 2e-15 to 2e-14.
  for (ActionKind kind : {ActionKind::Wrench, ActionKind::Thrusters}) {
    BatchSimulatorOptions o = Basic(5);
    o.action = kind;
    o.environment.current_ned_m_s = Vec3(0.15, -0.1, 0.02);
    o.environment.disturbance.kind = Disturbance::Kind::Constant;
    o.environment.disturbance.constant << 3, -2, 1, 0.2, -0.1, 0.5;
    BatchSimulator sim(o);
    Buffers b(sim);
    sim.Reset(std::nullopt, b.obs.data());
    constexpr int kSteps = 3000;
    std::vector<std::vector<Vec12>> batch(5);
    for (int k = 0; k < kSteps; ++k) {
      const std::vector<double> a = Actions(5, sim.action_dim(), k);
      sim.Step(a.data(), b.Out());
      for (int e = 0; e < 5; ++e) {
        ASSERT_FALSE(b.terminated[e] || b.truncated[e]) << "step " << k << " env " << e;
        batch[static_cast<std::size_t>(e)].push_back(b.Obs(e));
      }
    }
    for (int e : {0, 3}) {
      std::vector<Vec12> path;
      ScalarRun(o, sim, e, kSteps, &path);
      double worst = 0.0, size = 0.0;
      for (int k = 0; k < kSteps; ++k) {
        worst = std::max(worst, (batch[static_cast<std::size_t>(e)][static_cast<std::size_t>(k)] -
                                 path[static_cast<std::size_t>(k)])
                                    .cwiseAbs()
                                    .maxCoeff());
        size = std::max(size, path[static_cast<std::size_t>(k)].cwiseAbs().maxCoeff());
      }
      EXPECT_LE(worst, 1e-12 * size) << ActionKindName(kind) << " env " << e << ": worst " << worst;
      EXPECT_GT(size, 0.5) << "the actions moved the vehicle";
    }
  }
}

TEST(BatchSimulator, TheSameSeedGivesTheSameObservationsBitForBit) {
  // Uncertainty, noise and random starts: everything the seed drives.
  BatchSimulatorOptions o = Basic(6);
  o.task = LearningTask::StationKeeping;
  o.observation = ObservationKind::NoisyState;
  o.uncertainty = DefaultUncertainty();
  o.max_episode_steps = 40;
  o.seed = 11;
  BatchSimulator a(o), b(o);
  o.seed = 12;
  BatchSimulator c(o);
  Buffers ba(a), bb(b), bc(c);
  a.Reset(std::nullopt, ba.obs.data());
  b.Reset(std::nullopt, bb.obs.data());
  c.Reset(std::nullopt, bc.obs.data());
  EXPECT_NE(ba.obs, bc.obs) << "another seed draws other starts";
  for (int k = 0; k < 100; ++k) {  // across two autoresets
    const std::vector<double> act = Actions(6, 6, k);
    a.Step(act.data(), ba.Out());
    b.Step(act.data(), bb.Out());
    ASSERT_EQ(ba.obs, bb.obs) << "step " << k;
    ASSERT_EQ(ba.reward, bb.reward) << "step " << k;
  }
  EXPECT_EQ(a.episode_index(0), 2);
  // Reset with a seed starts over as a new simulator with that seed would.
  std::vector<double> again(ba.obs.size()), fresh(ba.obs.size());
  a.Reset(12, again.data());
  c.Reset(12, fresh.data());
  BatchSimulatorOptions o12 = o;
  BatchSimulator d(o12);
  std::vector<double> first(ba.obs.size());
  d.Reset(std::nullopt, first.data());
  EXPECT_EQ(again, first);
  EXPECT_EQ(fresh, first);
}

TEST(BatchSimulator, AnEnvsEpisodesDoNotDependOnTheNumberOfEnvs) {
  // Env 2 in a batch of 3 and in a batch of 11 (other pack positions, other padding), with the same
  // actions, through autoresets: bit for bit, as the batched plant's lanes are.
  BatchSimulatorOptions o = Basic(3);
  o.task = LearningTask::StationKeeping;
  o.observation = ObservationKind::NoisyState;
  o.uncertainty = DefaultUncertainty();
  o.max_episode_steps = 30;
  o.seed = 5;
  BatchSimulator small(o);
  o.num_envs = 11;
  BatchSimulator large(o);
  Buffers bs(small), bl(large);
  small.Reset(std::nullopt, bs.obs.data());
  large.Reset(std::nullopt, bl.obs.data());
  for (int k = 0; k < 75; ++k) {
    ASSERT_EQ(VecX(bs.Obs(2)), VecX(bl.Obs(2))) << "step " << k;
    std::vector<double> as = Actions(3, 6, k), al = Actions(11, 6, k);
    std::copy(as.begin() + 12, as.begin() + 18, al.begin() + 12);
    small.Step(as.data(), bs.Out());
    large.Step(al.data(), bl.Out());
    ASSERT_EQ(bs.reward[2], bl.reward[2]) << "step " << k;
  }
  EXPECT_EQ(small.drawn_values(2), large.drawn_values(2));
  EXPECT_NE(large.drawn_values(2), large.drawn_values(3));
}

TEST(BatchSimulator, SameStepAutoresetHandsOverTheFinalObservation) {
  BatchSimulatorOptions o = Basic(4);
  o.task = LearningTask::StationKeeping;
  o.max_episode_steps = 5;
  o.seed = 3;
  BatchSimulator sim(o);
  o.autoreset = false;
  BatchSimulator manual(o);
  Buffers b(sim), m(manual);
  sim.Reset(std::nullopt, b.obs.data());
  manual.Reset(std::nullopt, m.obs.data());
  std::vector<double> returns(4, 0.0);
  for (int k = 0; k < 5; ++k) {
    const std::vector<double> a = Actions(4, 6, k);
    sim.Step(a.data(), b.Out());
    manual.Step(a.data(), m.Out());
    for (int e = 0; e < 4; ++e) {
      returns[static_cast<std::size_t>(e)] += b.reward[static_cast<std::size_t>(e)];
      EXPECT_EQ(b.truncated[e], k == 4);
      EXPECT_FALSE(b.terminated[e]);
    }
  }
  for (int e = 0; e < 4; ++e) {
    // The final observation is what the episode ended in; the observation is the next one's first.
    EXPECT_EQ(VecX(b.Final(e)), VecX(m.Obs(e))) << "env " << e;
    EXPECT_EQ(b.length[static_cast<std::size_t>(e)], 5);
    EXPECT_DOUBLE_EQ(b.ret[static_cast<std::size_t>(e)], returns[static_cast<std::size_t>(e)]);
    EXPECT_EQ(b.why[static_cast<std::size_t>(e)], 0);
    EXPECT_EQ(sim.episode_index(e), 1);
    EXPECT_EQ(sim.episode_step(e), 0);
    // Episode 1 starts at rest at the pose plus the offset drawn from its documented seed.
    std::mt19937_64 rng(SampleSeed(BatchSimulator::EpisodeSeed(3, e, 1), 1));
    Vec12 x0 = Vec12::Zero();
    for (int i = 0; i < 6; ++i)
      x0(i) = o.station_keeping.initial_offset(i) * (2.0 * OpenUnitInterval(rng()) - 1.0);
    EXPECT_EQ(VecX(b.Obs(e)), VecX(x0)) << "env " << e;
  }
  // Without autoreset, the ended env waits for Reset, which starts its episode 1: the same start.
  const std::vector<double> a = Actions(4, 6, 5);
  EXPECT_THROW(manual.Step(a.data(), m.Out()), InputError);
  manual.Reset(std::nullopt, m.obs.data());
  EXPECT_EQ(m.obs, b.obs);
}

TEST(BatchSimulator, TiltTerminatesWithThePenalty) {
  // A full roll moment against the restoring moment: the benchmark ROV heels to about 0.2 rad and
  // rolls on undamped (no roll damping), so a 0.1 rad limit ends the episode within a second.
  BatchSimulatorOptions o = Basic(2);
  o.tilt_limit_rad = 0.1;
  o.reward.termination_penalty = 500.0;
  BatchSimulator sim(o);
  Buffers b(sim);
  sim.Reset(std::nullopt, b.obs.data());
  std::vector<double> a(12, 0.0);
  a[3] = 1.0;  // env 0: K; env 1 does nothing
  int ended = -1;
  for (int k = 0; k < 200 && ended < 0; ++k) {
    sim.Step(a.data(), b.Out());
    EXPECT_FALSE(b.terminated[1]);
    if (b.terminated[0]) {
      ended = k;
      EXPECT_EQ(b.why[0], static_cast<std::uint8_t>(Termination::Tilt));
      EXPECT_GT(std::abs(b.Final(0)(3)), 0.1);
      EXPECT_LT(b.reward[0], -500.0);
      EXPECT_GT(b.reward[0], -501.0);
      EXPECT_EQ(VecX(b.Obs(0)), VecX(Vec12::Zero())) << "the next episode starts at rest at the origin";
    } else {
      EXPECT_LE(std::abs(b.Obs(0)(3)), 0.1) << "step " << k;
      EXPECT_GT(b.reward[0], -1.0);
    }
  }
  EXPECT_GT(ended, 5);
  EXPECT_LT(ended, 100);
}

TEST(BatchSimulator, DistanceAndPlantFailureTerminate) {
  BatchSimulatorOptions o = Basic(1);
  o.distance_limit_m = 2.0;  // the book's target is 2.83 m away
  BatchSimulator far(o);
  Buffers b(far);
  far.Reset(std::nullopt, b.obs.data());
  const std::vector<double> a(6, 0.0);
  far.Step(a.data(), b.Out());
  EXPECT_TRUE(b.terminated[0]);
  EXPECT_EQ(b.why[0], static_cast<std::uint8_t>(Termination::Distance));

  // Pitching up fast from near pi/2 (the uncertainty's initial state, spread 0): the lane reaches the
  // Euler singularity within a step or two, before the tilt limit is looked at.
  BatchSimulatorOptions f = Basic(2);
  f.tilt_limit_rad = 1.5;
  for (const auto& [name, centre] :
       {std::pair{"initial_state.theta", 1.55}, std::pair{"initial_state.q", 3.0}}) {
    Distribution d;
    d.spread_kind = SpreadKind::Absolute;
    d.centre = centre;
    f.uncertainty.parameters.push_back({name, d, ""});
  }
  BatchSimulator fail(f);
  Buffers c(fail);
  fail.Reset(std::nullopt, c.obs.data());
  const std::vector<double> z(12, 0.0);
  fail.Step(z.data(), c.Out());
  ASSERT_TRUE(c.terminated[0]);
  EXPECT_EQ(c.why[0], static_cast<std::uint8_t>(Termination::PlantFailure));
  EXPECT_NE(fail.last_failure(0).find("Euler kinematics singular"), std::string::npos)
      << fail.last_failure(0);
  EXPECT_TRUE(VecX(c.Final(0)).allFinite());
}

TEST(BatchSimulator, RewardIsTheDocumentedCost) {
  // The reward recomputed from the state (State observation) and the action, by the formula of
  // docs/learning.md; 1e-12 relative covers the different order of the additions.
  for (LearningTask task : {LearningTask::Setpoint, LearningTask::Waypoints}) {
    BatchSimulatorOptions o = Basic(3);
    o.task = task;
    o.reward.position = 1.3;
    o.reward.attitude = Vec3(0.5, 0.7, 2.0);
    o.reward.velocity << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
    o.reward.action = 0.05;
    o.tilt_limit_rad = 0.3;  // some episodes end by tilt: the penalty is part of the formula
    o.max_episode_steps = 400;
    BatchSimulator sim(o);
    Buffers b(sim);
    sim.Reset(std::nullopt, b.obs.data());
    int terminations = 0;
    for (int k = 0; k < 1000; ++k) {
      const std::vector<double> a = Actions(3, 6, k, 1.2);
      std::vector<int> before;
      for (int e = 0; e < 3; ++e) before.push_back(sim.waypoint_index(e));
      sim.Step(a.data(), b.Out());
      for (int e = 0; e < 3; ++e) {
        const bool ended = b.terminated[e] || b.truncated[e];
        terminations += b.terminated[e];
        // An ended episode's state is its final observation; its target the one it ended with.
        const VecX x = ended ? VecX(b.Final(e)) : VecX(b.Obs(e));
        int wp = sim.waypoint_index(e);
        if (ended && task == LearningTask::Waypoints) {
          // The autoreset went back to the first waypoint: apply the rule to the ended episode's
          // last step here (advance once within the acceptance radius, never past the last).
          wp = before[static_cast<std::size_t>(e)];
          const std::vector<Vec6>& w = o.waypoints.poses;
          if ((w[static_cast<std::size_t>(wp)].head<3>() - x.head<3>()).norm() <
                  o.waypoints.acceptance_radius_m &&
              wp + 1 < static_cast<int>(w.size()))
            ++wp;
        }
        const Vec6 t =
            task == LearningTask::Waypoints ? o.waypoints.poses[static_cast<std::size_t>(wp)] : sim.target(e);
        double d = (t.head<3>() - x.head<3>()).norm();
        if (task == LearningTask::Waypoints) {
          const std::vector<Vec6>& w = o.waypoints.poses;
          for (std::size_t j = static_cast<std::size_t>(wp) + 1; j < w.size(); ++j)
            d += (w[j].head<3>() - w[j - 1].head<3>()).norm();
        }
        double cost = o.reward.position * d * d;
        for (int i = 0; i < 3; ++i)
          cost += o.reward.attitude(i) * std::pow(WrapAngle(t(3 + i) - x(3 + i)), 2);
        for (int j = 0; j < 6; ++j) cost += o.reward.velocity(j) * x(6 + j) * x(6 + j);
        for (int j = 0; j < 6; ++j)
          cost +=
              o.reward.action * std::pow(std::clamp(a[static_cast<std::size_t>(e * 6 + j)], -1.0, 1.0), 2);
        const double expected =
            -o.control_period_s * cost - (b.terminated[e] ? o.reward.termination_penalty : 0.0);
        ASSERT_NEAR(b.reward[static_cast<std::size_t>(e)], expected, 1e-12 * std::abs(expected))
            << LearningTaskName(task) << " step " << k << " env " << e;
      }
    }
    EXPECT_GT(terminations, 0) << LearningTaskName(task) << ": the penalty was exercised";
  }
}

TEST(BatchSimulator, ErrorObservationsAndWaypointsFollowTheCourse) {
  // A body-frame PD on the error observation flies the default course: the observation is checked
  // against R^T (p_d - p) from the true state, and the waypoint index and distance to go advance.
  // Tolerances: 1e-12 m for the rotated error (a few metres times the rounding of a 3x3 product
  // with other operation orders), 1e-15 rad for the wrapped angles (one subtraction each).
  BatchSimulatorOptions o = Basic(2);
  o.task = LearningTask::Waypoints;
  o.observation = ObservationKind::Error;
  BatchSimulatorOptions os = o;
  os.observation = ObservationKind::State;
  BatchSimulator sim(o), truth(os);
  ASSERT_EQ(sim.observation_dim(), 13);
  Buffers b(sim), t(truth);
  sim.Reset(std::nullopt, b.obs.data());
  truth.Reset(std::nullopt, t.obs.data());
  EXPECT_NEAR(b.Obs(0)(12), 1.0 + 10.0, 1e-12) << "1 m down to the first waypoint, then 10 m of legs";
  std::vector<double> a(12);
  double last_to_go = b.Obs(0)(12);
  int advanced = 0;
  for (int k = 0; k < 6000; ++k) {
    for (int e = 0; e < 2; ++e) {
      const VecX y = b.Obs(e);
      for (int j = 0; j < 6; ++j) a[static_cast<std::size_t>(e * 6 + j)] = 0.5 * y(j) - 1.0 * y(6 + j);
    }
    sim.Step(a.data(), b.Out());
    truth.Step(a.data(), t.Out());
    const VecX x = t.Obs(0), y = b.Obs(0);
    const Vec6 p = sim.target(0);
    const Vec3 body =
        RotationBodyToNed<double>(Vec3(x(3), x(4), x(5))).transpose() * (p.head<3>() - x.head<3>());
    ASSERT_TRUE(test::Near(y.head<3>(), body, 1e-12)) << "step " << k;
    for (int i = 0; i < 3; ++i) ASSERT_NEAR(y(3 + i), WrapAngle(p(3 + i) - x(3 + i)), 1e-15);
    ASSERT_EQ(VecX(y.segment<6>(6)), VecX(x.tail<6>()));
    if (y(12) < last_to_go - 0.5) ++advanced, last_to_go = y(12);
  }
  EXPECT_EQ(sim.waypoint_index(0), 3) << "reached the last waypoint";
  EXPECT_LT(b.Obs(0)(12), 0.3);
  EXPECT_GE(advanced, 10);
}

TEST(BatchSimulator, WrenchScaleIsTheLargestUnclippedPureWrench) {
  // +-s e_j through the library's Allocator: delivered as asked (to 1e-9 of s: the round trip
  // through the pseudo-inverse loses a few ulps of the 100 V commands), with a thruster on its limit.
  const BatchSimulator sim(Basic(1));
  const Model model = MakeModel(BenchmarkVehicle());
  const Allocator alloc(model, AllocationMethod::PseudoInverse);
  for (int j = 0; j < 6; ++j) {
    const double s = sim.wrench_scale()(j);
    EXPECT_GT(s, 1.0) << "DOF " << j;
    for (double sign : {1.0, -1.0}) {
      const AllocationResult r = alloc.Allocate(sign * s * Vec6::Unit(j));
      EXPECT_TRUE(test::Near(r.delivered, sign * s * Vec6::Unit(j), 1e-9 * s)) << "DOF " << j;
      EXPECT_NEAR(r.command_V.cwiseAbs().maxCoeff(), 100.0, 1e-9) << "a thruster on its limit";
    }
  }
}

TEST(BatchSimulator, NonFiniteActionsAreRefusedBeforeAnythingSteps) {
  BatchSimulatorOptions o = Basic(4);
  BatchSimulator sim(o), reference(o);
  Buffers b(sim), r(reference);
  sim.Reset(std::nullopt, b.obs.data());
  reference.Reset(std::nullopt, r.obs.data());
  std::vector<double> a = Actions(4, 6, 0);
  a[2 * 6 + 4] = std::nan("");
  try {
    sim.Step(a.data(), b.Out());
    ADD_FAILURE() << "a NaN action was stepped";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("actions[2][4]"), std::string::npos) << m;
    EXPECT_NE(m.find("env 2"), std::string::npos) << m;
    EXPECT_NE(m.find("M (pitch)"), std::string::npos) << m;
  }
  a[2 * 6 + 4] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(sim.Step(a.data(), b.Out()), InputError);
  const std::vector<double> good = Actions(4, 6, 0);
  sim.Step(good.data(), b.Out());
  reference.Step(good.data(), r.Out());
  EXPECT_EQ(b.obs, r.obs) << "the refused calls changed nothing";
}

TEST(BatchSimulator, BadOptionsAndCallsAreNamed) {
  auto message = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  BatchSimulatorOptions o;
  o.num_envs = 0;
  EXPECT_NE(message([&] { BatchSimulator s(o); }).find("num_envs"), std::string::npos);
  o = BatchSimulatorOptions{};
  o.tilt_limit_rad = 2.0;
  EXPECT_NE(message([&] { BatchSimulator s(o); }).find("tilt_limit_rad"), std::string::npos);
  o = BatchSimulatorOptions{};
  o.control_period_s = 0.0;
  EXPECT_NE(message([&] { BatchSimulator s(o); }).find("control_period_s"), std::string::npos);
  o = BatchSimulatorOptions{};
  o.reward.velocity(2) = -1.0;
  EXPECT_NE(message([&] { BatchSimulator s(o); }).find("reward.velocity[2]"), std::string::npos);
  o = BatchSimulatorOptions{};
  o.task = LearningTask::Waypoints;
  o.waypoints.poses.clear();
  EXPECT_NE(message([&] { BatchSimulator s(o); }).find("waypoints"), std::string::npos);
  o = BatchSimulatorOptions{};
  o.vehicle.thruster_models.assign(6, ThrusterModel{});
  o.vehicle.thruster_models[0].kind = ThrusterModel::Kind::FirstOrder;
  o.vehicle.thruster_models[0].time_constant_s = 0.2;
  EXPECT_NE(message([&] { BatchSimulator s(o); }).find("thruster dynamics: the environments take ideal thrusters"),
            std::string::npos);
  o = BatchSimulatorOptions{};
  o.uncertainty.parameters.push_back({"tether.length_m", Distribution{}, ""});
  EXPECT_NE(message([&] { BatchSimulator s(o); }).find("tether"), std::string::npos);
  EXPECT_THROW(ParseLearningTask("hover"), InputError);
  EXPECT_EQ(ParseObservationKind("noisy_state"), ObservationKind::NoisyState);
  BatchSimulator s(BatchSimulatorOptions{});
  Buffers b(s);
  const std::vector<double> a(6, 0.0);
  EXPECT_NE(message([&] { s.Step(a.data(), b.Out()); }).find("Step before Reset"), std::string::npos);
}

TEST(BatchSimulator, StepAllocatesNothing) {
#if !ROVBENCH_COUNT_MALLOC
  GTEST_SKIP() << "the sanitizers own malloc";
#else
  // Both action kinds and every observation, with autoresets (no uncertainty: nothing to draw).
  for (ActionKind act : {ActionKind::Wrench, ActionKind::Thrusters}) {
    for (ObservationKind obs :
         {ObservationKind::State, ObservationKind::NoisyState, ObservationKind::Error}) {
      BatchSimulatorOptions o = Basic(19);
      o.task = LearningTask::Waypoints;
      o.action = act;
      o.observation = obs;
      o.max_episode_steps = 7;
      BatchSimulator sim(o);
      Buffers b(sim);
      sim.Reset(std::nullopt, b.obs.data());
      const std::vector<double> a = Actions(19, sim.action_dim(), 1, 1.5);
      g_mallocs = 0;
      g_counting = true;
      for (int k = 0; k < 20; ++k) sim.Step(a.data(), b.Out());
      g_counting = false;
      EXPECT_EQ(g_mallocs.load(), 0) << ActionKindName(act) << ", " << ObservationKindName(obs);
      EXPECT_EQ(sim.episode_index(0), 2);
    }
  }
#endif
}

}  // namespace
}  // namespace rovbench
