// What the viewer is sent: every result format the CLI writes, read back; the thruster glyphs; the
// JSON the page parses.
#include "rovbench/web/viewer_data.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>

#include "rovbench/control/reference.h"
#include "rovbench/io/identification_data.h"
#include "rovbench/io/results.h"
#include "test_util.h"

namespace rovbench::web {
namespace {

using test::Contains;
using test::ErrorOf;
using test::Near;

SimulationResult MakeRun(int n_samples, int n_thrusters) {
  SimulationResult r;
  r.t = VecX::LinSpaced(n_samples, 0.0, 0.1 * (n_samples - 1));
  r.states = test::RandomMatrix(12, n_samples);
  r.commands = 50.0 * test::RandomMatrix(n_thrusters, n_samples);
  return r;
}

TEST(LoadViewerRun, ReadsAClosedLoopCsvWithItsReferenceAndTarget) {
  test::TempDir dir;
  const SimulationResult r = MakeRun(6, 6);
  MatX reference(6, 6);
  for (int k = 0; k < 6; ++k) reference.col(k) << 2, 2, 0, 0, 0, 0;
  reference(0, 0) = 0.0;  // moves at first, then rests at (2, 2)
  WriteResultCsv(r, dir.Path("cl.csv"), {"x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d"}, reference);
  const ViewerRun run = LoadViewerRun(dir.Path("cl.csv"));
  EXPECT_EQ(run.kind, "closed-loop");
  EXPECT_TRUE(Near(run.t, r.t, 0.0));
  EXPECT_TRUE(Near(run.states, r.states, 0.0));  // the CSV round-trips exactly (%.17g)
  EXPECT_TRUE(Near(run.commands, r.commands, 0.0));
  EXPECT_TRUE(Near(run.reference, reference, 0.0));
  ASSERT_EQ(run.targets.size(), 1u);
  EXPECT_TRUE(Near(run.targets[0], reference.col(5), 0.0));
}

TEST(LoadViewerRun, ReadsOpenLoopCsvAndMat) {
  test::TempDir dir;
  const SimulationResult r = MakeRun(5, 4);
  WriteResultCsv(r, dir.Path("ol.csv"));
  WriteResultMat(r, dir.Path("ol.mat"));
  for (const std::string name : {"ol.csv", "ol.mat"}) {
    const ViewerRun run = LoadViewerRun(dir.Path(name));
    EXPECT_EQ(run.kind, "open-loop") << name;
    EXPECT_EQ(run.reference.size(), 0) << name;
    EXPECT_TRUE(run.targets.empty()) << name;
    EXPECT_TRUE(Near(run.states, r.states, 0.0)) << name;
    EXPECT_TRUE(Near(run.commands, r.commands, 0.0)) << name;
  }
}

TEST(LoadViewerRun, ReadsAnExperimentsRecordWithTheChannelsItHas) {
  test::TempDir dir;
  IdentificationData d;
  d.t = VecX::LinSpaced(4, 0.0, 0.3);
  d.commands = MatX::Constant(2, 4, 5.0);
  d.channels = {"z", "w", "psi"};
  d.units = {"m", "m_s", "rad"};
  d.values = test::RandomMatrix(3, 4);
  WriteIdentificationCsv(d, dir.Path("exp.csv"));
  const ViewerRun run = LoadViewerRun(dir.Path("exp.csv"));
  EXPECT_EQ(run.kind, "experiment");
  EXPECT_TRUE(Near(run.states.row(2), d.values.row(0), 0.0));
  EXPECT_TRUE(Near(run.states.row(8), d.values.row(1), 0.0));
  EXPECT_TRUE(Near(run.states.row(5), d.values.row(2), 0.0));
  EXPECT_TRUE(run.states.row(0).isZero(0.0));
  EXPECT_TRUE(Near(run.commands, d.commands, 0.0));
}

TEST(LoadViewerRun, NamesTheFileAndLineOfAMalformedResult) {
  test::TempDir dir;
  const SimulationResult r = MakeRun(3, 6);
  WriteResultCsv(r, dir.Path("bad.csv"));
  {
    std::ofstream out(dir.Path("bad.csv"), std::ios::app);
    out << "0.3,1,2,3,4,5,6,7,8,9,10,11,oops,0,0,0,0,0,0\n";
  }
  const std::string e = ErrorOf([&] { LoadViewerRun(dir.Path("bad.csv")); });
  EXPECT_TRUE(Contains(e, "bad.csv"));
  EXPECT_TRUE(Contains(e, "bad.csv:5:"));  // the reader's FILE:LINE form
  EXPECT_TRUE(Contains(e, "'oops' is not a number"));
  std::ofstream(dir.Path("garbage.csv")) << "hello,world\n1,2\n";
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadViewerRun(dir.Path("garbage.csv")); }), "garbage.csv"));
  std::ofstream(dir.Path("notmat.mat")) << "not a MAT file";
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadViewerRun(dir.Path("notmat.mat")); }), "notmat.mat"));
  EXPECT_TRUE(
      Contains(ErrorOf([&] { LoadViewerRun(dir.Path("missing.csv")); }), "missing.csv: no such file"));
}

