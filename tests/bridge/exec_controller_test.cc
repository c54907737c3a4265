#include "rovbench/bridge/exec_controller.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/control/allocation.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;

const Model& BenchModel() {
  static const Model m = MakeModel(BenchmarkVehicle());
  return m;
}

const Allocator& BenchAllocator() {
  static const Allocator a(BenchModel(), AllocationMethod::PseudoInverse);
  return a;
}

ClosedLoopScenario ShortTask(double duration_s) {
  ClosedLoopScenario s = BookTaskScenario();
  s.duration_s = duration_s;
  return s;
}

const std::string kPython = "/usr/bin/python3";
const std::string kExamples = std::string(ROVBENCH_SOURCE_DIR) + "/examples/exec";

// pd_controller.py, operation for operation (the same association of every sum and product), so
// that both give the same doubles from the same doubles.
class InProcessPd : public Controller {
 public:
  std::string name() const override { return "pd-in-process"; }
  void Reset() override {}
  Vec6 Update(double, double, const Vec12& x, const Reference& ref) override {
    constexpr double kp[6] = {40.0, 40.0, 40.0, 20.0, 20.0, 20.0};
    constexpr double kd[6] = {120.0, 120.0, 120.0, 20.0, 20.0, 20.0};
    constexpr double pi = std::numbers::pi;
    double e[6];
    for (int i = 0; i < 6; ++i) e[i] = ref.eta(i) - x(i);
    for (int i = 3; i < 6; ++i) {
      if (e[i] > pi || e[i] < -pi) e[i] = std::remainder(e[i], 2.0 * pi);
    }
    const double cf = std::cos(x(3)), sf = std::sin(x(3));
    const double ct = std::cos(x(4)), st = std::sin(x(4));
    const double cp = std::cos(x(5)), sp = std::sin(x(5));
    const double r[3][3] = {{cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st},
                            {sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf},
                            {-st, ct * sf, ct * cf}};
    double eb[6];
    for (int j = 0; j < 3; ++j) eb[j] = r[0][j] * e[0] + r[1][j] * e[1] + r[2][j] * e[2];
    for (int j = 3; j < 6; ++j) eb[j] = e[j];
    Vec6 tau;
    for (int i = 0; i < 6; ++i) tau(i) = kp[i] * eb[i] - kd[i] * x(6 + i);
    return tau;
  }
};

// Python and this file evaluate the same IEEE operations in the same order and call the same libm
// (Python's math.cos is glibc's cos), and the JSON round trip of a double is exact both ways
// (shortest round-trip printing, correctly rounded parsing): so the runs agree to the bit, unless
// the compiler fuses a multiply and add here (FMA), which Python never does; then the difference
// starts at an ulp per step and the damped loop keeps it below 1e-10 [m, rad, m/s, rad/s].
#if defined(__x86_64__) && !defined(__FMA__)
constexpr double kPythonTolerance = 0.0;
#else
constexpr double kPythonTolerance = 1e-10;
#endif

ClosedLoopResult InProcessRun(const ClosedLoopScenario& s) {
  InProcessPd pd;
  return RunClosedLoop(BenchModel(), pd, BenchAllocator(), s);
}

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << part << "' not in:\n" << text;
}

// Processes of group `pgid` that still run (zombies left to an init that does not reap them do
// not count: they hold nothing).
int LiveGroupMembers(pid_t pgid) {
  int live = 0;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t close = stat.rfind(')');  // the command name may hold spaces and parentheses
    if (close == std::string::npos) continue;
    char state = 0;
    long ppid = 0, pgrp = 0;
    if (std::sscanf(stat.c_str() + close + 1, " %c %ld %ld", &state, &ppid, &pgrp) == 3 && pgrp == pgid &&
        state != 'Z' && state != 'X') {
      ++live;
    }
  }
  return live;
}

class ExecControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "rovbench_exec_test_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A file in the test's directory holding `text`; returns its path.
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  // Runs `options` on `scenario` expecting a RunError; checks the process and its group are gone.
  std::string RunErrorOf(const ExecOptions& options, const ClosedLoopScenario& scenario) {
    ExecController c(BenchModel(), options);
    std::string message;
    try {
      RunClosedLoop(BenchModel(), c, BenchAllocator(), scenario);
      ADD_FAILURE() << "no RunError for " << options.command;
    } catch (const RunError& e) {
      message = e.what();
    }
    EXPECT_GT(c.last_pid(), 0);
    if (c.last_pid() > 0) ExpectGone(c.last_pid());
    return message;
  }

  static void ExpectGone(pid_t pid) {
    // Reaped: the pid is no child of ours any more, and nothing of its group still runs.
    errno = 0;
    EXPECT_EQ(::kill(pid, 0), -1);
    EXPECT_EQ(errno, ESRCH);
    // The shell was reaped, so it is gone; its children got SIGKILL too, which takes effect when
    // they are next scheduled: give them a moment.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (LiveGroupMembers(pid) > 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_EQ(LiveGroupMembers(pid), 0) << "group " << pid;
  }

  fs::path dir_;
};

