// `rovbench experiment` and `rovbench identify` run as a user runs them: a simulated tank test, the
// identification of its record, and the vehicle patch that every --vehicle flag then accepts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fmt/format.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "rovbench/io/identification_data.h"
#include "rovbench/io/vehicle_yaml.h"
#include "run_cli.h"

namespace fs = std::filesystem;

namespace rovbench {
namespace {

using test::CmdResult;

CmdResult Rovbench(const std::string& args) { return test::RunCli(args); }

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool Contains(const std::string& text, const std::string& fragment) {
  return text.find(fragment) != std::string::npos;
}

double Rel(double value, double truth) { return std::abs(value - truth) / std::abs(truth); }

// A pure heave force on the benchmark: T1 = T2 = a, T3 = T4 = 1 with a cos(45 deg) 0.3945 = 0.0355,
// so that the pitch moments of T1, T2 and T3, T4 cancel. The book's T3 = T4 alone also pitches the
// vehicle (q = -4 mrad/s after 8 s), which couples into heave and leaves 1e-5 in D_L33 (see the
// default-pattern check below): this pattern makes the one-DOF regression exact.
const std::string kPureHeave = "0.12726129648731271,0.12726129648731271,1,1,0,0";

class Identify : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("rovbench_identify_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
         "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    fs::create_directories(fs::path(Path(name)).parent_path());
    std::ofstream(Path(name)) << text;
    return Path(name);
  }
  int FileCount() const {
    return static_cast<int>(
        std::distance(fs::recursive_directory_iterator(dir_), fs::recursive_directory_iterator()));
  }
  // Runs and requires success.
  std::string Ok(const std::string& args) const {
    const CmdResult r = Rovbench(args);
    EXPECT_EQ(r.status, 0) << args << "\n" << r.output;
    return r.output;
  }
  fs::path dir_;
};

TEST_F(Identify, HeaveNoiseFreeRoundTripGivesTheBuiltInVehicle) {
  const std::string out = Ok("experiment heave --pattern " + kPureHeave + " --out " + Path("heave.csv"));
  EXPECT_TRUE(Contains(out, "808 samples, 8.07 s")) << out;
  EXPECT_TRUE(Contains(out, "steady w     0.18102 m/s")) << out;
  const IdentificationData d = ReadIdentificationCsv(Path("heave.csv"));
  EXPECT_EQ(d.samples(), 808);
  EXPECT_EQ(d.channel_count(), 16);

  // The benchmark has D_Q33 = 273.8, so the comparison with its values is meaningful only for the
  // three-parameter model (--quadratic): noise-free, it is exact to rounding (measured 1e-15).
  const std::string id = Ok("identify heave --quadratic --data " + Path("heave.csv") + " --out " +
                            Path("est.yaml") + " --plot " + Path("heave.png"));
  EXPECT_TRUE(Contains(id, "added mass A33 [kg]")) << id;
  EXPECT_TRUE(Contains(id, "error %")) << id;
  EXPECT_GT(fs::file_size(Path("heave.png")), 10000u);
  const Vehicle truth = BenchmarkVehicle();
  const Vehicle est = LoadVehicle(Path("est.yaml"));
  EXPECT_LT(Rel(est.added_mass(2, 2), truth.added_mass(2, 2)), 1e-6);
  EXPECT_LT(Rel(est.linear_damping(2, 2), truth.linear_damping(2, 2)), 1e-6);
  EXPECT_LT(Rel(est.quadratic_damping(2, 2), truth.quadratic_damping(2, 2)), 1e-6);
  // Everything else is the base's, exactly.
  Vehicle copy = est;
  copy.added_mass(2, 2) = truth.added_mass(2, 2);
  copy.linear_damping(2, 2) = truth.linear_damping(2, 2);
  copy.quadratic_damping(2, 2) = truth.quadratic_damping(2, 2);
  EXPECT_EQ(VehicleToYaml(copy), VehicleToYaml(truth));
  const std::optional<VehiclePatch> patch = ReadVehiclePatch(Path("est.yaml"));
  ASSERT_TRUE(patch.has_value());
  EXPECT_EQ(patch->base, "built-in");

  // The patch applies wherever --vehicle is accepted: the book's Sect. 2.7 run gives its 0.1109 m/s.
  const std::string sim =
      Ok("simulate --vehicle " + Path("est.yaml") + " --voltages 0,0,2,2,0,0 --duration 300");
  EXPECT_TRUE(Contains(sim, "w 0.1109 m/s")) << sim;
  const std::string show = Ok("vehicle show --vehicle " + Path("est.yaml"));
  EXPECT_EQ(show, VehicleToYaml(est));

  // The book's two-parameter model on the same record absorbs D_Q33 into D_L33 (docs/identification.md):
  // 51 N s/m here, nine times the vehicle's 5.682; the patch then holds D_Q33 = 0, its model.
  const std::string lin = Ok("identify heave --data " + Path("heave.csv") + " --out " + Path("lin.yaml"));
  EXPECT_TRUE(Contains(lin, "absorbs")) << lin;
  const Vehicle l = LoadVehicle(Path("lin.yaml"));
  EXPECT_GT(l.linear_damping(2, 2), 5.0 * truth.linear_damping(2, 2));
  EXPECT_EQ(l.quadratic_damping(2, 2), 0.0);

  // RLS with forgetting (the book's Fig. 3.21 settings) reaches the same model on noise-free data.
  const std::string rls = Ok("identify heave --quadratic --lambda 0.95 --data " + Path("heave.csv") +
                             " --out " + Path("rls.yaml"));
  EXPECT_TRUE(Contains(rls, "recursive least squares")) << rls;
  const Vehicle r = LoadVehicle(Path("rls.yaml"));
  EXPECT_LT(Rel(r.added_mass(2, 2), truth.added_mass(2, 2)), 1e-4);

  // The book's own thrusters (T3 = T4): the pitch they excite costs 1e-5 (measured 1e-6 on A33,
  // 9e-6 on D_L33).
  Ok("experiment heave --quiet --out " + Path("book.csv"));
  Ok("identify heave --quiet --quadratic --data " + Path("book.csv") + " --out " + Path("book.yaml"));
  const Vehicle b = LoadVehicle(Path("book.yaml"));
  EXPECT_LT(Rel(b.added_mass(2, 2), truth.added_mass(2, 2)), 1e-4);
  EXPECT_LT(Rel(b.linear_damping(2, 2), truth.linear_damping(2, 2)), 1e-4);
  EXPECT_LT(Rel(b.quadratic_damping(2, 2), truth.quadratic_damping(2, 2)), 1e-4);
}

TEST_F(Identify, YawSteadyStateAndSineRegressionRecoverTheYawModel) {
  // Three runs of 20 s in one file, 1 s apart in time; identify splits them at the gaps.
  const std::string out =
      Ok("experiment yaw-steady --commands 1.3,2,2.7 --duration 20 --out " + Path("steady.csv"));
  EXPECT_TRUE(Contains(out, "3 runs")) << out;
  const std::string id = Ok("identify yaw --data " + Path("steady.csv") + " --out " + Path("y.yaml") +
                            " --plot " + Path("y.png"));
  EXPECT_TRUE(Contains(id, "steady-state fit")) << id;
  EXPECT_TRUE(Contains(id, "run  3: N   4.02839 N m")) << id;
  EXPECT_GT(fs::file_size(Path("y.png")), 10000u);
  // N_rr to 1e-4 (measured 1e-6; what remains is the roll ripple, docs/model.md, erratum 11). The vehicle's
  // N_r is 0: the estimate, -3e-6, is clipped to 0 in the patch (a negative damping adds energy).
  const Vehicle truth = BenchmarkVehicle();
  const Vehicle y = LoadVehicle(Path("y.yaml"));
  EXPECT_LT(Rel(y.quadratic_damping(5, 5), truth.quadratic_damping(5, 5)), 1e-4);
  EXPECT_GE(y.linear_damping(5, 5), 0.0);
  EXPECT_LT(y.linear_damping(5, 5), 1e-4);

  // The sine record: the full regression of Eq. 3.24 gives the total inertia I_z + A66 = 6.993.
  Ok("experiment yaw-sine --quiet --out " + Path("sine.csv"));
  const std::string s = Ok("identify yaw --data " + Path("sine.csv") + " --out " + Path("s.yaml"));
  EXPECT_TRUE(Contains(s, "full regression")) << s;
  EXPECT_TRUE(Contains(s, "sine-test shortcut")) << s;
  const Vehicle sv = LoadVehicle(Path("s.yaml"));
  EXPECT_LT(Rel(sv.added_mass(5, 5), truth.added_mass(5, 5)), 1e-4);
  EXPECT_LT(Rel(sv.quadratic_damping(5, 5), truth.quadratic_damping(5, 5)), 1e-4);
}

TEST_F(Identify, FreeDecayFitsDampingAndWithASpringTheAddedMass) {
  // Heave released at 0.3 m/s, no spring: the added mass is held at the vehicle's, the damping fitted.
  Ok("experiment free-decay --quiet --out " + Path("w.csv"));
  const std::string id = Ok("identify free-decay --data " + Path("w.csv") + " --out " + Path("w.yaml") +
                            " --plot " + Path("w.png"));
  EXPECT_TRUE(Contains(id, "held")) << id;
  const Vehicle truth = BenchmarkVehicle();
  const Vehicle w = LoadVehicle(Path("w.yaml"));
  EXPECT_LT(Rel(w.linear_damping(2, 2), truth.linear_damping(2, 2)), 1e-6);
  EXPECT_LT(Rel(w.quadratic_damping(2, 2), truth.quadratic_damping(2, 2)), 1e-6);
  EXPECT_GT(fs::file_size(Path("w.png")), 10000u);

  // Roll has a spring of its own, the restoring moment z_b B = 292.1 N m/rad: the natural frequency
  // then gives the added inertia (measured 1e-5 off: sin(phi) against phi at 4 mrad).
  Ok("experiment free-decay --quiet --dof p --velocity 0.05 --out " + Path("p.csv"));
  const std::string p =
      Ok("identify free-decay --dof p --data " + Path("p.csv") + " --out " + Path("p.yaml"));
  EXPECT_TRUE(Contains(p, "k = 292.093 N m/rad")) << p;
  const Vehicle pv = LoadVehicle(Path("p.yaml"));
  EXPECT_LT(Rel(pv.added_mass(3, 3), truth.added_mass(3, 3)), 1e-4);

  // Surge needs a displacement the book's instruments lack: the experiment records the rig's x.
  Ok("experiment free-decay --quiet --dof u --out " + Path("u.csv"));
  EXPECT_TRUE(ReadIdentificationCsv(Path("u.csv")).HasChannel("x"));
  Ok("identify free-decay --quiet --dof u --data " + Path("u.csv") + " --out " + Path("u.yaml"));
  EXPECT_LT(Rel(LoadVehicle(Path("u.yaml")).quadratic_damping(0, 0), truth.quadratic_damping(0, 0)), 1e-6);
}

TEST_F(Identify, DragFromACfdTable) {
  // Points on the benchmark's surge law 105.3 v^2 + 3.221 v (Fig. 3.9, Table 3.4).
  const std::string table = Write("surge.csv",
                                  "# surge drag, Fig. 3.9\nspeed_m_s,force_N\n0.2,4.8562\n0.4,18.1364\n"
                                  "0.6,39.8406\n\n0.8,69.9688\n1.0,108.521\n");
  const std::string id =
      Ok("identify drag --dof u --data " + table + " --out " + Path("u.yaml") + " --plot " + Path("u.png"));
  EXPECT_TRUE(Contains(id, "R^2 1.000000")) << id;
  const Vehicle u = LoadVehicle(Path("u.yaml"));
  EXPECT_NEAR(u.quadratic_damping(0, 0), 105.3, 1e-9);
  EXPECT_NEAR(u.linear_damping(0, 0), 3.221, 1e-9);
  EXPECT_GT(fs::file_size(Path("u.png")), 10000u);
  // Table 3.5's yaw moments with the quadratic-only law of Fig. 3.10: N_rr = 6.058 (docs/model.md: 6.06).
  const std::string yaw = Write("yaw.csv", "speed_rad_s,moment_N_m\n0.1,0.067\n0.2,0.248\n0.3,0.542\n");
  const std::string q =
      Ok("identify drag --model quadratic --dof r --data " + yaw + " --out " + Path("r.yaml"));
  const Vehicle r = LoadVehicle(Path("r.yaml"));
  EXPECT_NEAR(r.quadratic_damping(5, 5), 0.05937 / 0.0098, 1e-9);
  EXPECT_EQ(r.linear_damping(5, 5), 0.0);
  // Without --dof there is nothing to compare against and no patch.
  EXPECT_TRUE(Contains(Ok("identify drag --data " + table), "no --dof"));
}

TEST_F(Identify, NoisyRecordsAreReproducibleWithASeed) {
  const std::string base = "experiment heave --quiet --noise book --pattern " + kPureHeave;
  Ok(base + " --seed 7 --out " + Path("a.csv"));
  Ok(base + " --seed 7 --out " + Path("b.csv"));
  Ok(base + " --seed 8 --out " + Path("c.csv"));
  EXPECT_EQ(ReadText(Path("a.csv")), ReadText(Path("b.csv")));
  EXPECT_NE(ReadText(Path("a.csv")), ReadText(Path("c.csv")));
  // --noise-scale 0 keeps the book's biases only: the DVL's w is the noise-free w + 2 mm/s.
  Ok(base + " --noise-scale 0 --out " + Path("bias.csv"));
  Ok("experiment heave --quiet --pattern " + kPureHeave + " --out " + Path("clean.csv"));
  const VecX wb = ReadIdentificationCsv(Path("bias.csv")).Channel("w");
  const VecX wc = ReadIdentificationCsv(Path("clean.csv")).Channel("w");
  EXPECT_NEAR((wb - wc).maxCoeff(), 0.002, 1e-15);
  EXPECT_NEAR((wb - wc).minCoeff(), 0.002, 1e-15);
  // The same record gives the same estimates, standard deviations included.
  const std::string one = Ok("identify heave --quadratic --data " + Path("a.csv"));
  const std::string two = Ok("identify heave --quadratic --data " + Path("b.csv"));
  EXPECT_EQ(one.substr(one.find("parameter")), two.substr(two.find("parameter")));
}

TEST_F(Identify, PatchesResolveTheirBaseAndIdentifyExtendsAGivenPatch) {
  // A vehicle file in a subdirectory, a patch beside it naming it relatively.
  std::string heavy = VehicleToYaml(BenchmarkVehicle());
  heavy.replace(heavy.find("mass_kg: 75"), 11, "mass_kg: 90");
  Write("vehicles/heavy.yaml", heavy);
  const std::string patch = Write("p/heavy_patch.yaml",
                                  "base: ../vehicles/heavy.yaml\nname: heavy-identified\npatch:\n"
                                  "  linear_damping_si: {w: 7.5}\n  added_mass_si:\n    r: 6\n");
  const Vehicle v = LoadVehicle(patch);
  EXPECT_EQ(v.name, "heavy-identified");
  EXPECT_EQ(v.mass_kg, 90.0);
  EXPECT_EQ(v.linear_damping(2, 2), 7.5);
  EXPECT_EQ(v.added_mass(5, 5), 6.0);
  EXPECT_EQ(v.quadratic_damping(2, 2), 273.8);
  Ok("simulate --vehicle " + patch + " --voltages 1,1,1,1,1,1 --duration 1");

  // identify with a patch as --vehicle writes one patch: the same base (relative to the new file's
  // directory), the old entries and the new ones.
  const std::string table = Write("t.csv", "speed_m_s,force_N\n0.1,1\n0.2,3\n0.4,9\n");
  fs::create_directories(Path("out"));
  Ok("identify drag --quiet --dof u --vehicle " + patch + " --data " + table + " --out " +
     Path("out/m.yaml"));
  const std::optional<VehiclePatch> m = ReadVehiclePatch(Path("out/m.yaml"));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->base, "../vehicles/heavy.yaml");
  EXPECT_EQ(m->name, "heavy-identified");
  EXPECT_EQ(m->linear_damping.at(2), 7.5);
  EXPECT_EQ(m->added_mass.at(5), 6.0);
  EXPECT_TRUE(m->quadratic_damping.count(0) == 1 && m->linear_damping.count(0) == 1);
  const Vehicle mv = LoadVehicle(Path("out/m.yaml"));
  EXPECT_EQ(mv.mass_kg, 90.0);
  EXPECT_EQ(mv.quadratic_damping(0, 0), m->quadratic_damping.at(0));
  // A plain vehicle file as --vehicle becomes the base.
  Ok("identify drag --quiet --dof u --vehicle " + Path("vehicles/heavy.yaml") + " --data " + table +
     " --out " + Path("plain.yaml"));
  EXPECT_EQ(ReadVehiclePatch(Path("plain.yaml"))->base, "vehicles/heavy.yaml");
}

