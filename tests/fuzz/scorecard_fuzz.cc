// Suite scorecards (io/scorecard.h), as `rovbench suite compare` reads them.
#include "fuzz_util.h"
#include "rovbench/io/scorecard.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_scorecard.json");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadScorecard(path); });
  return 0;
}
