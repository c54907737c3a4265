// The viewer's server under load and abuse (docs/viewer.md, "Limits"): many connections, a request
// never finished, a WebSocket flood, a client that never reads, an oversized message, the client
// limit, and the security headers on every kind of answer. In each, a well-behaved client is served
// throughout. Nothing here measures speed (benchmarks/server_load.cc does); the time windows are
// seconds wide and only bound how long a test may wait.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/web/server.h"
#include "test_util.h"
#include "web/web_test_client.h"

namespace rovbench::web {
namespace {

using loopback::HttpConnection;
using loopback::Reply;
using loopback::Request;
using loopback::RunFor;
using loopback::WsClient;
namespace asio = loopback::asio;
namespace beast = loopback::beast;
namespace http = loopback::http;
namespace websocket = loopback::websocket;
using tcp = loopback::tcp;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Waits up to 5 s for `done`, polling; returns whether it came true.
template <class Pred>
bool Eventually(Pred done) {
  const auto deadline = Clock::now() + 5s;
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

std::size_t OpenFds() {
  std::size_t n = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/self/fd");
       it != std::filesystem::directory_iterator(); ++it)
    ++n;
  return n;
}

std::string Origin(int port) { return "http://127.0.0.1:" + std::to_string(port); }

class ServerLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_.path() / "web";
    std::filesystem::create_directories(dir_ / "assets");
    std::ofstream(dir_ / "index.html") << "<!doctype html><title>viewer</title>";
    std::ofstream(dir_ / "assets" / "main.js") << "export const x = 1;";
  }
  test::TempDir tmp_;
  std::filesystem::path dir_;
};

// Many raw connections on one io_context (an io_context per connection would cost three more file
// descriptors each). Connects and small writes on loopback do not block; reads go through RunFor.
class Crowd {
 public:
  explicit Crowd(int port) : port_(port) {}
  tcp::socket& Open() {
    sockets_.emplace_back(ioc_);
    sockets_.back().connect(loopback::Loopback(port_));
    return sockets_.back();
  }
  void Send(tcp::socket& s, const std::string& bytes) {
    beast::error_code ignored;  // a refused connection may be reset already
    asio::write(s, asio::buffer(bytes), ignored);
  }
  // What the server sent on `s` until it closed it, within 5 s; `closed` tells whether it did.
  std::string ReadToClose(tcp::socket& s, bool& closed) {
    std::string all;
    char buf[4096];
    for (;;) {
      std::size_t n = 0;
      const beast::error_code ec = RunFor(ioc_, s, loopback::kIoLimit, [&](auto handler) {
        s.async_read_some(asio::buffer(buf), [&n, handler](beast::error_code e, std::size_t got) mutable {
          n = got;
          handler(e);
        });
      });
      all.append(buf, n);
      if (ec) {
        closed = ec != asio::error::timed_out;
        return all;
      }
    }
  }
  std::size_t size() const { return sockets_.size(); }
  void CloseAll() { sockets_.clear(); }

 private:
  int port_;
  asio::io_context ioc_;
  std::deque<tcp::socket> sockets_;  // Open's references stay valid
};

TEST_F(ServerLimitsTest, KeepsAnsweringAClientThrough500ConnectionsAndRefusesPastItsLimit) {
  constexpr std::size_t kLimit = 64;
  Server server({.port = 0, .web_dir = dir_.string(), .max_connections = kLimit});
  server.Start();
  const int port = server.port();
  HttpConnection client(port);  // well-behaved: keep-alive, connected before the crowd
  ASSERT_EQ(client.Request("/").status, 200);
  const std::size_t fds_before = OpenFds();
  const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  Crowd crowd(port);
  for (int i = 0; i < 500; ++i) {
    tcp::socket& s = crowd.Open();
    // A third send a whole request and never read the answer, a third stop mid-request, a third
    // say nothing.
    if (i % 3 == 0) crowd.Send(s, "GET / HTTP/1.1\r\n" + host + "\r\n");
    if (i % 3 == 1) crowd.Send(s, "GET /assets/main.js HTTP/1.1\r\n" + host);
    if (i % 50 == 49) {
      ASSERT_EQ(client.Request("/").status, 200) << "after " << i + 1 << " connections";
      EXPECT_LE(server.connections(), kLimit);
    }
  }
  EXPECT_TRUE(Eventually([&] { return server.connections() == kLimit; })) << server.connections();
  // This process holds both ends: the crowd's 500 and the server's at most kLimit - 1 more.
  EXPECT_LE(OpenFds(), fds_before + crowd.size() + kLimit + 4);
  EXPECT_EQ(client.Request("/assets/main.js").status, 200);

  // The last of the crowd said nothing and came past the limit: it was answered 503 and closed.
  tcp::socket& last = crowd.Open();
  bool closed = false;
  const std::string refused = crowd.ReadToClose(last, closed);
  EXPECT_TRUE(closed);
  EXPECT_EQ(refused.rfind("HTTP/1.1 503", 0), 0u) << refused;
  EXPECT_NE(refused.find("too many connections"), std::string::npos);

  crowd.CloseAll();
  EXPECT_TRUE(Eventually([&] { return server.connections() == 1; })) << server.connections();
  EXPECT_EQ(Request(port, "/").status, 200);  // a new connection is served again
  EXPECT_EQ(client.Request("/").status, 200);
}