TEST_F(ExecControllerTest, PythonExampleReachesTheSetpointAndMatchesTheSameLawInProcess) {
  const ClosedLoopScenario s = ShortTask(20.0);
  ExecController c(BenchModel(),
                   {.command = kPython + " " + kExamples + "/pd_controller.py", .label = "pd-py"});
  const ClosedLoopResult r = RunClosedLoop(BenchModel(), c, BenchAllocator(), s);
  EXPECT_EQ(c.output(), ControllerOutput::Wrench);
  const Eigen::Index last = r.samples() - 1;
  const double start_error = std::hypot(2.0, 2.0);
  const double end_error = std::hypot(r.states(0, last) - 2.0, r.states(1, last) - 2.0);
  EXPECT_LT(end_error, 0.1 * start_error) << "x = " << r.states(0, last) << ", y = " << r.states(1, last);
  const ClosedLoopResult ref = InProcessRun(s);
  ASSERT_EQ(r.samples(), ref.samples());
  EXPECT_LE((r.states - ref.states).cwiseAbs().maxCoeff(), kPythonTolerance);
  EXPECT_LE((r.tau_demand - ref.tau_demand).cwiseAbs().maxCoeff(), kPythonTolerance * 1e3);
  EXPECT_TRUE(Contains(c.Diagnostics(), "exec: 2001 steps, median reply"));
  ExpectGone(c.last_pid());
}

