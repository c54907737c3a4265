// `rovbench suite` and the external controllers (--python, --exec, --plugin) as a user runs them.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "rovbench/study/journal.h"
#include "run_cli.h"
#include "test_util.h"

namespace rovbench {
namespace {

using test::RunCli;

const std::string kSrc = ROVBENCH_SOURCE_DIR;

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

nlohmann::json Card(const std::string& dir) { return nlohmann::json::parse(Slurp(dir + "/scorecard.json")); }

// --python needs the build tree's Python package, which a sanitizer build does not make.
#ifdef ROVBENCH_TEST_PYTHON
#define REQUIRE_PYTHON_PACKAGE()
#else
#define REQUIRE_PYTHON_PACKAGE() GTEST_SKIP() << "built without the Python module"
#endif

TEST(SuiteCli, ListNamesEveryScenario) {
  const auto r = RunCli("suite list");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rovbench v1 (sha256:"), std::string::npos) << r.output;
  for (const char* n :
       {"book_task", "uncertain_vehicles", "lost_thruster", "tether_current", "heavy_vehicle"})
    EXPECT_NE(r.output.find(n), std::string::npos) << n;
}

TEST(SuiteCli, RunWritesEveryFileAndTheScorecardDoesNotDependOnThreads) {
  test::TempDir dir;
  const std::string a = dir.Path("a"), b = dir.Path("b");
  const std::string scenarios = "--scenarios book_task,lost_thruster,uncertain_vehicles";
  const auto r1 = RunCli("suite run --controller pid-p " + scenarios + " --threads 1 --quiet --out " + a);
  ASSERT_EQ(r1.status, 0) << r1.output;
  const auto r2 = RunCli("suite run --controller pid-p " + scenarios + " --threads 2 --quiet --out " + b);
  ASSERT_EQ(r2.status, 0) << r2.output;
  EXPECT_EQ(Slurp(a + "/scorecard.json"), Slurp(b + "/scorecard.json"));
  for (const char* f : {"scorecard.json", "scorecard.md", "timing.json", "report.html", "runs/book_task.csv",
                        "runs/book_task_baseline.csv", "runs/uncertain_vehicles_s00.csv",
                        "runs/uncertain_vehicles_s19.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(a + "/" + f)) << f;
  }
  const nlohmann::json card = Card(a);
  EXPECT_EQ(card["schema_version"], 1);
  EXPECT_EQ(card["controller"]["kind"], "built-in");
  EXPECT_EQ(card["controller"]["preset"], "tuned");
  ASSERT_EQ(card["scenarios"].size(), 3u);
  for (const auto& s : card["scenarios"]) EXPECT_TRUE(s["success"].get<bool>()) << s.dump();
  EXPECT_EQ(card["scenarios"][1]["samples"], 20);
  EXPECT_TRUE(card["scenarios"][1].contains("p95"));
  // The timing file is the one that changes between runs; it names the thread count.
  EXPECT_EQ(nlohmann::json::parse(Slurp(b + "/timing.json"))["threads"], 2);
}

TEST(SuiteCli, AControllerThatFailsIsAResultNotAnExit) {
  test::TempDir dir;
  const auto r =
      RunCli("suite run --exec \"sh -c 'exit 3'\" --scenarios depth_step,heading_step --quiet --out " +
             dir.Path("x"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json card = Card(dir.Path("x"));
  EXPECT_EQ(card["controller"]["kind"], "exec");
  EXPECT_EQ(card["score"], 0.0);
  for (const auto& s : card["scenarios"]) {
    EXPECT_FALSE(s["success"].get<bool>());
    EXPECT_TRUE(s["failure"].is_string());
  }
}

TEST(SuiteCli, PythonAndExecControllersAreScored) {
  REQUIRE_PYTHON_PACKAGE();
  test::TempDir dir;
  const auto py = RunCli("suite run --python " + kSrc + "/examples/python/pid_controller.py:EarthPid " +
                         "--scenarios depth_step --no-baseline --quiet --out " + dir.Path("py"));
  ASSERT_EQ(py.status, 0) << py.output;
  nlohmann::json card = Card(dir.Path("py"));
  EXPECT_EQ(card["controller"]["kind"], "python");
  EXPECT_TRUE(card["scenarios"][0]["success"].get<bool>()) << card.dump();
  const auto ex =
      RunCli("suite run --exec \"/usr/bin/python3 " + kSrc + "/examples/exec/pd_controller.py\" " +
             "--scenarios depth_step --no-baseline --quiet --out " + dir.Path("ex"));
  ASSERT_EQ(ex.status, 0) << ex.output;
  card = Card(dir.Path("ex"));
  EXPECT_EQ(card["controller"]["kind"], "exec");
  EXPECT_GT(card["scenarios"][0]["score"].get<double>(), 0.0) << card.dump();
  // The leaderboard of the two, ranked by score.
  const auto board = RunCli("suite compare " + dir.Path("py") + " " + dir.Path("ex") + " --format csv");
  ASSERT_EQ(board.status, 0) << board.output;
  EXPECT_NE(board.output.find("rank,controller,kind,score,passed,depth_step"), std::string::npos)
      << board.output;
  EXPECT_NE(board.output.find("python:EarthPid"), std::string::npos) << board.output;
  // Only runs of the same scenarios compare; --label names an exec controller.
  ASSERT_EQ(RunCli("suite run --exec \"/usr/bin/python3 " + kSrc +
                   "/examples/exec/pd_controller.py\" --label pd-py " +
                   "--scenarios depth_step,heading_step --no-baseline --quiet --out " + dir.Path("two"))
                .status,
            0);
  EXPECT_EQ(Card(dir.Path("two"))["controller"]["label"], "pd-py");
  const auto mixed = RunCli("suite compare " + dir.Path("py") + " " + dir.Path("two"));
  EXPECT_EQ(mixed.status, 2) << mixed.output;
  EXPECT_NE(mixed.output.find("same scenarios"), std::string::npos) << mixed.output;
}

TEST(SuiteCli, ControlTakesAPythonController) {
  REQUIRE_PYTHON_PACKAGE();
  test::TempDir dir;
  const auto r =
      RunCli("control --python " + kSrc + "/examples/python/pid_controller.py:EarthPid --duration 20");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("controller  python:EarthPid"), std::string::npos) << r.output;
}

TEST(SuiteCli, BadInputExitsTwoNamingTheCulprit) {
  test::TempDir dir;
  const std::string out = " --out " + dir.Path("o");
  auto expect2 = [](const std::string& args, const std::string& what) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
  };
  expect2("suite run --controller pid-p --scenarios nope" + out, "nope");
  expect2("suite run --controller no-such" + out, "no-such");
  expect2("suite run --python " + dir.Path("missing.py") + ":X" + out, "missing.py");
#ifdef ROVBENCH_TEST_PYTHON
  expect2("suite run --python " + kSrc + "/examples/python/pid_controller.py:Nope" + out, "Nope");
#endif
  expect2("suite run --exec /nonexistent/controller" + out, "/nonexistent/controller");
  expect2("suite run --plugin " + dir.Path("none.so") + out, "none.so");
  expect2("suite run --exec true --python x.py:Y" + out, "--exec and --python");
  expect2("suite compare " + dir.Path("nothing"), "nothing");
  std::ofstream(dir.Path("bad.yaml")) << "suite: t\nversion: 1\nscenarios:\n  - name: a\n    scenario: {}\n"
                                      << "    reference: {position_iae: 1}\n    weather: calm\n";
  expect2("suite run --suite " + dir.Path("bad.yaml") + out, "bad.yaml:7");
  // No output directory is left behind by bad input.
  EXPECT_FALSE(std::filesystem::exists(dir.Path("o")));
}

int FileCount(const std::string& dir) {
  return static_cast<int>(
      std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()));
}

// The report with its wall times (which change from run to run, as timing.json) blanked.
std::string ReportWithoutTimes(const std::string& path) {
  return std::regex_replace(Slurp(path), std::regex("[0-9.]+ s( on [0-9]+ threads?)?"), "T");
}

std::vector<std::string> Words(const std::string& args) {
  std::vector<std::string> out;
  std::istringstream in(args);
  for (std::string a; in >> a;) out.push_back(a);
  return out;
}

// Every file of a `suite run` directory but timing.json, which records wall times.
std::map<std::string, std::string> SuiteFiles(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = std::filesystem::relative(e.path(), dir).string();
    if (rel == "timing.json") continue;
    files[rel] = rel == "report.html" ? ReportWithoutTimes(e.path().string()) : Slurp(e.path().string());
  }
  return files;
}

// SIGINT and SIGTERM during `suite run`: exit status 130 or 143, no output file or temporary, the
// finished runs in the journal; --resume ends with the files of an uninterrupted run (wall times
// aside), for batched and scalar families. The child is signalled once its journal holds a run.
TEST(SuiteCli, ASignalStopsCleanlyAndResumeGivesTheSameFiles) {
  struct Case {
    int sig;
    int status;
    const char* name;
    std::string batch;
  };
  for (const Case& c : {Case{SIGINT, 130, "SIGINT", ""}, Case{SIGTERM, 143, "SIGTERM", " --batch off"}}) {
    SCOPED_TRACE(std::string(c.name) + c.batch);
    test::TempDir dir;
    const std::string args =
        "suite run --controller pid-p --scenarios depth_step,heading_step,current_north,current_east,"
        "uncertain_vehicles --quiet" +
        c.batch;
    const auto ref = RunCli(args + " --threads 2 --out " + dir.Path("ref"));
    ASSERT_EQ(ref.status, 0) << ref.output;

    const std::string out = dir.Path("o"), journal = out + "/suite.journal";
    test::Background child(Words(args + " --threads 1 --out " + out), dir.Path("log"));
    ASSERT_TRUE(child.WaitFor([&] { return CountJournalRecords(journal) >= 1; }, std::chrono::seconds(120)))
        << "the suite ended before it could be signalled: " << Slurp(dir.Path("log"));
    child.Signal(c.sig);
    ASSERT_EQ(child.Wait(std::chrono::seconds(120)), c.status) << Slurp(dir.Path("log"));
    const std::string log = Slurp(dir.Path("log"));
    EXPECT_NE(log.find(std::string("interrupted by ") + c.name), std::string::npos) << log;
    EXPECT_EQ(FileCount(out), 1) << "only the journal: no output file, no temporary";

    const auto other = RunCli(args + " --resume --no-baseline --out " + out);
    EXPECT_EQ(other.status, 2) << other.output;
    EXPECT_NE(other.output.find("--no-baseline: (not given) in the journal"), std::string::npos)
        << other.output;

    const auto resumed = RunCli(args + " --resume --threads 2 --out " + out);
    ASSERT_EQ(resumed.status, 0) << resumed.output;
    EXPECT_FALSE(std::filesystem::exists(journal));
    const std::map<std::string, std::string> want = SuiteFiles(dir.Path("ref")), got = SuiteFiles(out);
    EXPECT_EQ(want.size(), got.size());
    for (const auto& [name, bytes] : want) {
      const auto it = got.find(name);
      ASSERT_NE(it, got.end()) << name;
      EXPECT_TRUE(it->second == bytes) << name << " differs from the uninterrupted run's";
    }
  }
}

// A write the system refuses (errors.h): exit status 1 naming the path and the reason, no
// temporary left, the directory's content kept; the runs stay in the journal for --resume.
TEST(SuiteCli, OutputFaultsExitWithStatus1AndLeaveNoTemporary) {
  test::TempDir dir;
  const std::string args = "suite run --controller pid-p --scenarios depth_step --no-baseline --quiet --out ";
  const std::string out = dir.Path("o");
  std::filesystem::create_directories(out + "/scorecard.json/inside");
  auto r = RunCli(args + out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(out + "/scorecard.json: cannot write: Is a directory"), std::string::npos)
      << r.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/scorecard.json/inside"));
  EXPECT_EQ(FileCount(out), 2) << "the blocking directory and the journal";
  std::filesystem::remove_all(out + "/scorecard.json");
  r = RunCli(args + out + " --resume");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out + "/suite.journal"));
  const std::string card = Slurp(out + "/scorecard.json");