TEST_F(ServerLimitsTest, ARequestNeverFinishedIsClosedAfterTheRequestTimeout) {
  constexpr double kTimeout = 0.5;
  Server server({.port = 0, .web_dir = dir_.string(), .request_timeout_s = kTimeout});
  server.Start();
  const int port = server.port();
  const Clock::time_point t0 = Clock::now();  // before the server can have started either timer
  HttpConnection unfinished(port), silent(port);
  ASSERT_FALSE(unfinished.SendRaw("GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\nX-A"));
  // Meanwhile a well-behaved client (a connection per request) is answered.
  while (SecondsSince(t0) < 2 * kTimeout) {
    EXPECT_EQ(Request(port, "/").status, 200);
    std::this_thread::sleep_for(50ms);
  }
  for (HttpConnection* c : {&unfinished, &silent}) {
    const beast::error_code ec = c->WaitForClose(5s);
    EXPECT_TRUE(ec == asio::error::eof || ec == asio::error::connection_reset) << ec.message();
  }
  EXPECT_GE(SecondsSince(t0), 0.9 * kTimeout);
  EXPECT_TRUE(Eventually([&] { return server.connections() == 0; })) << server.connections();
  EXPECT_EQ(Request(port, "/").status, 200);
}

TEST_F(ServerLimitsTest, AWebSocketFlooderHasItsExcessDroppedAndIsToldOnce) {
  constexpr double kRate = 50;
  Server server({.port = 0, .web_dir = dir_.string(), .max_messages_per_second = kRate});
  std::atomic<int> floods{0};
  server.EnableWebSocket(
      [&](const std::string& text) -> std::optional<std::string> {
        if (text.rfind("ping", 0) == 0) return "pong" + text.substr(4);
        ++floods;
        return std::nullopt;
      },
      [] { return std::string("hello"); });
  server.Start();
  const int port = server.port();
  WsClient flooder(port, ""), client(port, "");
  ASSERT_EQ(flooder.Read(), "hello");
  ASSERT_EQ(client.Read(), "hello");

  const Clock::time_point t0 = Clock::now();
  std::atomic<bool> flooding{true};
  int sent = 0;
  std::string flood_error;
  std::thread flood([&] {
    try {
      while (flooding) {
        flooder.Write("flood");
        ++sent;
      }
    } catch (const std::exception& e) {
      flood_error = e.what();
    }
  });
  // The well-behaved client, at 20 messages a second, is answered every time during the flood.
  for (int i = 0; i < 10; ++i) {
    client.Write("ping " + std::to_string(i));
    EXPECT_EQ(client.Read(), "pong " + std::to_string(i));
    std::this_thread::sleep_for(50ms);
  }
  flooding = false;
  flood.join();
  ASSERT_EQ(flood_error, "");
  const double flood_s = SecondsSince(t0);

  // Not closed: once the flood is over (and a second has passed) its messages are taken again.
  std::this_thread::sleep_for(1s);
  flooder.Write("ping again");
  int notices = 0;
  std::string got;
  while ((got = flooder.Read()) != "pong again") {
    EXPECT_NE(got.find("too many messages: more than 50 a second"), std::string::npos) << got;
    ++notices;
  }
  const double elapsed = SecondsSince(t0);
  EXPECT_GE(notices, 1);
  EXPECT_LE(notices, 1 + std::ceil(flood_s));  // one a second at most
  // A full bucket (50) to start with, then 50 a second.
  EXPECT_GE(floods, 50);
  EXPECT_LE(floods, 50 + kRate * elapsed + 1);
  EXPECT_GT(sent, floods + 100) << "the flood was too slow to test the limit";
}