TEST_F(ExecControllerTest, NodeExampleMatchesTheSameLawInProcess) {
  if (std::system("command -v node >/dev/null 2>&1") != 0) GTEST_SKIP() << "node is not installed";
  const ClosedLoopScenario s = ShortTask(20.0);
  ExecController c(BenchModel(), {.command = "node " + kExamples + "/pd_controller.js", .label = "pd-js"});
  const ClosedLoopResult r = RunClosedLoop(BenchModel(), c, BenchAllocator(), s);
  const ClosedLoopResult ref = InProcessRun(s);
  ASSERT_EQ(r.samples(), ref.samples());
  // V8's Math.cos and Math.sin are its own (fdlibm), not glibc's: they may differ in the last bit,
  // which the damped loop keeps near 1e-15; 1e-9 [m, rad, m/s, rad/s] leaves room.
  EXPECT_LE((r.states - ref.states).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::Index last = r.samples() - 1;
  EXPECT_LT(std::hypot(r.states(0, last) - 2.0, r.states(1, last) - 2.0), 0.3);
  ExpectGone(c.last_pid());
}

TEST_F(ExecControllerTest, RunsConcurrentlyFromSeveralThreads) {
  const ClosedLoopScenario s = ShortTask(2.0);
  const ClosedLoopResult ref = InProcessRun(s);
  constexpr int kThreads = 4;
  std::vector<ClosedLoopResult> results(kThreads);
  std::vector<pid_t> pids(kThreads, -1);
  std::vector<std::string> errors(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      try {
        ExecController c(BenchModel(), {.command = kPython + " " + kExamples + "/pd_controller.py"});
        for (int run = 0; run < 2; ++run) results[i] = RunClosedLoop(BenchModel(), c, BenchAllocator(), s);
        pids[i] = c.last_pid();
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kThreads; ++i) {
    EXPECT_EQ(errors[i], "");
    ASSERT_EQ(results[i].samples(), ref.samples());
    EXPECT_LE((results[i].states - ref.states).cwiseAbs().maxCoeff(), kPythonTolerance);
    ExpectGone(pids[i]);
  }
}

TEST_F(ExecControllerTest, CommandsOutputIsSaturatedAndLoggedAsTheWrenchItAsks) {
  // Declares thruster commands and answers each step with 150 V on T1 (over the 100 V limit) and
  // 1 V on the others.
  const std::string script = Write("commands.py", R"(import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m["type"] == "start":
        n = m["thrusters"]
        print(json.dumps({"type": "ready", "output": "commands"}), flush=True)
    elif m["type"] == "step":
        print(json.dumps({"commands": [150.0] + [1.0] * (n - 1)}), flush=True)
    elif m["type"] == "stop":
        break
)");
  ExecController c(BenchModel(), {.command = kPython + " " + script});
  const ClosedLoopResult r = RunClosedLoop(BenchModel(), c, BenchAllocator(), ShortTask(0.5));
  EXPECT_EQ(c.output(), ControllerOutput::Commands);
  VecX asked = VecX::Constant(6, 1.0);
  asked(0) = 150.0;
  VecX held = asked;
  held(0) = 100.0;
  for (Eigen::Index k = 0; k < r.samples(); ++k) {
    ASSERT_EQ(r.commands.col(k), held) << "sample " << k;
    ASSERT_LE((r.tau_demand.col(k) - BenchModel().thrust_map * asked).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_EQ(r.saturated_samples, r.samples());
  ExpectGone(c.last_pid());
}

TEST_F(ExecControllerTest, CommandsReplyToAWrenchControllerIsAProtocolError) {
  const std::string m = RunErrorOf(
      {.command = R"(read l; echo '{"type":"ready"}'; read l; echo '{"commands":[0,0,0,0,0,0]}'; sleep 30)",
       .label = "mixed"},
      ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "exec controller 'mixed' at t = 0 s"));
  EXPECT_TRUE(Contains(m, "protocol error"));
  EXPECT_TRUE(Contains(m, "\"commands\""));
}

TEST_F(ExecControllerTest, CommandThatExitsAtOnceReportsItsStatus) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string m = RunErrorOf({.command = "sh -c 'exit 3'", .label = "quitter"}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "exec controller 'quitter' at t = 0 s"));
  EXPECT_TRUE(Contains(m, "exited with status 3"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
}

TEST_F(ExecControllerTest, SilentCommandTimesOutAtStartAndIsKilled) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string m = RunErrorOf({.command = "sleep 30", .start_timeout_s = 0.2}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "at t = 0 s"));
  EXPECT_TRUE(Contains(m, "no {\"type\":\"ready\"} within start_timeout_s = 0.2 s"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
}

TEST_F(ExecControllerTest, ReplyTimeoutNamesTheStepTimeAndKillsTheWholeGroup) {
  // Answers until t = 0.5 s, then hangs in a child of the shell (sleep), which must die with it.
  const std::string script = Write("hang.py", R"(import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m["type"] == "start":
        print(json.dumps({"type": "ready"}), flush=True)
    elif m["type"] == "step":
        if m["t"] > 0.495:
            break
        print(json.dumps({"wrench": [0, 0, 0, 0, 0, 0]}), flush=True)
)");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string m = RunErrorOf(
      {.command = kPython + " " + script + "; sleep 30; echo never", .step_timeout_s = 0.2, .label = "hang"},
      ShortTask(5.0));
  EXPECT_TRUE(Contains(m, "exec controller 'hang' at t = 0.5 s"));
  EXPECT_TRUE(Contains(m, "no reply within step_timeout_s = 0.2 s"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
}

TEST_F(ExecControllerTest, GarbageReplyIsMalformed) {
  const std::string m = RunErrorOf(
      {.command = R"(read l; echo '{"type":"ready"}'; read l; echo garbage; sleep 30)"}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "at t = 0 s"));
  EXPECT_TRUE(Contains(m, "malformed reply: not JSON"));
  EXPECT_TRUE(Contains(m, "garbage"));
}

TEST_F(ExecControllerTest, NonFiniteAndNonNumberEntriesAreRejected) {
  // A second step first, so that the time in the message is not 0.
  const auto reply = [](const std::string& second) {
    return R"(read l; echo '{"type":"ready"}'; read l; echo '{"wrench":[0,0,0,0,0,0]}'; read l; echo ')" +
           second + "'; sleep 30";
  };
  std::string m = RunErrorOf({.command = reply(R"({"wrench":[1e999,0,0,0,0,0]})")}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "at t = 0.01 s"));
  EXPECT_TRUE(Contains(m, "non-finite"));
  m = RunErrorOf({.command = reply(R"({"wrench":[NaN,0,0,0,0,0]})")}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "at t = 0.01 s"));
  EXPECT_TRUE(Contains(m, "not JSON"));
  m = RunErrorOf({.command = reply(R"({"wrench":[0,0,"1",0,0,0]})")}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "\"wrench\"[2] is not a number"));
  m = RunErrorOf({.command = reply(R"({"tau":[0,0,0,0,0,0]})")}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "no \"wrench\""));
}