struct BadCase {
  std::string args;
  std::string fragment;
};

TEST_F(Identify, BadPatchesExitWithStatus2AndNameFileLineAndKey) {
  Write("inner.yaml", "base: built-in\npatch: {}\n");
  // A base with surge-pitch coupling in M_A: each diagonal entry can pass on its own and the whole
  // mass matrix still fail, which is then reported at the patch key.
  Vehicle coupled = BenchmarkVehicle();
  coupled.added_mass(0, 4) = coupled.added_mass(4, 0) = 10.0;
  Write("coupled.yaml", VehicleToYaml(coupled));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"base: built-in\npatch:\n  added_mass_si: {x: 1}\n", ":3: patch.added_mass_si.x: unknown key"},
      {"base: built-in\npatch:\n  linear_damping_si:\n    w: -1\n",
       ":4: patch.linear_damping_si.w: -1 is negative"},
      {"base: built-in\npatch:\n  added_mass_si:\n    w: -80\n", ":4: patch.added_mass_si.w: -80 would make"},
      {"base: built-in\npatch:\n  quadratic_damping_si:\n    r: abc\n",
       ":4: patch.quadratic_damping_si.r: 'abc' is not a number"},
      {"base: built-in\npatch:\n  damping_si: {w: 1}\n", ":3: patch.damping_si: unknown key"},
      {"base: built-in\npatch: {}\ncolour: red\n", ":3: colour: unknown key"},
      {"base: built-in\n", "patch: missing key"},
      {"base: missing.yaml\npatch: {}\n", ":1: base: cannot load the base vehicle"},
      {"base: inner.yaml\npatch: {}\n", "is itself a vehicle patch"},
      {"base: built-in\npatch: [1, 2]\n", ":2: patch: expected a map of keys"},
      {"base: coupled.yaml\npatch:\n  added_mass_si:\n    u: -70\n",
       ":2: patch (applied to coupled.yaml): added_mass_si: the mass matrix M = M_RB + M_A is not positive"},
  };
  for (const auto& [text, fragment] : cases) {
    const std::string file = Write("bad.yaml", text);
    const CmdResult r = Rovbench("vehicle show --vehicle " + file);
    EXPECT_EQ(r.status, 2) << text << "\n" << r.output;
    EXPECT_TRUE(Contains(r.output, file + fragment) || Contains(r.output, fragment)) << text << "\n"
                                                                                     << r.output;
    EXPECT_TRUE(Contains(r.output, "bad.yaml")) << text << "\n" << r.output;
  }
}