TEST_F(ServerLimitsTest, AClientThatNeverReadsIsDroppedAndTheOthersKeepReceiving) {
  Server server({.port = 0, .web_dir = dir_.string(), .send_timeout_s = 1.0});
  server.EnableWebSocket([](const std::string&) { return std::nullopt; },
                         [] { return std::string("hello"); });
  server.Start();
  const int port = server.port();
  WsClient client(port, "");
  WsClient stuck(port, "", /*receive_buffer=*/4096);  // never reads, not even the hello
  ASSERT_EQ(client.Read(), "hello");
  ASSERT_TRUE(Eventually([&] { return server.clients() == 2; }));

  // Broadcasts of 32 kB fill the stuck client's socket buffers within a few megabytes; its queue
  // then loses its oldest messages, and a second after its send stalled it is dropped.
  const std::string payload(32 * 1024, 'x');
  const Clock::time_point t0 = Clock::now();
  int sent = 0, last = -1;
  while (server.clients() == 2 && SecondsSince(t0) < 10) {
    server.Broadcast(std::to_string(sent++) + ":" + payload);
    const std::string got = client.Read();
    const int seq = std::stoi(got.substr(0, got.find(':')));
    EXPECT_GT(seq, last);
    last = seq;
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(server.clients(), 1u) << "after " << sent << " broadcasts";
  server.Broadcast("after");
  std::string got;
  while ((got = client.Read()) != "after") {
  }
  // The stuck client finds its connection closed once it reads what its buffers held.
  beast::error_code ec;
  for (std::string text; !ec;) ec = stuck.TryRead(text, 5s);
  EXPECT_NE(ec, asio::error::timed_out);
  EXPECT_TRUE(Eventually([&] { return server.connections() == 1; })) << server.connections();
}

TEST_F(ServerLimitsTest, ASlowReaderLosesItsOldestMessagesNotItsNewest) {
  Server server({.port = 0, .web_dir = dir_.string()});
  server.EnableWebSocket([](const std::string&) { return std::nullopt; },
                         [] { return std::string("hello"); });
  server.Start();
  WsClient slow(server.port(), "", /*receive_buffer=*/4096);
  ASSERT_EQ(slow.Read(), "hello");
  ASSERT_TRUE(Eventually([&] { return server.clients() == 1; }));
  // 400 x 32 kB is far more than the socket buffers hold (4 MB at most here), so the queue must drop.
  const std::string payload(32 * 1024, 'x');
  constexpr int kMessages = 400;
  for (int i = 0; i < kMessages; ++i) server.Broadcast(std::to_string(i) + ":" + payload);
  std::this_thread::sleep_for(500ms);  // lets the server queue them all before anything is read
  int received = 0, last = -1;
  while (last != kMessages - 1) {
    const std::string got = slow.Read();
    const int seq = std::stoi(got.substr(0, got.find(':')));
    ASSERT_GT(seq, last);
    last = seq;
    ++received;
  }
  EXPECT_LT(received, kMessages);
  EXPECT_EQ(server.clients(), 1u);  // slow, not stuck: it stays
}

TEST_F(ServerLimitsTest, AMessageOverTheCapClosesItsClientOnly) {
  Server server({.port = 0, .web_dir = dir_.string(), .max_message_bytes = 1024});
  server.EnableWebSocket(
      [](const std::string& text) -> std::optional<std::string> {
        return "got " + std::to_string(text.size());
      },
      [] { return std::string("hello"); });
  server.Start();
  WsClient big(server.port(), ""), other(server.port(), "");
  ASSERT_EQ(big.Read(), "hello");
  ASSERT_EQ(other.Read(), "hello");
  big.Write(std::string(1024, 'a'));
  EXPECT_EQ(big.Read(), "got 1024");  // the cap itself is accepted
  big.Write(std::string(1025, 'a'));
  std::string text;
  EXPECT_EQ(big.TryRead(text), websocket::error::closed);
  EXPECT_EQ(big.reason().code, websocket::close_code::too_big);
  other.Write("x");
  EXPECT_EQ(other.Read(), "got 1");
  EXPECT_TRUE(Eventually([&] { return server.clients() == 1; }));
}

TEST_F(ServerLimitsTest, TheClientLimitAnswers503UntilAClientLeaves) {
  Server server({.port = 0, .web_dir = dir_.string(), .max_clients = 2});
  server.EnableWebSocket([](const std::string&) { return std::nullopt; },
                         [] { return std::string("hello"); });
  server.Start();
  const int port = server.port();
  auto first = std::make_unique<WsClient>(port, Origin(port));
  WsClient second(port, Origin(port));
  ASSERT_EQ(first->Read(), "hello");
  ASSERT_EQ(second.Read(), "hello");
  ASSERT_TRUE(Eventually([&] { return server.clients() == 2; }));
  const Reply refused = loopback::Upgrade(port, Origin(port));
  EXPECT_EQ(refused.status, 503);
  EXPECT_EQ(refused.Header("Connection"), "close");
  first->Drop();
  first.reset();
  ASSERT_TRUE(Eventually([&] { return server.clients() == 1; }));
  WsClient third(port, Origin(port));
  EXPECT_EQ(third.Read(), "hello");
  EXPECT_EQ(server.clients(), 2u);
}

TEST_F(ServerLimitsTest, EveryAnswerCarriesTheSecurityHeaders) {
  Server server({.port = 0, .web_dir = dir_.string(), .max_clients = 1});
  server.AddRoute("/api/ok", [] { return HttpResponse{200, "application/json", "{}"}; });
  server.AddRoute("/api/bad", []() -> HttpResponse { throw std::runtime_error("broken"); });
  server.EnableWebSocket([](const std::string&) { return std::nullopt; },
                         [] { return std::string("hello"); });
  server.Start();
  const int port = server.port();
  int checked = 0;
  const auto check = [&checked](const std::string& what, const Reply& r, int status) {
    ++checked;
    EXPECT_EQ(r.status, status) << what;
    EXPECT_EQ(r.Header("Content-Security-Policy").rfind("default-src 'self'", 0), 0u) << what;
    EXPECT_NE(r.Header("Content-Security-Policy").find("frame-ancestors 'none'"), std::string::npos) << what;
    EXPECT_EQ(r.Header("X-Content-Type-Options"), "nosniff") << what;
    EXPECT_EQ(r.Header("Referrer-Policy"), "no-referrer") << what;
    EXPECT_EQ(r.Header("Cache-Control"), "no-store") << what;
  };
  check("page", Request(port, "/"), 200);
  check("asset", Request(port, "/assets/main.js"), 200);
  check("route", Request(port, "/api/ok"), 200);
  check("HEAD", Request(port, "/", http::verb::head), 200);
  check("unknown path", Request(port, "/nothing"), 404);
  check("POST", Request(port, "/", http::verb::post), 405);
  check("foreign Host", Request(port, "/", http::verb::get, "evil.example"), 403);
  check("route that throws", Request(port, "/api/bad"), 500);
  check("upgrade", loopback::Upgrade(port, ""), 101);  // its connection closes on return
  ASSERT_TRUE(Eventually([&] { return server.clients() == 0; }));
  WsClient only(port, "");  // takes the one client's place
  ASSERT_TRUE(Eventually([&] { return server.clients() == 1; }));
  check("upgrade past max_clients", loopback::Upgrade(port, ""), 503);
  check("upgrade from a foreign Origin", loopback::Upgrade(port, "http://evil.example"), 403);
  check("upgrade elsewhere", loopback::Upgrade(port, "", "/other"), 404);
  Server full({.port = 0, .web_dir = dir_.string(), .max_connections = 1});
  full.Start();
  HttpConnection holder(full.port());
  ASSERT_TRUE(Eventually([&] { return full.connections() == 1; }));
  check("connection past max_connections", HttpConnection(full.port()).ReadReply(), 503);
  EXPECT_EQ(checked, 13);
}

TEST_F(ServerLimitsTest, RefusesOptionsOutOfRange) {
  const std::string web = dir_.string();
  EXPECT_THROW(Server({.web_dir = web, .max_connections = 0}), InputError);
  for (const double bad : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    EXPECT_THROW(Server({.web_dir = web, .request_timeout_s = bad}), InputError) << bad;
    EXPECT_THROW(Server({.web_dir = web, .max_messages_per_second = bad}), InputError) << bad;
    EXPECT_THROW(Server({.web_dir = web, .send_timeout_s = bad}), InputError) << bad;
  }
  EXPECT_NO_THROW(Server({.web_dir = web, .request_timeout_s = 1e300, .send_timeout_s = 1e300}));
}

}  // namespace
}  // namespace rovbench::web