// A controller that floods its stdout with one endless line (no newline ever) fails at its step
// with the line limit, within the step timeout, and is killed: the harness neither waits for the
// newline nor buffers without bound.
TEST_F(ExecControllerTest, AnEndlessLineFailsAtTheLineLimitAndIsKilled) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string m =
      RunErrorOf({.command = R"(read l; echo '{"type":"ready"}'; read l; yes x | tr -d '\n')",
                  .step_timeout_s = 5.0,
                  .label = "flood"},
                 ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "exec controller 'flood' at t = 0 s"));
  EXPECT_TRUE(Contains(m, "its reply is a line longer than"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

// A flood of lines on every step: blank lines (a stray print() in a loop) pass, and the run equals
// the same controller's without them; a flood of chatter instead of the reply is a malformed
// reply naming the step, not a hang.
TEST_F(ExecControllerTest, AFloodOfLinesPerStep) {
  const std::string dir = fs::temp_directory_path() / ("rovbench_flood_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string script = dir + "/flood.py";
  std::ofstream(script) << "import sys\n"
                           "blank, chatter = sys.argv[1] == 'blank', sys.argv[1] == 'chatter'\n"
                           "sys.stdin.readline()\n"
                           "print('{\"type\":\"ready\"}', flush=True)\n"
                           "for line in sys.stdin:\n"
                           "    if '\"step\"' not in line: continue\n"
                           "    if blank: sys.stdout.write('\\n' * 5000)\n"
                           "    if chatter: sys.stdout.write('debug: step\\n' * 5000)\n"
                           "    sys.stdout.write('{\"wrench\":[10,0,0,0,0,0]}\\n')\n"
                           "    sys.stdout.flush()\n";
  const ClosedLoopScenario task = ShortTask(0.5);
  auto run = [&](const std::string& mode) {
    ExecController c(BenchModel(), {.command = kPython + " " + script + " " + mode, .label = mode});
    return RunClosedLoop(BenchModel(), c, BenchAllocator(), task);
  };
  const ClosedLoopResult quiet = run("quiet"), blank = run("blank");
  EXPECT_EQ(blank.samples(), quiet.samples());
  EXPECT_EQ(blank.states, quiet.states);
  EXPECT_GT(blank.states(6, blank.samples() - 1), 0.0) << "the wrench reached the vehicle";
  const std::string m =
      RunErrorOf({.command = kPython + " " + script + " chatter", .label = "chatter"}, task);
  EXPECT_TRUE(Contains(m, "exec controller 'chatter' at t = 0 s"));
  EXPECT_TRUE(Contains(m, "malformed reply: not JSON"));
  EXPECT_TRUE(Contains(m, "debug: step"));
  fs::remove_all(dir);
}

TEST_F(ExecControllerTest, WrongLengthIsRejected) {
  const std::string m = RunErrorOf(
      {.command = R"(read l; echo '{"type":"ready"}'; read l; echo '{"wrench":[1,2,3]}'; sleep 30)"},
      ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "at t = 0 s"));
  EXPECT_TRUE(Contains(m, "\"wrench\" has 3 entries, expected 6"));
}

TEST_F(ExecControllerTest, StderrOfACommandThatDiesIsInTheMessage) {
  const std::string m = RunErrorOf(
      {.command = R"(read l; echo '{"type":"ready"}'; read l; echo 'gain matrix is singular' >&2; exit 7)"},
      ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "at t = 0 s"));
  EXPECT_TRUE(Contains(m, "exited with status 7"));
  EXPECT_TRUE(Contains(m, "gain matrix is singular"));
}

TEST_F(ExecControllerTest, OnlyTheLastLinesOfAChattyStderrAreKept) {
  // 1 MB of stderr (far beyond a pipe's buffer) before ready: reading stderr alongside stdout
  // keeps the child from blocking; the message keeps the tail.
  const std::string script = Write("chatty.py", R"(import sys
for i in range(20000):
    print("noise line %05d" % i + 40 * ".", file=sys.stderr)
print('{"type":"ready"}', flush=True)
sys.stdin.readline()
sys.stdin.readline()
sys.exit(5)
)");
  const std::string m = RunErrorOf({.command = kPython + " " + script}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "exited with status 5"));
  EXPECT_TRUE(Contains(m, "noise line 19999"));
  EXPECT_FALSE(Contains(m, "noise line 00000"));
  EXPECT_LT(m.size(), 3000u);
}