TEST_F(Identify, BadFlagsAndFilesExitWithStatus2AndLeaveNoFile) {
  Ok("experiment heave --quiet --out " + Path("h.csv"));
  Ok("experiment yaw-steady --quiet --commands 1,2,3 --duration 5 --out " + Path("y.csv"));
  const std::string nocol = Write("nocol.csv", "t_s,u1_V,u2_V,u3_V,u4_V,u5_V,u6_V,w_m_s\n0,0,0,5,5,0,0,0\n");
  const std::string table = Write("t.csv", "speed_m_s,force_N\n0.1,1\n0.2,3\n0.4,9\n");
  const std::string badtable = Write("bt.csv", "v,F\n0.1,1\n");
  const std::string badrow = Write("br.csv", "speed_m_s,force_N\n0.1,1\n0.2,x\n");
  const std::string h = Path("h.csv"), out = " --out " + Path("new.csv");
  const std::vector<BadCase> cases = {
      {"experiment heave", "--out"},
      {"experiment heave --out " + Path("x.txt"), "--out: '" + Path("x.txt") + "' must end in .csv"},
      {"experiment heave --noise loud" + out, "--noise: 'loud'"},
      {"experiment heave --noise-scale 2" + out, "--noise-scale"},
      {"experiment heave --noise book --noise-scale -1" + out, "--noise-scale"},
      {"experiment heave --seed x" + out, "--seed"},
      {"experiment heave --force -1" + out, "total_force_N"},
      {"experiment heave --pattern 1,1" + out, "--pattern"},
      {"experiment heave --vehicle " + Path("missing.yaml") + out, "missing.yaml"},
      {"experiment yaw-steady --commands 1,x" + out, "--commands"},
      {"experiment free-decay --dof z" + out, "--dof: 'z'"},
      {"experiment free-decay --force 2" + out, "--force"},
      {"experiment tank" + out, "experiment: unknown kind 'tank' (expected heave, yaw-steady"},
      {"identify heave --data " + Path("missing.csv"), "missing.csv"},
      {"identify heave --data " + nocol, nocol + ":1: missing column az_m_s2"},
      {"identify heave --data " + h + " --lambda 1.5", "--lambda"},
      {"identify heave --data " + h + " --p0 1e6", "--p0: sets the RLS prior, give --lambda"},
      {"identify heave --data " + h + " --out " + Path("e.txt"), "--out"},
      {"identify heave --data " + h + " --plot " + Path("no/dir/p.png"), "--plot"},
      {"identify heave --data " + Path("y.csv"), "3 runs"},
      {"identify heave --data " + h + " --vehicle " + Path("missing.yaml"), "missing.yaml"},
      {"identify yaw --data " + Path("y.csv") + " --method magic", "--method"},
      {"identify yaw --data " + nocol, nocol + ":1: missing column r_rad_s"},
      {"identify drag --data " + badtable, badtable + ":1: expected the header"},
      {"identify drag --data " + badrow, badrow + ":3: column 2: 'x'"},
      {"identify drag --data " + table + " --out " + Path("d.yaml"), "--out: needs --dof"},
      {"identify drag --data " + table + " --dof r", "--dof: r is a rotation"},
      {"identify free-decay --data " + h, "the commands are not zero"},
      {"identify free-decay --data " + h + " --dof s", "--dof: 's'"},
      {"identify heave", "--data"},
      {"identify bogus --data " + h, "identify: unknown kind 'bogus'"},
  };
  const int before = FileCount();
  for (const BadCase& c : cases) {
    const CmdResult r = Rovbench(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_TRUE(Contains(r.output, c.fragment)) << c.args << "\n" << r.output;
  }
  EXPECT_EQ(FileCount(), before);  // nothing written, no temporary file left
}

TEST_F(Identify, AFailedFitExitsWithStatus1AndWritesNothing) {
  // A heave record in which the acceleration falls as the thrust pushes: alpha < 0, no positive
  // inertia, so the data do not describe the model (a RunError of HeaveFromTheta).
  std::string csv = "t_s,u1_V,u2_V,u3_V,u4_V,u5_V,u6_V,w_m_s,az_m_s2\n";
  for (int k = 0; k < 200; ++k) {
    const double t = 0.01 * k, w = 0.1 * (1.0 - std::exp(-t));
    csv += fmt::format("{},0,0,5,5,0,0,{},{}\n", t, w, -0.001 - 0.1 * w);
  }
  const std::string data = Write("odd.csv", csv);
  const CmdResult r =
      Rovbench("identify heave --data " + data + " --out " + Path("e.yaml") + " --plot " + Path("e.png"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_FALSE(fs::exists(Path("e.yaml")));
  EXPECT_FALSE(fs::exists(Path("e.png")));
  EXPECT_EQ(FileCount(), 1);
}

}  // namespace
}  // namespace rovbench
