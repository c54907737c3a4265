// Closed-loop scenario files (io/scenario_yaml.h), for the benchmark's 6 thrusters: every
// controller's type, preset and gains are checked while reading, so the factory is fuzzed too.
#include "fuzz_util.h"
#include "rovbench/io/scenario_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_control.yaml");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::LoadControlScenario(path, 6); });
  return 0;
}
