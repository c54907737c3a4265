// rovbench live: fly the ROV in real time from the browser (the book's joystick of Sect. 3.6.1):
// keyboard or gamepad axes drive the thrusters, or the set-point of a controller.
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "cli_util.h"
#include "closed_loop_setup.h"
#include "commands.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/sim/live.h"
#include "rovbench/web/live_protocol.h"
#include "rovbench/web/server.h"
#include "rovbench/web/viewer_data.h"
#include "web_util.h"

namespace rovbench::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct LiveFlags {
  ClosedLoopFlags loop;
  std::string controller, preset;
  double rate = 1.0;
  int port = 0;
};

// The page draws at 60 Hz at most; 30 states a second is smooth and costs little.
constexpr double kBroadcastPeriodS = 1.0 / 30.0;
// Falling further behind than this (a slow controller at a high rate) re-anchors the clock instead
// of racing to catch up.
constexpr double kMaxLagS = 0.5;

// Everything the server thread and the simulation thread share, behind one mutex.
struct Shared {
  std::mutex mutex;
  std::unique_ptr<LiveSimulation> sim;
  bool failed = false;  // the run stopped on a RunError; a reset starts it again
  bool reanchor = true;
};

int Run(const LiveFlags& f) {
  if (!(f.rate > 0.0) || f.rate > 100.0 || !std::isfinite(f.rate)) {
    throw InputError(fmt::format("--rate: {} must be in (0, 100] (a multiple of real time)", f.rate));
  }
  const auto setup = BuildClosedLoopSetup(f.loop);
  const Model& model = setup->model;
  const ClosedLoopScenario& sc = setup->file.scenario;
  std::unique_ptr<Controller> controller;
  std::string label = "manual";
  if (!f.controller.empty()) {
    const ControllerSpec spec = ResolveController(setup->file, f.controller, f.preset);
    controller = MakeController(spec, model);
    label = ControllerLabel(spec);
  } else if (!f.preset.empty()) {
    throw InputError("--preset: needs --controller");
  }
  LiveOptions opts;
  opts.control_period_s = sc.control_period_s;
  opts.allocation = setup->file.allocation;
  opts.allocation_weights = setup->file.allocation_weights;
  opts.initial_state = sc.initial_state;
  opts.environment = sc.environment;
  // The dead-man counts simulated time: half a second of the user's, at any rate.
  opts.deadman_s = 0.5 * f.rate;
  if (f.loop.target_opt->count() > 0 || !f.loop.scenario.empty())
    opts.initial_setpoint = sc.reference.final_pose();
  const bool stop_at_duration = f.loop.duration_opt->count() > 0;

  Shared shared;
  shared.sim = std::make_unique<LiveSimulation>(model, std::move(controller), opts);

  web::Server server(web::ServerOptions{.port = f.port, .web_dir = WebDir()});
  const std::string title = fmt::format("live: {}, {}", model.vehicle.name, label);
  server.AddRoute("/api/session", [title] {
    return web::HttpResponse{200, "application/json", SessionJson("live", title)};
  });
  const std::string vehicle_json = web::VehicleJson(model.vehicle);
  server.AddRoute("/api/vehicle", [vehicle_json] {
    return web::HttpResponse{200, "application/json", vehicle_json};
  });
  const web::LiveSession session{label, f.rate, sc.control_period_s, model.vehicle.thruster_count()};
  const auto hello = [&] {
    std::lock_guard lock(shared.mutex);
    return web::LiveHelloJson(*shared.sim, session);
  };
  const auto on_message = [&](const std::string& text) -> std::optional<std::string> {
    try {
      const web::LiveMessage msg = web::ParseLiveMessage(text, model.vehicle.thruster_count());
      std::lock_guard lock(shared.mutex);
      web::ApplyLiveMessage(msg, *shared.sim);
      if (msg.type == web::LiveMessageType::kReset) {
        shared.failed = false;
        shared.reanchor = true;
      }
    } catch (const InputError& e) {
      return web::LiveErrorJson(e.what());
    }
    return std::nullopt;
  };
  server.EnableWebSocket(on_message, hello);
  server.Start();
  AnnounceUrl(server);

  std::atomic<bool> stop{false};
  std::thread loop([&] {
    Clock::time_point anchor_wall{};
    double anchor_sim = 0.0;
    Clock::time_point last_broadcast{};
    bool done = false;
    while (!stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const Clock::time_point now = Clock::now();
      std::string state;
      {
        std::lock_guard lock(shared.mutex);
        if (shared.reanchor) {
          anchor_wall = now;
          anchor_sim = shared.sim->time();
          shared.reanchor = false;
        }
        if (!shared.failed) {
          double behind = anchor_sim + std::chrono::duration<double>(now - anchor_wall).count() * f.rate -
                          shared.sim->time();
          if (behind > kMaxLagS * f.rate) {
            anchor_wall = now;
            anchor_sim = shared.sim->time();
            behind = 0.0;
          }
          double ask = std::max(0.0, behind);
          // Not a step past --duration: the loop goes on until the main thread has seen Interrupt.
          if (stop_at_duration) ask = std::min(ask, std::max(0.0, sc.duration_s - shared.sim->time()));
          try {
            shared.sim->Advance(ask);
          } catch (const RunError& e) {
            shared.failed = true;
            const std::string why =
                fmt::format("the simulation stopped: {}; send reset to start again", e.what());
            fmt::print(stderr, "rovbench: {}\n", why);
            server.Broadcast(web::LiveErrorJson(why));
          }
          // Half a period's slack: the time is a sum of periods, which round-off may leave just short.
          if (stop_at_duration && shared.sim->time() >= sc.duration_s - 0.5 * sc.control_period_s) {
            server.Interrupt();
            done = true;
          }
        }
        if (done || std::chrono::duration<double>(now - last_broadcast).count() >= kBroadcastPeriodS) {
          state = web::LiveStateJson(*shared.sim);
          last_broadcast = now;
        }
      }
      if (!state.empty()) server.Broadcast(std::move(state));  // at the end, the last state
      if (done) break;
    }
  });
  server.Wait(true);
  stop = true;
  loop.join();
  server.Stop();
  return 0;
}

}  // namespace

