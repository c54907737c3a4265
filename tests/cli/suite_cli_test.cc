// `rovbench suite` and the external controllers (--python, --exec, --plugin) as a user runs them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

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