// The columns of a tether's K nodes, as the plant names them.
std::vector<std::string> TetherNames(int nodes) {
  std::vector<std::string> names;
  for (int k = 1; k <= nodes; ++k) {
    for (const char* c : {"x", "y", "z", "vx", "vy", "vz"})
      names.push_back("tether" + std::to_string(k) + "_" + c);
  }
  return names;
}

TEST(LoadViewerRun, ReadsTheActualThrustAndTheTetherNodes) {
  // The plant's extension states come first (a first-order thruster's state, a tether of two
  // nodes), then the reference, then each thruster's actual thrust: what `rovbench control` writes
  // for a tethered vehicle with thruster models.
  test::TempDir dir;
  SimulationResult r = MakeRun(5, 4);
  r.extension_names = {"thrust1_N"};
  for (const std::string& name : TetherNames(2)) r.extension_names.push_back(name);
  r.extension = test::RandomMatrix(13, 5);  // thrust1_N, then 2 x 6 tether states
  const std::vector<std::string> names = {"x_d",   "y_d",  "z_d",  "phi_d", "theta_d",
                                          "psi_d", "F1_N", "F2_N", "F3_N",  "F4_N"};
  const MatX extra = 40.0 * test::RandomMatrix(10, 5);
  WriteResultCsv(r, dir.Path("tether.csv"), names, extra);

  const ViewerRun run = LoadViewerRun(dir.Path("tether.csv"));
  EXPECT_EQ(run.kind, "closed-loop");
  EXPECT_TRUE(Near(run.commands, r.commands, 0.0));  // thrust1_N is not taken for a command
  EXPECT_TRUE(Near(run.thrust, extra.bottomRows(4), 0.0));
  ASSERT_EQ(run.tether.rows(), 6);
  EXPECT_TRUE(Near(run.tether.topRows(3), r.extension.middleRows(1, 3), 0.0));     // node 1: x, y, z
  EXPECT_TRUE(Near(run.tether.bottomRows(3), r.extension.middleRows(7, 3), 0.0));  // node 2

  const Vehicle v = BenchmarkVehicle();
  const nlohmann::json j = nlohmann::json::parse(ViewerRunJson(run, v));
  ASSERT_EQ(j["thrust"].size(), 4u);
  ASSERT_EQ(j["tether"].size(), 5u);  // one entry per sample
  for (int k = 0; k < 5; ++k) {
    for (int i = 0; i < 4; ++i) {
      // The file's thrust, not f_T * command.
      EXPECT_NEAR(j["thrust"][i][k].get<double>(), extra(6 + i, k),
                  5e-7 * std::abs(extra(6 + i, k)) + 1e-300);
    }
    ASSERT_EQ(j["tether"][k].size(), 2u);  // K nodes
    for (int node = 0; node < 2; ++node) {
      ASSERT_EQ(j["tether"][k][node].size(), 3u);
      for (int a = 0; a < 3; ++a) {
        const double want = r.extension(1 + 6 * node + a, k);
        EXPECT_NEAR(j["tether"][k][node][a].get<double>(), want, 5e-7 * std::abs(want) + 1e-300);
      }
    }
  }

  // Without those columns nothing changes: no thrust or tether read, f_T * command sent, no "tether".
  WriteResultCsv(MakeRun(5, 4), dir.Path("plain.csv"));
  const ViewerRun plain = LoadViewerRun(dir.Path("plain.csv"));
  EXPECT_EQ(plain.thrust.size(), 0);
  EXPECT_EQ(plain.tether.size(), 0);
  const nlohmann::json jp = nlohmann::json::parse(ViewerRunJson(plain, v));
  EXPECT_FALSE(jp.contains("tether"));
  // The JSON's numbers carry 7 significant digits (the bound used above), not an absolute 1e-6.
  const double want_thrust = v.thruster_gain * plain.commands(2, 3);
  EXPECT_NEAR(jp["thrust"][2][3].get<double>(), want_thrust, 5e-7 * std::abs(want_thrust) + 1e-300);
}

