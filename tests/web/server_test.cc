// The viewer's server: what it serves, what it refuses, and its WebSocket, through a real TCP
// client on the loopback interface.
#include "rovbench/web/server.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "rovbench/common/errors.h"
#include "test_util.h"
#include "web/web_test_client.h"

namespace rovbench::web {
namespace {

using loopback::HttpConnection;
using loopback::Reply;
using loopback::Request;
using loopback::UpgradeStatus;
using loopback::WsClient;
namespace http = loopback::http;
namespace beast = loopback::beast;

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The page is web/ inside the temporary directory, with a file beside it that traversal would reach.
    dir_ = tmp_.path() / "web";
    std::filesystem::create_directories(dir_ / "assets");
    std::ofstream(dir_ / "index.html") << "<!doctype html><title>viewer</title>";
    std::ofstream(dir_ / "assets" / "main.js") << "export const x = 1;";
    std::ofstream(tmp_.path() / "web_secret.txt") << "secret";
  }
  test::TempDir tmp_;
  std::filesystem::path dir_;
};

TEST_F(ServerTest, ServesThePageItsAssetsAndItsRoutes) {
  Server server({.port = 0, .web_dir = dir_.string()});
  server.AddRoute("/api/result", [] { return HttpResponse{200, "application/json", R"({"ok":true})"}; });
  server.Start();
  const Reply index = Request(server.port(), "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.body, "<!doctype html><title>viewer</title>");
  EXPECT_EQ(index.Header("Content-Type"), "text/html; charset=utf-8");
  const Reply js = Request(server.port(), "/assets/main.js?v=3");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.Header("Content-Type"), "text/javascript; charset=utf-8");
  const Reply api = Request(server.port(), "/api/result");
  EXPECT_EQ(api.status, 200);
  EXPECT_EQ(api.body, R"({"ok":true})");
  const Reply head = Request(server.port(), "/", http::verb::head);
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.Header("Content-Length"), "36");
  EXPECT_TRUE(head.body.empty());
  EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");
}

TEST_F(ServerTest, ListensOnTheLoopbackAddressOnly) {
  Server server({.port = 0, .web_dir = dir_.string()});
  // /proc/net/tcp lists listening sockets as hex local_address:port; 0100007F is 127.0.0.1.
  std::ifstream tcp_table("/proc/net/tcp");
  ASSERT_TRUE(tcp_table) << "no /proc/net/tcp";
  char port_hex[8];
  std::snprintf(port_hex, sizeof port_hex, "%04X", server.port());
  std::string line, found;
  while (std::getline(tcp_table, line)) {
    std::istringstream cells(line);
    std::string slot, local, remote, state;
    cells >> slot >> local >> remote >> state;
    if (state == "0A" && local.size() > 5 && local.substr(local.size() - 4) == port_hex) found = local;
  }
  EXPECT_EQ(found, std::string("0100007F:") + port_hex);
}

TEST_F(ServerTest, RefusesTraversalUnknownPathsOtherMethodsAndForeignHosts) {
  Server server({.port = 0, .web_dir = dir_.string()});
  server.Start();
  for (const std::string target :
       {"/../web_secret.txt", "/assets/../../web_secret.txt", "/%2e%2e/web_secret.txt",
        "/assets/%2E%2E%2F%2E%2E%2Fweb_secret.txt", "/..%5cweb_secret.txt", "/..\\web_secret.txt",
        "/index.html%00.js", "/./index.html", "/nothing.html", "/assets/", "/assets", "/%zz",
        "http://127.0.0.1/index.html", "/etc/passwd"}) {
    const Reply r = Request(server.port(), target);
    EXPECT_EQ(r.status, 404) << target;
    EXPECT_EQ(r.body.find("secret"), std::string::npos) << target;
  }
  EXPECT_EQ(Request(server.port(), "/", http::verb::post).status, 405);
  EXPECT_EQ(Request(server.port(), "/", http::verb::put).status, 405);
  // A page of another site that made its name resolve to 127.0.0.1 (DNS rebinding) sends its Host.
  EXPECT_EQ(Request(server.port(), "/", http::verb::get, "evil.example:80").status, 403);
  EXPECT_EQ(Request(server.port(), "/", http::verb::get, "localhost:" + std::to_string(server.port())).status,
            200);
}

TEST_F(ServerTest, ARouteThatThrowsAnswers500AndTheServerGoesOn) {
  Server server({.port = 0, .web_dir = dir_.string()});
  server.AddRoute("/api/bad", []() -> HttpResponse { throw std::runtime_error("broken"); });
  server.Start();
  const Reply r = Request(server.port(), "/api/bad");
  EXPECT_EQ(r.status, 500);
  EXPECT_NE(r.body.find("broken"), std::string::npos);
  EXPECT_EQ(Request(server.port(), "/").status, 200);
}

TEST_F(ServerTest, WithoutAPageItNeedsItsIndex) {
  std::filesystem::remove(dir_ / "index.html");
  EXPECT_THROW(Server({.port = 0, .web_dir = dir_.string()}), RunError);
  EXPECT_THROW(Server({.port = 70000, .web_dir = ""}), InputError);
}

