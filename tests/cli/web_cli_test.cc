// rovbench view and rovbench live as a user starts them: the URL line, the routes, a malformed file,
// bad flags, Ctrl-C. The page itself is tested in a browser (web/tests/); here a stand-in index.html.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>.
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "cli/run_cli.h"
#include "rovbench/io/results.h"
#include "test_util.h"

namespace rovbench {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using test::Contains;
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
  asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
  http::request<http::string_body> req{http::verb::get, target, 11};
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  return {static_cast<int>(res.result_int()), res.body()};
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

TEST_F(WebCliTest, LiveStreamsStatesAndStopsAtItsDuration) {
  Served live({"live", "--duration", "1", "--rate", "5"}, web_.string());
  ASSERT_GT(live.port(), 0) << live.output();
  asio::io_context ioc;
  beast::websocket::stream<beast::tcp_stream> ws(ioc);
  beast::get_lowest_layer(ws).connect(
      tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(live.port())));
  ws.handshake("127.0.0.1:" + std::to_string(live.port()), "/ws");
  beast::flat_buffer b;
  ws.read(b);
  const nlohmann::json hello = nlohmann::json::parse(beast::buffers_to_string(b.data()));
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["mode"], "manual");
  ws.text(true);
  ws.write(asio::buffer(std::string(R"({"type":"axes","axes":[1,0,0,0,0,0]})")));
  ws.write(asio::buffer(std::string(R"({"type":"axes","axes":[2,0,0,0,0,0]})")));
  ws.write(asio::buffer(std::string(R"({"type":"warp"})")));
  double last_t = -1.0;
  std::vector<std::string> errors;
  int states = 0;
  try {
    for (;;) {
      b.clear();
      ws.read(b);
      const nlohmann::json m = nlohmann::json::parse(beast::buffers_to_string(b.data()));
      if (m["type"] == "error") {
        errors.push_back(m["message"]);
      } else if (m["type"] == "state") {
        EXPECT_GE(m["t"].get<double>(), last_t);
        last_t = m["t"];
        ++states;
      }
    }
  } catch (const beast::system_error&) {
    // the server closed the connection at the end of its duration
  }
  EXPECT_GT(states, 3);
  EXPECT_GE(last_t, 0.5);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_TRUE(Contains(errors[0], "axes message: axes: entry 1 is 2"));
  EXPECT_TRUE(Contains(errors[1], "unknown message type 'warp'"));
  EXPECT_EQ(live.Stop(0), 0);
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
