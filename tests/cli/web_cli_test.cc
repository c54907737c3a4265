// rovbench view and rovbench live as a user starts them: the URL line, the routes, a malformed file,
// bad flags, Ctrl-C. The page itself is tested in a browser (web/tests/); here a stand-in index.html.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "cli/run_cli.h"
#include "rovbench/io/results.h"
#include "test_util.h"
#include "web/web_test_client.h"

namespace rovbench {
namespace {

namespace beast = web::loopback::beast;
using test::Contains;
using web::loopback::WsClient;
using Clock = std::chrono::steady_clock;
using test::RunCli;

// `rovbench ARGS` in the background with ROVBENCH_WEB_DIR = `web_dir`; reads its stdout until the
// URL line and keeps the process for the test to stop.
class Served {
 public:
  Served(const std::vector<std::string>& args, const std::string& web_dir) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      close(out[0]);
      setenv("ROVBENCH_WEB_DIR", web_dir.c_str(), 1);
      std::vector<char*> argv = {const_cast<char*>(ROVBENCH_CLI)};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(ROVBENCH_CLI, argv.data());
      _exit(127);
    }
    close(out[1]);
    fd_ = out[0];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    std::smatch m;
    static const std::regex url("serving http://127\\.0\\.0\\.1:([0-9]+)/");
    while (!std::regex_search(output_, m, url) && std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 200) <= 0) continue;
      char buf[512];
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) break;
      output_.append(buf, static_cast<std::size_t>(n));
    }
    if (std::regex_search(output_, m, url)) port_ = std::stoi(m[1]);
  }
  ~Served() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(fd_);
  }
  int port() const { return port_; }
  const std::string& output() const { return output_; }
  // The exit status after `sig` (0 = none, just wait), or -1 if it did not exit within 10 s.
  int Stop(int sig) {
    if (sig != 0) kill(pid_, sig);
    for (int i = 0; i < 1000; ++i) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  int port_ = 0;
  bool exited_ = false;
  std::string output_;
};

std::pair<int, std::string> Get(int port, const std::string& target) {
  const web::loopback::Reply r = web::loopback::Request(port, target);
  return {r.status, r.body};
}

// The next message of `type` ("state", "error", ...) from `ws`, others skipped; throws when none comes
// within 10 s.
nlohmann::json Next(WsClient& ws, const std::string& type) {
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < deadline) {
    nlohmann::json m = nlohmann::json::parse(ws.Read());
    if (m["type"] == type) return m;
  }
  throw std::runtime_error("no " + type + " message within 10 s");
}

class WebCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(web_);
    std::ofstream(web_ / "index.html") << "<!doctype html><title>stand-in</title>";
  }
  test::TempDir dir_;
  std::filesystem::path web_ = dir_.path() / "web";
};

TEST_F(WebCliTest, ViewServesTheResultAndStopsOnCtrlC) {
  ASSERT_EQ(RunCli("control --duration 3 --quiet --out " + dir_.Path("run.csv")).status, 0);
  Served view({"view", dir_.Path("run.csv"), "--port", "0"}, web_.string());
  ASSERT_GT(view.port(), 0) << view.output();
  const auto [status, body] = Get(view.port(), "/api/result");
  ASSERT_EQ(status, 200);
  const nlohmann::json j = nlohmann::json::parse(body);
  EXPECT_EQ(j["kind"], "closed-loop");
  EXPECT_EQ(j["t"].size(), 301u);  // 3 s at 100 Hz, both ends
  ASSERT_EQ(j["targets"].size(), 1u);
  EXPECT_EQ(j["targets"][0][0], 2.0);  // the book's set-point
  EXPECT_EQ(nlohmann::json::parse(Get(view.port(), "/api/session").second)["mode"], "view");
  EXPECT_EQ(Get(view.port(), "/").first, 200);
  EXPECT_EQ(Get(view.port(), "/run.csv").first, 404);  // only through /api/result
  EXPECT_EQ(view.Stop(SIGINT), 0);
}

TEST_F(WebCliTest, AMalformedResultIsAnErrorPageNotABlankOne) {
  std::ofstream(dir_.Path("bad.csv"))
      << "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1\n0,0,0,0,0,0,0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,x,0,0,0,0,0,0,0\n";
  Served view({"view", dir_.Path("bad.csv")}, web_.string());
  ASSERT_GT(view.port(), 0) << view.output();
  const auto [status, body] = Get(view.port(), "/api/result");
  EXPECT_EQ(status, 422);
  const std::string error = nlohmann::json::parse(body)["error"];
  EXPECT_TRUE(Contains(error, "bad.csv:3:"));
  EXPECT_TRUE(Contains(error, "column 7 (psi)"));
  // Fixed while it runs: the next load shows the run.
  SimulationResult r;
  r.t = VecX::LinSpaced(3, 0.0, 0.2);
  r.states = MatX::Zero(12, 3);
  r.commands = MatX::Zero(1, 3);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a new time stamp
  WriteResultCsv(r, dir_.Path("bad.csv"));
  EXPECT_EQ(Get(view.port(), "/api/result").first, 200);
  EXPECT_EQ(view.Stop(SIGTERM), 0);
}