TEST_F(ServerTest, APortInUseIsARunError) {
  Server first({.port = 0, .web_dir = dir_.string()});
  EXPECT_THROW(Server({.port = first.port(), .web_dir = dir_.string()}), RunError);
}

TEST_F(ServerTest, WebSocketChecksTheOriginAndThePath) {
  Server server({.port = 0, .web_dir = dir_.string()});
  server.EnableWebSocket([](const std::string&) { return std::nullopt; },
                         [] { return std::string("hello"); });
  server.Start();
  const int port = server.port();
  EXPECT_EQ(UpgradeStatus(port, "http://evil.example"), 403);
  EXPECT_EQ(UpgradeStatus(port, "http://127.0.0.1:1"), 403);
  EXPECT_EQ(UpgradeStatus(port, "null"), 403);  // a sandboxed frame or a file:// page
  EXPECT_EQ(UpgradeStatus(port, "http://127.0.0.1:" + std::to_string(port), "/other"), 404);
  EXPECT_EQ(UpgradeStatus(port, "http://127.0.0.1:" + std::to_string(port)), 101);
  WsClient own(port, "http://127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(own.Read(), "hello");
  WsClient localhost(port, "http://localhost:" + std::to_string(port));
  EXPECT_EQ(localhost.Read(), "hello");
  WsClient no_origin(port, "");
  EXPECT_EQ(no_origin.Read(), "hello");
}

TEST_F(ServerTest, WebSocketIsOffUnlessEnabled) {
  Server server({.port = 0, .web_dir = dir_.string()});
  server.Start();
  EXPECT_EQ(UpgradeStatus(server.port(), ""), 404);
}

TEST_F(ServerTest, RepliesBroadcastsAndSurvivesAClientThatGoes) {
  Server server({.port = 0, .web_dir = dir_.string(), .max_clients = 2});
  server.EnableWebSocket(
      [](const std::string& text) -> std::optional<std::string> {
        if (text == "ping") return std::string("pong");
        return std::nullopt;
      },
      [] { return std::string("hello"); });
  server.Start();
  const int port = server.port();
  const std::string origin = "http://127.0.0.1:" + std::to_string(port);
  auto first = std::make_unique<WsClient>(port, origin);
  WsClient second(port, origin);
  EXPECT_EQ(first->Read(), "hello");
  EXPECT_EQ(second.Read(), "hello");
  for (int i = 0; i < 50 && server.clients() < 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(UpgradeStatus(port, origin), 503);  // max_clients = 2
  second.Write("ping");
  EXPECT_EQ(second.Read(), "pong");
  // Broadcasts reach both; then the first vanishes without a close frame.
  server.Broadcast("state 1");
  EXPECT_EQ(first->Read(), "state 1");
  EXPECT_EQ(second.Read(), "state 1");
  first->Drop();
  first.reset();
  for (int i = 0; i < 100 && server.clients() > 1; ++i) {
    server.Broadcast("tick");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(server.clients(), 1u);
  server.Broadcast("state 2");
  std::string got;
  while ((got = second.Read()) == "tick") {
  }
  EXPECT_EQ(got, "state 2");
  EXPECT_EQ(Request(port, "/").status, 200);
}

TEST_F(ServerTest, StopReturnsWithClientsConnected) {
  Server server({.port = 0, .web_dir = dir_.string()});
  server.EnableWebSocket([](const std::string&) { return std::nullopt; },
                         [] { return std::string("hello"); });
  server.Start();
  WsClient client(server.port(), "");
  EXPECT_EQ(client.Read(), "hello");
  // An idle keep-alive HTTP connection too.
  HttpConnection idle(server.port());
  server.Stop();
  EXPECT_THROW(client.Read(), beast::system_error);
  server.Stop();  // idempotent
}

TEST(SafeRequestPath, DecodesAndRejects) {
  EXPECT_EQ(SafeRequestPath("/"), "/");
  EXPECT_EQ(SafeRequestPath("/assets/a%20b.js?x=1#f"), "/assets/a b.js");
  EXPECT_EQ(SafeRequestPath("/a..b/c"), "/a..b/c");  // dots inside a name are a name
  EXPECT_FALSE(SafeRequestPath("/../x"));
  EXPECT_FALSE(SafeRequestPath("/a/.."));
  EXPECT_FALSE(SafeRequestPath("/%2E%2e/x"));
  EXPECT_FALSE(SafeRequestPath("/a%2f..%2fb"));
  EXPECT_FALSE(SafeRequestPath("/a\\b"));
  EXPECT_FALSE(SafeRequestPath("/a%5cb"));
  EXPECT_FALSE(SafeRequestPath("/a%00"));
  EXPECT_FALSE(SafeRequestPath("/a%2"));
  EXPECT_FALSE(SafeRequestPath("/a%g0"));
  EXPECT_FALSE(SafeRequestPath("a"));
  EXPECT_FALSE(SafeRequestPath(""));
}

TEST(ContentTypeFor, KnowsThePagesFiles) {
  EXPECT_EQ(ContentTypeFor("/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("/assets/index-abc.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("/assets/index.css"), "text/css; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("/x.bin"), "application/octet-stream");
  EXPECT_EQ(ContentTypeFor("/noext"), "application/octet-stream");
}

}  // namespace
}  // namespace rovbench::web
