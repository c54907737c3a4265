// Result MAT files (io/results.h): matio reads the container, rovbench checks what it declares.
#include "fuzz_util.h"
#include "rovbench/io/results.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_result.mat");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadResultMat(path); });
  return 0;
}
