// The book's MAT files (io/mat_interchange.h): a vehicle in the book's variable names, and a
// state-space model (A, B, C, D).
#include "fuzz_util.h"
#include "rovbench/io/mat_interchange.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_vehicle.mat");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadVehicleMat(path); });
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadStateSpaceMat(path); });
  return 0;
}