TEST_F(ExecControllerTest, KilledBySignalAndReportedErrors) {
  std::string m =
      RunErrorOf({.command = R"(read l; echo '{"type":"ready"}'; read l; kill -9 $$)"}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "killed by signal 9"));
  m = RunErrorOf(
      {.command =
           R"(read l; echo '{"type":"ready"}'; read l; echo '{"type":"error","message":"diverged"}'; sleep 30)"},
      ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "at t = 0 s: it reported an error: diverged"));
  m = RunErrorOf({.command = R"(read l; echo '{"type":"ready","output":"thrust"}'; sleep 30)"},
                 ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "\"output\" must be \"wrench\" or \"commands\""));
  m = RunErrorOf({.command = R"(read l; echo '{"type":"ready","protocol":2}'; sleep 30)"}, ShortTask(1.0));
  EXPECT_TRUE(Contains(m, "protocol 2"));
}

TEST_F(ExecControllerTest, StopKillsAControllerThatIgnoresIt) {
  // Answers every step, ignores stop and the end of its stdin, and would sleep on.
  const std::string script = Write("stubborn.py", R"(import json, sys, time
for line in sys.stdin:
    m = json.loads(line)
    if m["type"] == "start":
        print(json.dumps({"type": "ready"}), flush=True)
    elif m["type"] == "step":
        print(json.dumps({"wrench": [0, 0, 0, 0, 0, 0]}), flush=True)
time.sleep(30)
)");
  ExecController c(BenchModel(), {.command = kPython + " " + script});
  const auto t0 = std::chrono::steady_clock::now();
  const ClosedLoopResult r = RunClosedLoop(BenchModel(), c, BenchAllocator(), ShortTask(0.1));
  EXPECT_EQ(r.samples(), 11);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
  ExpectGone(c.last_pid());
}

TEST_F(ExecControllerTest, CheckExecCommandNamesWhatCannotStart) {
  const auto message = [](const ExecOptions& o) -> std::string {
    try {
      CheckExecCommand(o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_TRUE(Contains(message({.command = "  "}), "empty"));
  EXPECT_TRUE(Contains(message({.command = "no-such-controller-xyz --gain 3"}),
                       "'no-such-controller-xyz' is not an executable found on PATH"));
  EXPECT_TRUE(Contains(message({.command = "/nonexistent/ctl.py"}), "'/nonexistent/ctl.py' does not exist"));
  const std::string plain = Write("plain.py", "print()\n");
  EXPECT_TRUE(Contains(message({.command = plain}), "is not executable"));
  EXPECT_TRUE(Contains(message({.command = "sleep 1", .step_timeout_s = 0.0}), "step_timeout_s"));
  EXPECT_TRUE(Contains(message({.command = "sleep 1", .start_timeout_s = NAN}), "start_timeout_s"));
  EXPECT_EQ(message({.command = "python3 " + kExamples + "/pd_controller.py"}), "");
  EXPECT_EQ(message({.command = "GAIN=2 exec sleep 1"}), "");
  EXPECT_EQ(message({.command = "exit 3"}), "");                      // a builtin
  EXPECT_EQ(message({.command = "no-such-program || sleep 1"}), "");  // shell syntax: the shell decides
}

TEST_F(ExecControllerTest, TypeBuildsExecControllersThroughTheFactory) {
  const ExecOptions o{.command = kPython + " " + kExamples + "/pd_controller.py", .label = "pd-py"};
  auto type = std::make_shared<const ControllerType>(ExecControllerType(o));
  EXPECT_EQ(type->name, "exec");
  EXPECT_EQ(type->presets, std::vector<std::string>{"default"});
  EXPECT_TRUE(type->gains.empty());
  EXPECT_EQ(type->origin, "exec: " + o.command);
  ControllerSpec spec;
  spec.type = "exec";
  spec.custom = type;
  std::unique_ptr<Controller> c = MakeController(spec, BenchModel());
  EXPECT_EQ(c->name(), "pd-py");
  EXPECT_NE(dynamic_cast<ExecController*>(c.get()), nullptr);
  const ClosedLoopResult r = RunClosedLoop(BenchModel(), *c, BenchAllocator(), ShortTask(0.2));
  EXPECT_LE((r.states - InProcessRun(ShortTask(0.2)).states).cwiseAbs().maxCoeff(), kPythonTolerance);

  auto bad =
      std::make_shared<const ControllerType>(ExecControllerType({.command = "no-such-controller-xyz"}));
  spec.custom = bad;
  EXPECT_THROW(MakeController(spec, BenchModel()), InputError);
}

}  // namespace
}  // namespace rovbench
