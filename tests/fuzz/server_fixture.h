// The server the two server fuzz targets talk to: the viewer's Server on a free loopback port with a
// small page, an API route, a route that throws, and /ws speaking the live protocol to a manual-mode
// LiveSimulation, the way `rovbench live` wires it (apps/rovbench/cmd_live.cc).
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>

#include "fuzz_util.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/web/live_protocol.h"
#include "rovbench/web/server.h"

namespace rovbench::fuzz {

struct LiveServer {
  Model model = MakeModel(BenchmarkVehicle());
  LiveSimulation sim{model, nullptr, LiveOptions{}};
  std::unique_ptr<web::Server> server;

  LiveServer() {
    namespace fs = std::filesystem;
    const fs::path page = WorkDir() / "page";
    fs::create_directories(page / "assets");
    std::ofstream(page / "index.html") << "<!doctype html><title>fuzz</title>\n";
    std::ofstream(page / "assets" / "app.js") << "console.log(1);\n";
    web::ServerOptions options;
    options.web_dir = page.string();
    // One input is sent at once, faster than any client types: the rate limit (200 a second by
    // default) would drop most of it before the handler, which is what is fuzzed here. The limit
    // itself is tested in tests/web/server_limits_test.cc.
    options.max_messages_per_second = 1e9;
    // The client of an input waits up to 5 s for the server to end the connection; the server's own
    // waits (a request, a WebSocket closing handshake, a send) are kept well below that.
    options.request_timeout_s = 1.0;
    options.send_timeout_s = 1.0;
    server = std::make_unique<web::Server>(options);
    server->AddRoute("/api/session", [] { return web::HttpResponse{200, "application/json", "{}"}; });
    server->AddRoute("/api/fail", []() -> web::HttpResponse { throw RunError("route failed"); });
    // The handler runs on the server thread only, so the simulation needs no lock.
    server->EnableWebSocket(
        [this](const std::string& text) -> std::optional<std::string> {
          try {
            web::ApplyLiveMessage(web::ParseLiveMessage(text, model.vehicle.thruster_count()), sim);
          } catch (const InputError& e) {
            return web::LiveErrorJson(e.what());
          }
          sim.Advance(0.01);
          if (!sim.state().allFinite()) Finding("a live message made the state non-finite", text);
          return web::LiveStateJson(sim);
        },
        [this] {
          return web::LiveHelloJson(sim, web::LiveSession{"", 1.0, 0.01, 6});
        });
    server->Start();
  }
};

/// Made at the first call and never destroyed (the fuzzer exits without unwinding).
inline LiveServer& Fixture() {
  static LiveServer* fixture = new LiveServer();
  return *fixture;
}

}  // namespace rovbench::fuzz
