// Result CSV files (io/results.h), as `rovbench view` and `compare` read them, extra columns kept.
#include "fuzz_util.h"
#include "rovbench/io/results.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_result.csv");
  rovbench::ResultColumns extra;
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadResultCsv(path, &extra); });
  return 0;
}
