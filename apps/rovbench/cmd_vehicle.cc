// rovbench vehicle show [--vehicle FILE]: prints a vehicle as YAML that loads back identically.
#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "commands.h"
#include "rovbench/io/vehicle_yaml.h"

namespace rovbench::cli {

Action AddVehicle(CLI::App& app) {
  auto* veh = app.add_subcommand("vehicle", "Inspect vehicle descriptions");
  veh->require_subcommand(1);
  auto* show = veh->add_subcommand("show", "Print a vehicle as YAML (the built-in benchmark ROV by default)");
  auto path = std::make_shared<std::string>();
  show->add_option("--vehicle", *path, "Vehicle file (YAML)");
  return [path]() {
    const Vehicle v = path->empty() ? BenchmarkVehicle() : LoadVehicle(*path);
    fmt::print("{}", VehicleToYaml(v));
    return 0;
  };
}

}  // namespace rovbench::cli
