// Open-loop scenario files (io/scenario_yaml.h), for the benchmark's 6 thrusters.
#include "fuzz_util.h"
#include "rovbench/io/scenario_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_scenario.yaml");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::LoadScenario(path, 6); });
  return 0;
}
