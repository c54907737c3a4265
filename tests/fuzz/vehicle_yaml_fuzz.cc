// Vehicle files and vehicle patches (io/vehicle_yaml.h): LoadVehicle on the input as a .yaml file.
// A patch's base may name the shipped vehicles: they are linked beside the input.
#include <filesystem>

#include "fuzz_util.h"
#include "rovbench/io/vehicle_yaml.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  for (const auto& e : fs::directory_iterator(fs::path(ROVBENCH_SOURCE_DIR) / "vehicles")) {
    const fs::path link = rovbench::fuzz::WorkDir() / e.path().filename();
    if (!fs::exists(fs::symlink_status(link))) fs::create_symlink(e.path(), link);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_vehicle.yaml");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::LoadVehicle(path); });
  return 0;
}
