// The app layer that the command line and the Python module share: a scenario file first, then
// the request's fields over it; the book's task by default; which controller a name means; and
// messages that name the field as the front end spells it.
#include "rovbench/app/requests.h"

#include <gtest/gtest.h>

#include <fstream>

#include "rovbench/common/errors.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::Contains;
using test::ErrorOf;

const ArgNames kPython{[](const std::string& f) { return "run_closed_loop: " + f; }, "run_closed_loop"};

std::string Write(const test::TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.Path(name);
  std::ofstream(path) << text;
  return path;
}

TEST(AppRequests, DefaultIsTheBookTaskOnTheBenchmark) {
  const auto s = BuildClosedLoopSetup(ClosedLoopRequest{}, kPython);
  EXPECT_EQ(s->vehicle_source, "built-in vehicle");
  EXPECT_TRUE(s->warnings.empty());
  EXPECT_EQ(s->file.scenario.reference.final_pose(), BookTaskSetpoint());
  EXPECT_EQ(s->file.scenario.duration_s, BookTaskScenario().duration_s);
  EXPECT_TRUE(Contains(s->task, "to x 2, y 2, z 0 m"));
}

TEST(AppRequests, RequestFieldsOverrideTheFile) {
  test::TempDir dir;
  const std::string file = Write(dir, "task.yaml",
                                 "duration_s: 20\ncontrol_period_s: 0.02\ncurrent_ned_m_s: [0.1, 0, 0]\n"
                                 "reference:\n  setpoint: {x: 1}\n"
                                 "allocation: {method: weighted, weights: [1, 1, 2, 2, 1, 1]}\n"
                                 "controllers:\n  - {type: pid-p, preset: book, label: mine}\n");
  ClosedLoopRequest r;
  r.scenario_file = file;
  r.duration_s = 5.0;
  r.allocation = AllocationMethod::PseudoInverse;
  r.plant_solver = SolverKind::Dopri5;
  const auto s = BuildClosedLoopSetup(r, kPython);
  EXPECT_EQ(s->file.scenario.duration_s, 5.0);         // the request
  EXPECT_EQ(s->file.scenario.control_period_s, 0.02);  // the file
  EXPECT_EQ(s->file.scenario.environment.current_ned_m_s(0), 0.1);
  EXPECT_EQ(s->file.allocation, AllocationMethod::PseudoInverse);
  EXPECT_EQ(s->file.allocation_weights.size(), 0);  // the file's weights go with its method
  EXPECT_EQ(s->file.scenario.plant_solver.kind, SolverKind::Dopri5);
  EXPECT_EQ(s->file.scenario.reference.final_pose()(0), 1.0);

  // A label of the file's controllers is that spec; a type is a type.
  const ControllerSpec mine = ResolveController(s->file, "mine", "", kPython);
  EXPECT_EQ(mine.preset, "book");
  EXPECT_TRUE(Contains(ErrorOf([&] { ResolveController(s->file, "mine", "tuned", kPython); }),
                       "run_closed_loop: preset: 'mine' names a controller of the scenario file"));
  EXPECT_EQ(ResolveController(s->file, "fuzzy", "", kPython).type, "fuzzy");
  EXPECT_TRUE(Contains(ErrorOf([&] { ResolveController(s->file, "nonesuch", "", kPython); }),
                       "run_closed_loop: controller: "));
}

TEST(AppRequests, TargetsAndWaypointsExcludeEachOther) {
  ClosedLoopRequest r;
  r.waypoints = std::vector<Waypoint>{{(Vec6() << 1, 0, 0, 0, 0, 0).finished(), 0.0}};
  r.target = Vec6::Zero();
  EXPECT_TRUE(Contains(ErrorOf([&] { BuildClosedLoopSetup(r, kPython); }), "run_closed_loop: waypoints: "));
  r.target.reset();
  EXPECT_EQ(BuildClosedLoopSetup(r, kPython)->file.scenario.reference.kind(), "waypoints");
  // `decoupled` alone flies the book's final pose by the manoeuvre.
  ClosedLoopRequest d;
  d.decoupled = true;
  const auto s = BuildClosedLoopSetup(d, kPython);
  EXPECT_EQ(s->file.scenario.reference.final_pose(), BookTaskSetpoint());
  EXPECT_NE(s->file.scenario.reference.kind(), "setpoint");
}