TEST(LoadViewerRun, NamesTheColumnOfAnIncompleteTetherOrThrust) {
  test::TempDir dir;
  const SimulationResult r = MakeRun(3, 4);
  const auto error_of = [&](const std::string& file, const std::vector<std::string>& names) {
    WriteResultCsv(r, dir.Path(file), names, MatX::Zero(static_cast<Eigen::Index>(names.size()), 3));
    return ErrorOf([&] { LoadViewerRun(dir.Path(file)); });
  };
  // tether1_x, tether1_y without tether1_z.
  const std::string no_z = error_of("no_z.csv", {"tether1_x", "tether1_y"});
  EXPECT_TRUE(Contains(no_z, "no_z.csv:1:"));
  EXPECT_TRUE(Contains(no_z, "'tether1_z'"));
  // Node 2 missing between 1 and 3.
  std::vector<std::string> gap = {"tether1_x", "tether1_y", "tether1_z",
                                  "tether3_x", "tether3_y", "tether3_z"};
  EXPECT_TRUE(Contains(error_of("gap.csv", gap), "'tether2_x'"));
  // Velocities on node 1, and on node 2 without vz.
  std::vector<std::string> half = TetherNames(2);
  half.pop_back();
  EXPECT_TRUE(Contains(error_of("half.csv", half), "'tether2_vz'"));
  EXPECT_TRUE(
      Contains(error_of("bad_part.csv", {"tether1_x", "tether1_y", "tether1_w"}), "column 20 'tether1_w'"));
  EXPECT_TRUE(Contains(error_of("twice.csv", {"tether1_x", "tether1_y", "tether1_z", "tether1_x"}),
                       "column 21 'tether1_x': repeats column 18"));
  // The thrust comes for every thruster or not at all, numbered within the file's thrusters.
  EXPECT_TRUE(Contains(error_of("f_missing.csv", {"F1_N", "F2_N", "F4_N"}), "'F3_N'"));
  EXPECT_TRUE(Contains(error_of("f_extra.csv", {"F1_N", "F2_N", "F3_N", "F4_N", "F5_N"}), "'F5_N'"));
}

TEST(RestingPoses, FindsTheWaypointsOfAPathThatStopsAtThem) {
  const Vec6 start = Vec6::Zero();
  std::vector<Waypoint> wps(3);
  wps[0].pose << 2, 0, 0, 0, 0, 0;
  wps[1].pose << 2, 2, 1, 0, 0, 1.0;
  wps[2].pose << 0, 0, 0, 0, 0, 0;
  for (auto& w : wps) w.hold_s = 2.0;
  const ReferenceTrajectory ref = ReferenceTrajectory::Waypoints(start, wps, {});
  const int n = static_cast<int>(ref.end_time_s() / 0.01) + 200;
  MatX sampled(6, n);
  for (int k = 0; k < n; ++k) sampled.col(k) = ref.At(0.01 * k).eta;
  const std::vector<Vec6> rest = RestingPoses(sampled);
  ASSERT_EQ(rest.size(), 3u);  // the path leaves the start at once, then holds at each waypoint
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(Near(rest[i], wps[i].pose, 1e-9)) << i;
}

TEST(ThrusterGlyphs, RecoverTheMountsOfAConsistentThrusterMatrix) {
  // Thrusters at r_i pushing along d_i with r_i perpendicular to d_i: T's columns are [d; r x d],
  // and the nearest point of the line of action is r_i itself.
  Vehicle v = BenchmarkVehicle();
  const std::vector<Vec3> r = {{0.4, 0.2, 0.0}, {0.4, -0.2, 0.0}, {0, 0.3, 0.1},
                               {0, -0.3, 0.1},  {-0.5, 0, 0.2},   {0.2, 0.1, 0}};
  const std::vector<Vec3> d = {{0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}};
  for (int i = 0; i < 6; ++i) {
    v.thruster_matrix.col(i).head<3>() = d[i];
    v.thruster_matrix.col(i).tail<3>() = r[i].cross(d[i]);
  }
  v.thruster_gain = 2.0;
  v.command_min_V = VecX::Constant(6, -80.0);
  v.command_max_V = VecX::Constant(6, 60.0);
  const std::vector<ThrusterGlyph> g = ThrusterGlyphs(v);
  ASSERT_EQ(g.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(Near(g[i].position_m, r[i], 1e-12)) << i;
    EXPECT_TRUE(Near(g[i].direction, d[i], 1e-12)) << i;
    EXPECT_DOUBLE_EQ(g[i].max_thrust_N, 160.0);
  }
}

