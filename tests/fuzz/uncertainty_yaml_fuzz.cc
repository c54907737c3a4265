// Monte Carlo uncertainty files (io/uncertainty_yaml.h).
#include "fuzz_util.h"
#include "rovbench/io/uncertainty_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_uncertainty.yaml");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::LoadUncertainty(path); });
  return 0;
}