Action AddLive(CLI::App& app) {
  auto f = std::make_shared<LiveFlags>();
  auto* c = app.add_subcommand("live", "Fly the ROV in real time from the browser (keyboard or gamepad)");
  ClosedLoopFlags& l = f->loop;
  c->add_option("--vehicle", l.vehicle, "Vehicle file (YAML); default: the built-in benchmark ROV");
  c->add_option(
      "--scenario", l.scenario,
      "Closed-loop scenario (YAML): initial state, current, disturbance, allocation, controllers; its "
      "reference's final pose is the first set-point");
  c->add_option(
      "--controller", f->controller,
      fmt::format("Fly a controller's set-point: {}, or a label from the scenario (default: none, the "
                  "axes drive the thrusters)",
                  fmt::join(ControllerTypes(), ", ")));
  c->add_option("--preset", f->preset, "Gain preset of --controller (see rovbench control --help)");
  l.target_opt = c->add_option("--target", l.target, "First set-point name=value over x,y,z,phi,theta,psi");
  l.initial_opt =
      c->add_option("--initial", l.initial, "Initial state name=value over x..r (rest at the origin)");
  l.current_opt = c->add_option("--current", l.current, "Ocean current north,east,down [m/s]");
  l.allocation_opt =
      c->add_option("--allocation", l.allocation, "pseudoinverse (default), weighted, constrained");
  l.duration_opt =
      c->add_option("--duration", l.duration, "Stop after this much simulated time [s] (default: at Ctrl-C)");
  l.period_opt =
      c->add_option("--control-period", l.period, "Plant step and controller sample time [s] (0.01)");
  c->add_option("--rate", f->rate, "Multiple of real time (default 1)");
  c->add_option("--port", f->port, "TCP port on 127.0.0.1 (default 0: a free one)");
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