TEST(AppRequests, BadFieldsAreNamedAsTheFrontEndSpellsThem) {
  ClosedLoopRequest r;
  r.allocation_weights = VecX::Ones(3);
  EXPECT_TRUE(Contains(ErrorOf([&] { BuildClosedLoopSetup(r, kPython); }),
                       "run_closed_loop: allocation_weights: 3 weights given, the vehicle has 6 thrusters"));
  ClosedLoopRequest p;
  p.plant_substeps = 0;
  EXPECT_TRUE(
      Contains(ErrorOf([&] { BuildClosedLoopSetup(p, kPython); }), "run_closed_loop: plant_substeps"));

  const ArgNames cli{[](const std::string& f) { return f == "voltages" ? std::string("--voltages") : f; },
                     "command line"};
  SimulateRequest s;
  s.voltages = VecX::Ones(4);
  EXPECT_TRUE(Contains(ErrorOf([&] { BuildSimulation(s, cli); }),
                       "--voltages: 4 values given, the vehicle 'chin2020_benchmark' has 6 thrusters"));
  s.voltages = VecX::Ones(6);
  s.duration_s = -1.0;
  EXPECT_TRUE(Contains(ErrorOf([&] { BuildSimulation(s, cli); }), "command line: duration_s"));
}

TEST(AppRequests, SimulationDefaultsAndOverrides) {
  SimulateRequest r;
  r.duration_s = 2.0;
  r.solver = SolverKind::Rk4;
  r.rk4_step_s = 0.005;
  const SimulateSetup s = BuildSimulation(r, ArgNames{});
  EXPECT_EQ(s.scenario.inputs.At(0.0), VecX::Zero(6));  // no inputs given: thrusters off
  EXPECT_EQ(s.scenario.solver.kind, SolverKind::Rk4);
  EXPECT_EQ(s.scenario.solver.rk4_step_s, 0.005);
  EXPECT_EQ(s.scenario.duration_s, 2.0);
  InputSchedule sched = InputSchedule::Constant(VecX::Ones(6));
  r.inputs = sched;
  r.voltages = VecX::Ones(6);
  EXPECT_TRUE(Contains(ErrorOf([&] { BuildSimulation(r, ArgNames{}); }), "voltages: "));
}

TEST(AppRequests, VehicleWarningsReachTheSetup) {
  VehicleRequest v;
  v.vehicle = BenchmarkVehicle();
  v.vehicle->weight_N *= 1.01;
  v.source = "my rov";
  ClosedLoopRequest r;
  r.vehicle = v;
  const auto s = BuildClosedLoopSetup(r, kPython);
  ASSERT_EQ(s->warnings.size(), 1u);
  EXPECT_TRUE(Contains(s->warnings[0], "my rov: weight_N"));
}

TEST(AppRequests, GainsReplaceOrJoin) {
  ControllerSpec spec;
  spec.type = "pid-p";
  SetControllerGain(&spec, "outer_kp", VecX::Constant(1, 5.0));
  SetControllerGain(&spec, "outer_kp", VecX::Constant(1, 7.0));
  ASSERT_EQ(spec.gains.size(), 1u);
  EXPECT_EQ(spec.gains[0].second(0), 7.0);
  EXPECT_THROW(SetControllerGain(&spec, "no_such_gain", VecX::Ones(1)), InputError);
}

TEST(AppRequests, EnumeratedNames) {
  EXPECT_EQ(ParseInterpolation("linear", "x"), InputSchedule::Interpolation::Linear);
  EXPECT_TRUE(
      Contains(ErrorOf([] { ParseInterpolation("cubic", "simulate"); }), "simulate: interpolation 'cubic'"));
  EXPECT_EQ(ParseSolverKind("rk4"), SolverKind::Rk4);
  EXPECT_THROW(ParseSolverKind("euler"), InputError);
  const SensorSuite quiet = ParseSensorNoise("none", 1.0, "noise");
  const SensorSuite loud = ParseSensorNoise("book", 2.0, "noise");
  const SensorSuite book = NoisyBookSensors();
  ASSERT_EQ(loud.channels.size(), book.channels.size());
  for (std::size_t i = 0; i < book.channels.size(); ++i) {
    EXPECT_EQ(loud.channels[i].noise_std, 2.0 * book.channels[i].noise_std);
    EXPECT_EQ(quiet.channels[i].noise_std, 0.0);
  }
  EXPECT_TRUE(Contains(ErrorOf([] { ParseSensorNoise("loud", 1.0, "--noise"); }), "--noise: 'loud'"));
  EXPECT_THROW(ParseSensorNoise("book", -1.0, "--noise"), InputError);
}

}  // namespace
}  // namespace rovbench