TEST_F(WebCliTest, LiveStreamsStatesAndAnswersBadMessages) {
  Served live({"live", "--rate", "5"}, web_.string());
  ASSERT_GT(live.port(), 0) << live.output();
  WsClient ws(live.port(), "");
  const nlohmann::json hello = nlohmann::json::parse(ws.Read());
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["mode"], "manual");
  ws.Write(R"({"type":"axes","axes":[1,0,0,0,0,0]})");
  ws.Write(R"({"type":"axes","axes":[2,0,0,0,0,0]})");
  ws.Write(R"({"type":"warp"})");
  // Read until both replies and half a simulated second of states have come, however long the
  // machine takes (each read waits 5 s at most).
  double last_t = -1.0;
  std::vector<std::string> errors;
  int states = 0;
  while (errors.size() < 2 || states <= 3 || last_t < 0.5) {
    const nlohmann::json m = nlohmann::json::parse(ws.Read());
    if (m["type"] == "error") {
      errors.push_back(m["message"]);
    } else if (m["type"] == "state") {
      EXPECT_GE(m["t"].get<double>(), last_t);
      last_t = m["t"];
      ++states;
    }
    ASSERT_LE(errors.size(), 2u) << errors.back();
  }
  EXPECT_TRUE(Contains(errors[0], "axes message: axes: entry 1 is 2"));
  EXPECT_TRUE(Contains(errors[1], "unknown message type 'warp'"));
  EXPECT_EQ(live.Stop(SIGINT), 0);
}

TEST_F(WebCliTest, LiveStopsAtItsDuration) {
  const Clock::time_point t0 = Clock::now();
  Served live({"live", "--duration", "1", "--rate", "5"}, web_.string());
  ASSERT_GT(live.port(), 0) << live.output();
  // A client that gets in before the end (likely, not certain: the run lasts 0.2 s) sees no state past
  // the duration, then the server closes the connection.
  try {
    WsClient ws(live.port(), "");
    std::string text;
    beast::error_code ec;
    while (!(ec = ws.TryRead(text, std::chrono::seconds(10)))) {
      const nlohmann::json m = nlohmann::json::parse(text);
      if (m["type"] == "state") {
        EXPECT_LE(m["t"].get<double>(), 1.0 + 1e-9);
      }
    }
    EXPECT_NE(ec, web::loopback::asio::error::timed_out);
  } catch (const beast::system_error&) {
    // it had stopped already
  }
  EXPECT_EQ(live.Stop(0), 0);  // by itself, without a signal
  // 1 s of simulated time at 5x real time cannot end sooner.
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - t0).count(), 0.2);
}

TEST_F(WebCliTest, LiveDeadManZeroesHeldAxesAndResetStartsAgain) {
  Served live({"live"}, web_.string());  // real time: the dead-man is 0.5 s
  ASSERT_GT(live.port(), 0) << live.output();
  WsClient ws(live.port(), "");
  ASSERT_EQ(nlohmann::json::parse(ws.Read())["type"], "hello");
  // Full surge, repeated as the page does every 100 ms, until a state shows it held and the
  // thrusters driven (the state that first shows the axes may come before the next step).
  const auto driven = [](const nlohmann::json& state) {
    double push = 0.0;
    for (const auto& u : state["u"]) push += std::abs(u.get<double>());
    return state["axes"][0] == 1.0 && push > 0.0;
  };
  nlohmann::json m;
  bool held = false;
  auto deadline = Clock::now() + std::chrono::seconds(10);
  while (!held) {
    ASSERT_LT(Clock::now(), deadline) << "the axes never drove the thrusters: " << m;
    ws.Write(R"({"type":"axes","axes":[1,0,0,0,0,0]})");
    const auto next_send = Clock::now() + std::chrono::milliseconds(100);
    while (!held && Clock::now() < next_send) held = driven(m = Next(ws, "state"));
  }
  // Then silence, as from a page closed with the key held: the server lets go.
  deadline = Clock::now() + std::chrono::seconds(10);
  while ((m = Next(ws, "state"))["axes"][0] != 0.0) ASSERT_LT(Clock::now(), deadline) << "no dead-man";
  EXPECT_EQ(m["axes"], nlohmann::json::array({0, 0, 0, 0, 0, 0}));
  for (const auto& u : m["u"]) EXPECT_EQ(u, 0.0) << m;
  EXPECT_GT(m["nu"][0].get<double>(), 0.0);  // coasting forward
  const double x = m["eta"][0], t = m["t"];
  EXPECT_GT(x, 0.0);
  // Reset: the states start again from time 0 at the initial pose.
  ws.Write(R"({"type":"reset"})");
  double last_t = t;
  deadline = Clock::now() + std::chrono::seconds(10);
  while ((m = Next(ws, "state"))["t"].get<double>() >= last_t) {
    ASSERT_LT(Clock::now(), deadline) << "no reset";
    last_t = m["t"];
  }
  EXPECT_LT(m["t"].get<double>(), 1.0);
  EXPECT_LT(std::abs(m["eta"][0].get<double>()), 0.1 * x) << m;
  EXPECT_LT(std::abs(m["nu"][0].get<double>()), 1e-3) << m;
  EXPECT_EQ(m["axes"], nlohmann::json::array({0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(live.Stop(SIGINT), 0);
}

TEST(WebCli, BadFlagsAndFilesExitWithStatus2) {
  auto r = RunCli("view /nonexistent/run.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(Contains(r.output, "/nonexistent/run.csv: no such file"));
  r = RunCli(std::string("view ") + ROVBENCH_SOURCE_DIR + "/README.md --port 70000");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(Contains(r.output, "--port: 70000"));
  r = RunCli("live --rate 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(Contains(r.output, "--rate"));
  r = RunCli("live --preset book");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(Contains(r.output, "--preset: needs --controller"));
  r = RunCli("live --controller warp-drive");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(Contains(r.output, "warp-drive"));
}

}  // namespace
}  // namespace rovbench