TEST(ThrusterGlyphs, ReproduceEveryColumnsForceAndTheMomentsPerpendicularPart) {
  const Vehicle v = BenchmarkVehicle();
  const std::vector<ThrusterGlyph> g = ThrusterGlyphs(v);
  for (int i = 0; i < v.thruster_count(); ++i) {
    const Vec3 f = v.thruster_matrix.col(i).head<3>(), m = v.thruster_matrix.col(i).tail<3>();
    EXPECT_NEAR(g[i].direction.norm(), 1.0, 1e-12);
    EXPECT_TRUE(Near(g[i].direction * f.norm(), f, 1e-12)) << i;
    const Vec3 m_perp = m - m.dot(f) / f.squaredNorm() * f;
    EXPECT_TRUE(Near(Vec3(g[i].position_m.cross(f)), m_perp, 1e-12)) << i;
  }
}

TEST(ViewerJson, CarriesEverySampleToSevenDigitsAndTheThrust) {
  ViewerRun run;
  run.source = "/some/dir/run.csv";
  run.kind = "closed-loop";
  const SimulationResult r = MakeRun(7, 6);
  run.t = r.t;
  run.states = r.states;
  run.commands = r.commands;
  run.reference = test::RandomMatrix(6, 7);
  run.targets = {Vec6::Constant(2.0)};
  Vehicle v = BenchmarkVehicle();
  v.thruster_gain = 0.5;
  const nlohmann::json j = nlohmann::json::parse(ViewerRunJson(run, v));
  EXPECT_EQ(j["source"], "run.csv");
  EXPECT_EQ(j["kind"], "closed-loop");
  ASSERT_EQ(j["t"].size(), 7u);
  ASSERT_EQ(j["eta"].size(), 6u);
  ASSERT_EQ(j["u"].size(), 6u);
  for (int k = 0; k < 7; ++k) {
    // 7 significant digits: relative error below 5e-7 (plus round-off for values near zero).
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(j["eta"][i][k].get<double>(), r.states(i, k), 5e-7 * std::abs(r.states(i, k)) + 1e-300);
      EXPECT_NEAR(j["nu"][i][k].get<double>(), r.states(6 + i, k),
                  5e-7 * std::abs(r.states(6 + i, k)) + 1e-300);
      EXPECT_NEAR(j["thrust"][i][k].get<double>(), 0.5 * r.commands(i, k), 5e-7 * std::abs(r.commands(i, k)));
      EXPECT_NEAR(j["reference"][i][k].get<double>(), run.reference(i, k),
                  5e-7 * std::abs(run.reference(i, k)));
    }
  }
  EXPECT_EQ(j["targets"][0][0], 2.0);
  EXPECT_EQ(j["names"]["u"][5], "u6");
  EXPECT_FALSE(j.contains("tether"));
  run.reference.resize(0, 0);
  EXPECT_TRUE(nlohmann::json::parse(ViewerRunJson(run, v))["reference"].is_null());
}

TEST(ViewerJson, TheVehiclesFrameEnclosesItsThrustersAndBuoyancy) {
  const Vehicle v = BenchmarkVehicle();
  const nlohmann::json j = nlohmann::json::parse(VehicleJson(v));
  EXPECT_EQ(j["name"], v.name);
  ASSERT_EQ(j["thrusters"].size(), 6u);
  const auto& lo = j["frame_m"]["min"];
  const auto& hi = j["frame_m"]["max"];
  for (const auto& t : j["thrusters"]) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(lo[a].get<double>(), t["position_m"][a].get<double>() - 0.1 + 1e-12);
      EXPECT_GE(hi[a].get<double>(), t["position_m"][a].get<double>() + 0.1 - 1e-12);
    }
  }
  EXPECT_LE(lo[2].get<double>(), v.r_b_m(2) - 0.1 + 1e-12);
  EXPECT_GE(hi[0].get<double>() - lo[0].get<double>(), 0.8 - 1e-12);
}

}  // namespace
}  // namespace rovbench::web
