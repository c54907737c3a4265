// CFD drag tables (io/drag_table.h).
#include "fuzz_util.h"
#include "rovbench/io/drag_table.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input_drag.csv");
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::ReadDragTable(path); });
  return 0;
}
