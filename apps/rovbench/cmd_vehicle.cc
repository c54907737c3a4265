// rovbench vehicle show [--vehicle FILE] [--out FILE]: prints a vehicle as YAML that loads back
// identically, or writes it as YAML or MAT (the book's variable names, io/mat_interchange.h), which
// converts between the two: `vehicle show --vehicle rov.mat --out rov.yaml` and back.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "commands.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/mat_interchange.h"
#include "rovbench/io/vehicle_yaml.h"

namespace rovbench::cli {

namespace {

void WriteVehicle(const Vehicle& v, const std::string& out) {
  if (HasMatExtension(out)) {
    WriteVehicleMat(v, out);
    return;
  }
  const std::string ext = std::filesystem::path(out).extension().string();
  if (ext != ".yaml" && ext != ".yml") {
    throw InputError(fmt::format("--out: '{}' must end in .yaml, .yml or .mat", out));
  }
  const std::string text = VehicleToYaml(v);
  WriteTextAtomically(out, text);  // IoError with the system's reason when the write is refused
}

}  // namespace

Action AddVehicle(CLI::App& app) {
  auto* veh = app.add_subcommand("vehicle", "Inspect and convert vehicle descriptions");
  veh->require_subcommand(1);
  auto* show = veh->add_subcommand(
      "show", "Print a vehicle as YAML (the built-in benchmark ROV by default), or write it with --out");
  auto path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  show->add_option("--vehicle", *path, "Vehicle file (YAML, or MAT in the book's variable names)");
  show->add_option(
      "--out", *out,
      "Write the vehicle to this file instead: .yaml/.yml (YAML) or .mat (MATLAB: m, W, B, zb, M, Ma, "
      "DL, DQ, T, ...)");
  return [path, out]() {
    const Vehicle v = path->empty() ? BenchmarkVehicle() : LoadVehicle(*path);
    if (out->empty()) {
      fmt::print("{}", VehicleToYaml(v));
    } else {
      WriteVehicle(v, *out);
      fmt::print("wrote       {}\n", *out);
    }
    return 0;
  };
}

}  // namespace rovbench::cli