  // The full device behind the report's name: the report fails, the link stays a link.
  std::filesystem::remove(out + "/report.html");
  std::filesystem::create_symlink("/dev/full", out + "/report.html");
  r = RunCli(args + out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(out + "/report.html: cannot write: No space left on device"), std::string::npos)
      << r.output;
  EXPECT_TRUE(std::filesystem::is_symlink(out + "/report.html"));
  EXPECT_EQ(Slurp(out + "/scorecard.json"), card);
  for (const auto& e : std::filesystem::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();

  // An output directory where nothing may be created, even by root (sysfs).
  const std::string ro = "/sys/rovbench_suite_" + std::to_string(::getpid());
  r = RunCli(args + ro);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(ro + ": cannot create the directory: "), std::string::npos) << r.output;

  // suite compare --out, the command's other file.
  std::filesystem::create_symlink("/dev/full", dir.Path("board.md"));
  r = RunCli("suite compare " + out + " --format markdown --out " + dir.Path("board.md"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(dir.Path("board.md") + ": cannot write: No space left on device"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(std::filesystem::is_symlink(dir.Path("board.md")));
}

// An external controller that crashes, hangs past its step timeout, answers NaN or (Python) raises
// fails its own run with the reason; the other controllers of a comparison complete and the command
// succeeds. In a suite run, the runs where such a controller misbehaves fail and the others pass.
TEST(SuiteCli, AMisbehavingExternalControllerFailsOnlyItsOwnRuns) {
  test::TempDir dir;
  std::ofstream(dir.Path("raises.py")) << "import rovbench\n\n"
                                       << "class Raises(rovbench.Controller):\n"
                                       << "    def update(self, t, dt, state, reference):\n"
                                       << "        raise ZeroDivisionError('the user bug')\n";
  // The shell controllers as files: no quoting through two shells.
  std::ofstream(dir.Path("hang.sh")) << "read l; echo '{\"type\":\"ready\"}'; sleep 30\n";
  std::ofstream(dir.Path("inf.sh")) << "read l; echo '{\"type\":\"ready\"}'\n"
                                    << "while read l; do echo '{\"wrench\":[1e999,0,0,0,0,0]}'; done\n";
  struct Case {
    std::string flags, reason;
    bool python;
  };
  const std::vector<Case> cases = {
      {"--exec \"sh -c 'exit 3'\"", "exited with status 3", false},
      {"--exec \"sh " + dir.Path("hang.sh") + "\" --step-timeout 0.3",
       "no reply within step_timeout_s = 0.3 s", false},
      {"--exec \"sh " + dir.Path("inf.sh") + "\"", "non-finite", false},
      {"--python " + dir.Path("raises.py") + ":Raises", "ZeroDivisionError: the user bug", true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.flags);
#ifndef ROVBENCH_TEST_PYTHON
    if (c.python) continue;
#endif
    const auto r = RunCli("compare --duration 5 --format csv --controllers pid-p,backstepping " + c.flags);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(c.reason), std::string::npos) << r.output;
    // The two built-in controllers ran to the end; the external one failed (its reason went to stderr).
    EXPECT_NE(r.output.find("\npid-p,ok,"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("\nbackstepping,ok,"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(",failed,"), std::string::npos) << r.output;
  }
  // A suite run where the controller fails only on the heading step (a NaN once psi_d is not 0).
  const std::string script =
      "import json, sys\n"
      "for line in sys.stdin:\n"
      "    m = json.loads(line)\n"
      "    if m['type'] == 'start': print(json.dumps({'type': 'ready'}), flush=True)\n"
      "    elif m['type'] == 'step':\n"
      "        eta, x = m['reference']['eta'], m['state']\n"
      "        w = [40 * (eta[i] - x[i]) - 100 * x[6 + i] for i in range(6)]\n"
      "        if abs(eta[5]) > 0: print('{\"wrench\": [1e999, 0, 0, 0, 0, 0]}', flush=True)\n"
      "        else: print(json.dumps({'wrench': w}), flush=True)\n";
  std::ofstream(dir.Path("heading_nan.py")) << script;
  const auto r =
      RunCli("suite run --exec \"/usr/bin/python3 " + dir.Path("heading_nan.py") +
             "\" --scenarios depth_step,heading_step --no-baseline --quiet --out " + dir.Path("s"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json card = Card(dir.Path("s"));
  ASSERT_EQ(card["scenarios"].size(), 2u);
  EXPECT_TRUE(card["scenarios"][0]["failure"].is_null() || card["scenarios"][0]["success"].get<bool>() ||
              card["scenarios"][0]["failure"].get<std::string>().find("non-finite") == std::string::npos)
      << card.dump();
  EXPECT_FALSE(card["scenarios"][0]["metrics"]["position_iae"].is_null()) << "depth_step completed";
  EXPECT_FALSE(card["scenarios"][1]["success"].get<bool>());
  EXPECT_NE(card["scenarios"][1]["failure"].get<std::string>().find("non-finite"), std::string::npos)
      << card.dump();
  EXPECT_TRUE(card["scenarios"][1]["metrics"]["position_iae"].is_null());
}

TEST(SuiteCli, CompareRefusesScorecardsOfDifferentSuites) {
  test::TempDir dir;
  std::ofstream(dir.Path("s1.yaml")) << "suite: t\nversion: 1\nscenarios:\n  - name: a\n"
                                     << "    scenario: {duration_s: 5}\n    reference: {position_iae: 1}\n";
  std::ofstream(dir.Path("s2.yaml")) << "suite: t\nversion: 1\nscenarios:\n  - name: a\n"
                                     << "    scenario: {duration_s: 6}\n    reference: {position_iae: 1}\n";
  ASSERT_EQ(RunCli("suite run --suite " + dir.Path("s1.yaml") + " --quiet --out " + dir.Path("r1")).status,
            0);
  ASSERT_EQ(
      RunCli("suite run --suite " + dir.Path("s2.yaml") + " --controller mpc --quiet --out " + dir.Path("r2"))
          .status,
      0);
  const auto r = RunCli("suite compare " + dir.Path("r1") + " " + dir.Path("r2"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("different suites"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace rovbench
