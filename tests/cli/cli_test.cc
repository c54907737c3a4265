// The rovbench command line, run as a user runs it: exit status, messages, files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "rovbench/io/results.h"
#include "rovbench/io/vehicle_yaml.h"
#include "run_cli.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace rovbench {
namespace {

using test::CmdResult;

CmdResult Rovbench(const std::string& args) { return test::RunCli(args); }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rovbench_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }
  int FileCount() const {
    return static_cast<int>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  fs::path dir_;
};

TEST_F(Cli, SimulateWritesCsvMatAndPlot) {
  const CmdResult r = Rovbench("simulate --voltages 0,0,2,2,0,0 --duration 300 --out " + Path("heave.csv") +
                               " --plot " + Path("heave.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("w 0.1109 m/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wall time"), std::string::npos);
  const SimulationResult res = ReadResultCsv(Path("heave.csv"));
  EXPECT_EQ(res.samples(), 3001);
  EXPECT_NEAR(res.states(8, 3000), 0.1109, 2e-4);
  EXPECT_EQ(res.commands(2, 10), 2.0);
  std::ifstream csv(Path("heave.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1,u2,u3,u4,u5,u6");
  EXPECT_GT(fs::file_size(Path("heave.png")), 10000u);
  const CmdResult m =
      Rovbench("simulate --voltages 0,0,2,2,0,0 --duration 10 --solver rk4 --step 0.01 --quiet --out " +
               Path("heave.mat"));
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_TRUE(m.output.empty()) << m.output;
  EXPECT_GT(fs::file_size(Path("heave.mat")), 1000u);
}

TEST_F(Cli, ScenarioFileAndFlagsOverrideIt) {
  const std::string sc =
      Write("s.yaml", "duration_s: 5\nsample_time_s: 0.5\ninputs: {constant_V: [5, 5, 0, 0, 0, 0]}\n");
  const CmdResult r = Rovbench("simulate --scenario " + sc + " --duration 2 --out " + Path("o.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  const SimulationResult res = ReadResultCsv(Path("o.csv"));
  EXPECT_EQ(res.samples(), 5);  // 0, 0.5, ..., 2
  EXPECT_EQ(res.commands(0, 0), 5.0);
}

TEST_F(Cli, VehicleShowLoadsBackAndMatchesTheShippedFile) {
  const CmdResult builtin = Rovbench("vehicle show");
  ASSERT_EQ(builtin.status, 0) << builtin.output;
  const Vehicle v = VehicleFromYaml(builtin.output, "show");
  EXPECT_TRUE(test::Near(v.thruster_matrix, BenchmarkVehicle().thruster_matrix, 0.0));
  const CmdResult shipped = Rovbench("vehicle show --vehicle " + std::string(ROVBENCH_SOURCE_DIR) +
                                     "/vehicles/chin2020_benchmark.yaml");
  ASSERT_EQ(shipped.status, 0) << shipped.output;
  EXPECT_EQ(shipped.output, builtin.output);
}

TEST_F(Cli, OtherVehicleFromFile) {
  std::string text = Rovbench("vehicle show").output;
  text.replace(text.find("mass_kg: 75"), 11, "mass_kg: 90");
  const std::string file = Write("heavy.yaml", text);
  const CmdResult r = Rovbench("simulate --vehicle " + file + " --voltages 1,1,1,1,1,1 --duration 1");
  EXPECT_EQ(r.status, 0) << r.output;
}

struct BadCase {
  std::string args;
  std::string fragment;
};

TEST_F(Cli, BadFlagsAndFilesExitWithStatus2AndSayWhat) {
  const std::string badveh = Write("bad.yaml", "name: x\nmass_kg: 75\nwingspan_m: 3\n");
  const std::string badsc = Write("bad_s.yaml", "duration_s: 10\ninputs: {constant_V: [1, 2]}\n");
  const std::vector<BadCase> cases = {
      {"simulate --duration abc", "--duration"},
      {"simulate --voltages 1,2,x,4,5,6", "--voltages: 'x' is not a finite number"},
      {"simulate --voltages 1,2,3", "3 values given"},
      {"simulate --solver euler", "--solver"},
      {"simulate --rtol -1", "solver.rtol"},
      {"simulate --initial 1,2,3", "--initial"},
      {"simulate --frobnicate", "frobnicate"},
      {"simulate --vehicle " + badveh, badveh + ":3: wingspan_m: unknown key"},
      {"simulate --vehicle " + Path("missing.yaml"), "missing.yaml: cannot open file"},
      {"simulate --scenario " + badsc, badsc + ":2: inputs.constant_V: expected 6 numbers"},
      {"simulate --out " + Path("o.txt"), "--out"},
      {"simulate --plot " + Path("o.jpg"), "--plot"},
      {"simulate --out " + Path("no/such/dir/o.csv") + " --duration 1", "cannot write"},
      {"bogus", "bogus"},
  };
  for (const BadCase& c : cases) {
    const CmdResult r = Rovbench(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_EQ(FileCount(), 2);  // only the two inputs: nothing was written
}

TEST_F(Cli, RunFailureExitsWithStatus1AndLeavesNoOutput) {
  std::string text = Rovbench("vehicle show").output;
  text.replace(text.find("gain_N_per_V: 1"), 15, "gain_N_per_V: 1e306");
  const std::string veh = Write("wild.yaml", text);
  const CmdResult r =
      Rovbench("simulate --vehicle " + veh + " --voltages 100,100,100,100,100,100 --duration 5 --out " +
               Path("o.csv") + " --plot " + Path("o.png"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("non-finite"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("t = "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Path("o.csv")));
  EXPECT_FALSE(fs::exists(Path("o.png")));
  EXPECT_EQ(FileCount(), 1);
}

// A write the system refuses is a failure of the run (exit 1) naming the path and the system's
// reason, not bad input. sysfs refuses to create files even for root, so the test needs no
// unprivileged user.
TEST_F(Cli, AWriteTheSystemRefusesExitsWithStatus1) {
  const CmdResult r = Rovbench("simulate --duration 1 --out /sys/rovbench_test.csv");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("/sys/rovbench_test.csv: cannot write: Permission denied"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists("/sys/rovbench_test.csv"));
}

// What a write the system refuses looks like to a user of each command that writes a file: exit
// status 1, the path and the system's reason, and nothing left behind or destroyed (a link to the
// full device stays a link, a directory in the file's place keeps its content, no temporary file
// remains next to the output or in the temporary directory). The faults are ones the kernel imposes
// on root too, since CI may run the tests as root: /dev/full (ENOSPC on every write) behind a
// symbolic link, sysfs (which refuses to create files, EACCES, or EROFS where it is mounted read-only)
// and a directory where the file should be (EISDIR). montecarlo and suite run have their own.
TEST_F(Cli, OutputFaultsExitWithStatus1NameThePathAndLeaveNothingBehind) {
  ASSERT_EQ(Rovbench("experiment heave --quiet --out " + Path("heave.csv")).status, 0);
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"simulate --duration 1 --out @", ".csv"},
      {"simulate --duration 1 --out @", ".mat"},
      {"simulate --duration 1 --plot @", ".png"},
      {"control --duration 2 --out @", ".csv"},
      {"control --duration 2 --plot @", ".png"},
      {"compare --duration 2 --controllers pid-p,backstepping --out @", ".txt"},
      {"compare --duration 2 --controllers pid-p,backstepping --plot @", ".png"},
      {"experiment heave --duration 5 --out @", ".csv"},
      {"identify heave --data " + Path("heave.csv") + " --out @", ".yaml"},
      {"analyze --operating-point u=0.001 --out @", ".txt"},
      {"analyze --operating-point u=0.001 --mat-out @", ".mat"},
      {"vehicle show --out @", ".yaml"},
  };
  auto listing = [](const fs::path& d) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(d)) names.insert(e.path().filename().string());
    return names;
  };
  auto temps_of = [](const std::string& name) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
      n += e.path().filename().string().rfind("rovbench." + name, 0) == 0 ? 1 : 0;
    return n;
  };
  for (std::size_t i = 0; i < commands.size(); ++i) {
    for (const std::string fault : {"full", "read-only", "directory"}) {
      const std::string name =
          "o" + std::to_string(i) + "_" + std::to_string(::getpid()) + commands[i].second;
      std::string path = Path(name);
      std::vector<std::string> reasons;
      if (fault == "full") {
        fs::create_symlink("/dev/full", path);
        reasons = {"No space left on device"};
      } else if (fault == "read-only") {
        path = "/sys/rovbench_" + name;
        reasons = {"Permission denied", "Read-only file system", "Operation not permitted"};
      } else {
        fs::create_directories(path + "/inside");
        reasons = {"Is a directory"};
      }
      const std::set<std::string> before = listing(dir_);
      std::string args = commands[i].first;
      args.replace(args.find('@'), 1, path);
      SCOPED_TRACE(fault + ": " + args);
      const CmdResult r = Rovbench(args);
      EXPECT_EQ(r.status, 1) << r.output;
      bool named = false;
      for (const std::string& why : reasons)
        named |= r.output.find(path + ": cannot write: " + why) != std::string::npos;
      EXPECT_TRUE(named) << r.output;
      EXPECT_EQ(listing(dir_), before) << "a temporary or partial file was left";
      EXPECT_EQ(temps_of(name), 0);
      if (fault == "full") {
        EXPECT_TRUE(fs::is_symlink(path));
        EXPECT_EQ(fs::read_symlink(path), "/dev/full");
        EXPECT_TRUE(fs::is_character_file("/dev/full"));
      } else if (fault == "read-only") {
        EXPECT_FALSE(fs::exists(path));
      } else {
        EXPECT_TRUE(fs::is_directory(path + "/inside"));
        fs::remove_all(path);
      }
      if (fault == "full") fs::remove(path);
    }
  }
}

// Where the output is writable to root, a directory without write permission shows the same to
// any other user; the old file in it keeps its bytes.
TEST_F(Cli, AReadOnlyDirectoryKeepsItsOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes a mode 555 directory; the sysfs case above covers it";
  fs::create_directories(Path("ro"));
  Write("ro/o.csv", "old");
  fs::permissions(Path("ro"), fs::perms::owner_read | fs::perms::owner_exec);
  const CmdResult r = Rovbench("simulate --duration 1 --out " + Path("ro/o.csv"));
  fs::permissions(Path("ro"), fs::perms::owner_all);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(Path("ro/o.csv") + ": cannot write: Permission denied"), std::string::npos)
      << r.output;
  std::ifstream in(Path("ro/o.csv"));
  std::string old;
  std::getline(in, old);
  EXPECT_EQ(old, "old");
}

TEST_F(Cli, HelpExitsZero) {
  const CmdResult r = Rovbench("simulate --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("--sample-time"), std::string::npos);
}

}  // namespace
}  // namespace rovbench

namespace rovbench {
namespace {

TEST_F(Cli, ControlRunsTheBooksTaskAndLogsTheReference) {
  const CmdResult r = Rovbench("control --controller backstepping --duration 120 --out " + Path("bs.csv") +
                               " --plot " + Path("bs.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("controller  backstepping"), std::string::npos) << r.output;
  std::ifstream csv(Path("bs.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1,u2,u3,u4,u5,u6,x_d,y_d,z_d,phi_d,theta_d,psi_d");
  const SimulationResult res = ReadResultCsv(Path("bs.csv"));  // extra columns are ignored
  EXPECT_NEAR(res.states(0, res.samples() - 1), 2.0, 0.02);
  EXPECT_NEAR(res.states(1, res.samples() - 1), 2.0, 0.02);
  EXPECT_GT(fs::file_size(Path("bs.png")), 10000u);
}

TEST_F(Cli, ControlRunsTheHarderPlantAndWritesItsColumns) {
  // A thruster fault with fault-aware allocation, on lagging thrusters: the plant line names the
  // options, the faults are printed, and the CSV has the thruster states and each one's thrust.
  const std::string src = ROVBENCH_SOURCE_DIR;
  const CmdResult r =
      Rovbench("control --scenario " + src + "/scenarios/thruster5_lost.yaml --vehicle " + src +
               "/vehicles/chin2020_thruster_dynamics.yaml --duration 25 --out " + Path("f.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(
      r.output.find(
          "plant       first-order thrusters; T5 lost at 20 s; fault-aware allocation, 0.5 s detection"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("fault       t = 20 s: thruster 5 lost"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fault       t = 20.5 s: the allocator knows 1 fault(s); rank 5"),
            std::string::npos)
      << r.output;
  std::ifstream csv(Path("f.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(
      header,
      "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1,u2,u3,u4,u5,u6,thrust1_N,thrust2_N,thrust3_N,thrust4_N,thrust5_N,"
      "thrust6_N,x_d,y_d,z_d,phi_d,theta_d,psi_d,F1_N,F2_N,F3_N,F4_N,F5_N,F6_N");
  // A tether too short for its anchor is bad input: exit 2, the file, line and key, no output file.
  const std::string bad = Write("short.yaml",
                                "tether:\n  length_m: 5\n  diameter_m: 0.02\n  wet_weight_N_m: 0.1\n"
                                "  axial_stiffness_N: 3.0e5\n  anchor_ned_m: [-15, 0, -10]\n");
  const CmdResult b = Rovbench("control --scenario " + bad + " --out " + Path("none.csv"));
  EXPECT_EQ(b.status, 2) << b.output;
  EXPECT_NE(b.output.find("short.yaml:2: tether.length_m: 5 m is shorter"), std::string::npos) << b.output;
  EXPECT_FALSE(fs::exists(Path("none.csv")));
}

TEST_F(Cli, ControlRunsAScenarioFileAndItsLabelledControllers) {
  const std::string sc = Write("task.yaml", R"(duration_s: 60
reference:
  decoupled: {target: {x: 1, y: 1, z: 0.5}}
controllers:
  - {type: pid-p, preset: book, label: book-no-integral, gains: {outer_ki: 0}}
)");
  const CmdResult r =
      Rovbench("control --scenario " + sc + " --controller book-no-integral --out " + Path("r.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("controller  book-no-integral"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("task        decoupled to x 1, y 1, z 0.5 m"), std::string::npos) << r.output;
  const SimulationResult res = ReadResultCsv(Path("r.csv"));
  EXPECT_NEAR(res.t(res.samples() - 1), 60.0, 1e-9);
  // A flag overrides the file: --target replaces the manoeuvre by a set-point.
  const CmdResult s = Rovbench("control --scenario " + sc + " --target x=1 --duration 5 --preset book");
  ASSERT_EQ(s.status, 0) << s.output;
  EXPECT_NE(s.output.find("controller  pid-p:book"), std::string::npos) << s.output;
  EXPECT_NE(s.output.find("task        setpoint to x 1, y 0, z 0 m"), std::string::npos) << s.output;
}

TEST_F(Cli, CompareRunsEveryControllerInEachFormat) {
  const CmdResult text = Rovbench("compare --duration 60 --plot " + Path("all.png"));
  ASSERT_EQ(text.status, 0) << text.output;
  for (const std::string type : {"pid-p", "pd-gravity", "backstepping", "backstepping-book"}) {
    EXPECT_NE(text.output.find("\n" + type + " "), std::string::npos) << type << "\n" << text.output;
  }
  EXPECT_GT(fs::file_size(Path("all.png")), 20000u);

  const CmdResult csv = Rovbench("compare --duration 30 --format csv --controllers pid-p,pd-gravity --out " +
                                 Path("t.csv") + " --quiet");
  ASSERT_EQ(csv.status, 0) << csv.output;
  EXPECT_TRUE(csv.output.empty()) << csv.output;
  std::ifstream in(Path("t.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].rfind("pid-p,ok,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("pd-gravity,ok,", 0), 0u) << lines[2];

  const CmdResult json = Rovbench("compare --duration 10 --format json --controllers backstepping");
  ASSERT_EQ(json.status, 0) << json.output;
  const auto j = nlohmann::json::parse(json.output);
  EXPECT_EQ(j["runs"][0]["controller"], "backstepping");
  EXPECT_TRUE(j["runs"][0]["ok"].get<bool>());
}

TEST_F(Cli, CompareUsesTheScenariosControllersAndReportsFailures) {
  // A gain of 1e308 overflows the wrench to infinity at the first sample: that run fails with
  // the harness's message (nothing reaches the thrusters), the others still complete, and the
  // exit status is 0 because the table is the result. No reference: the book's x_d = y_d = 2 m.
  const std::string sc = Write("c.yaml", R"(duration_s: 40
controllers:
  - {type: pd-gravity}
  - {type: pd-gravity, label: wild, gains: {kp: 1.0e308}}
)");
  const CmdResult r = Rovbench("compare --scenario " + sc + " --format markdown");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("| pd-gravity |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("- wild failed: controller 'pd-gravity' returned a non-finite wrench at t = 0 s"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("setpoint to x 2, y 2, z 0 m"), std::string::npos) << r.output;
}

TEST_F(Cli, CompareBadInputExitsWith2) {
  const std::vector<BadCase> cases = {
      {"compare --format xml", "--format: unknown format 'xml'"},
      {"compare --controllers pid-p,lqr", "unknown controller 'lqr'"},
      {"compare --controllers pid-p,,pd-gravity", "--controllers: empty entry"},
      {"compare --controllers pid-p,pid-p", "'pid-p' is listed twice"},
      {"compare --plot " + Path("p.jpg"), "--plot"},
  };
  for (const BadCase& c : cases) {
    const CmdResult r = Rovbench(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_EQ(FileCount(), 0);
}

TEST_F(Cli, ControlBadInputExitsWith2) {
  const std::vector<BadCase> cases = {
      {"control --controller lqr", "unknown controller 'lqr'"},
      {"control --target x=inf", "not a finite number"},
      {"control --target u=1", "a pose"},
      {"control --target depth=3", "unknown state 'depth'"},
      {"control --current 0.2", "expected 3"},
      {"control --allocation magic", "magic"},
      {"control --out " + Path("o.txt"), "--out"},
      {"control --preset fast", "unknown preset 'fast' for controller 'pid-p' (known: tuned, book)"},
      {"control --scenario " + Path("none.yaml"), "none.yaml"},
      {"control --scenario " + Write("bad.yaml", "controllers:\n  - {type: pid-p, gains: {kq: 1}}\n"),
       "bad.yaml:2: controllers[0].gains.kq: unknown gain 'kq'"},
      {"control --scenario " + Write("lbl.yaml", "controllers:\n  - {type: pd-gravity, label: mine}\n") +
           " --controller mine --preset book",
       "--preset: 'mine' names a controller of the scenario file"},
  };
  for (const BadCase& c : cases) {
    const CmdResult r = Rovbench(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_EQ(FileCount(), 2);  // the two scenario files written above, no output
}

}  // namespace
}  // namespace rovbench
