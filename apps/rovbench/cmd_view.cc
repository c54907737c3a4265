// rovbench view: replay a result file in the browser (the book's virtual-reality view of
// Sect. 3.7, Fig. 3.29, as a web page served on this machine only).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/web/server.h"
#include "rovbench/web/viewer_data.h"
#include "web_util.h"

namespace rovbench::cli {

namespace {

struct ViewFlags {
  std::string result, vehicle, scenario;
  int port = 0;
};

// The page asks for the result each time it loads, so a run written again (or a file fixed) shows
// on reload; the JSON is kept while the file's size and time stamp stay the same, and shared by the
// answers (a run's JSON can be megabytes; many connections fetching it hold one copy).
class ResultCache {
 public:
  ResultCache(std::string path, Vehicle vehicle, std::vector<Vec6> targets)
      : path_(std::move(path)), vehicle_(std::move(vehicle)), targets_(std::move(targets)) {}

  web::HttpResponse Get() {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto stamp = fs::last_write_time(path_, ec);
    const auto size = ec ? 0 : fs::file_size(path_, ec);
    if (!ec && valid_ && stamp == stamp_ && size == size_) return cached_;
    try {
      web::ViewerRun run = web::LoadViewerRun(path_);
      if (!targets_.empty()) run.targets = targets_;
      cached_ = Shared(200, web::ViewerRunJson(run, vehicle_));
    } catch (const InputError& e) {
      cached_ = Shared(422, nlohmann::json{{"error", e.what()}}.dump());
    }
    valid_ = !ec;
    stamp_ = stamp;
    size_ = size;
    return cached_;
  }

 private:
  static web::HttpResponse Shared(int status, std::string json) {
    return web::HttpResponse{status, "application/json", "",
                             std::make_shared<const std::string>(std::move(json))};
  }

  std::string path_;
  Vehicle vehicle_;
  std::vector<Vec6> targets_;
  bool valid_ = false;
  std::filesystem::file_time_type stamp_;
  std::uintmax_t size_ = 0;
  web::HttpResponse cached_;
};

int Run(const ViewFlags& f) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(f.result, ec))
    throw InputError(fmt::format("{}: no such file", f.result));
  const Vehicle vehicle = f.vehicle.empty() ? BenchmarkVehicle() : LoadVehicle(f.vehicle);
  std::vector<Vec6> targets;
  if (!f.scenario.empty()) {
    const ReferenceTrajectory& ref =
        LoadControlScenario(f.scenario, vehicle.thruster_count()).scenario.reference;
    // The first corner is where the path starts, not a target.
    const auto& corners = ref.corners();
    targets.assign(corners.size() > 1 ? corners.begin() + 1 : corners.begin(), corners.end());
  }
  auto cache = std::make_shared<ResultCache>(f.result, vehicle, targets);
  if (const web::HttpResponse first = cache->Get(); first.status != 200) {
    fmt::print(stderr, "rovbench: warning: {}; the page shows this error until the file is fixed\n",
               nlohmann::json::parse(*first.shared_body)["error"].get<std::string>());
  }
  web::Server server(web::ServerOptions{.port = f.port, .web_dir = WebDir()});
  const std::string title =
      fmt::format("{} on {}", std::filesystem::path(f.result).filename().string(), vehicle.name);
  server.AddRoute("/api/session", [title] {
    return web::HttpResponse{200, "application/json", SessionJson("view", title)};
  });
  const std::string vehicle_json = web::VehicleJson(vehicle);
  server.AddRoute("/api/vehicle", [vehicle_json] {
    return web::HttpResponse{200, "application/json", vehicle_json};
  });
  server.AddRoute("/api/result", [cache] { return cache->Get(); });
  server.Start();
  AnnounceUrl(server);
  server.Wait(true);
  server.Stop();
  return 0;
}

}  // namespace

Action AddView(CLI::App& app) {
  auto f = std::make_shared<ViewFlags>();
  auto* c = app.add_subcommand("view", "Replay a result in the browser: 3D view, timeline and time plots");
  c->add_option("result", f->result,
                "Result file: a CSV or MAT from simulate, control or compare, or an experiment's record")
      ->required();
  c->add_option("--vehicle", f->vehicle, "Vehicle file (YAML) to draw; default: the built-in benchmark ROV");
  c->add_option("--scenario", f->scenario, "Closed-loop scenario whose waypoints to mark (YAML)");
  c->add_option("--port", f->port, "TCP port on 127.0.0.1 (default 0: a free one)");
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
