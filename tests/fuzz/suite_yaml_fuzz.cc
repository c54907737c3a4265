// Benchmark suite files (io/suite_yaml.h). The input is written as suites/input.yaml beside links to
// the shipped vehicles/ and scenarios/, so that the shipped suite's relative paths resolve.
#include <filesystem>

#include "fuzz_util.h"
#include "rovbench/io/suite_yaml.h"

namespace {
std::filesystem::path SuiteDir() { return rovbench::fuzz::WorkDir() / "suites"; }
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  fs::create_directories(SuiteDir());
  for (const char* d : {"vehicles", "scenarios", "examples", "data"}) {
    const fs::path link = rovbench::fuzz::WorkDir() / d;
    if (!fs::exists(fs::symlink_status(link)))
      fs::create_directory_symlink(fs::path(ROVBENCH_SOURCE_DIR) / d, link);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rovbench::fuzz::WriteInput(data, size, "input.yaml", SuiteDir());
  rovbench::fuzz::ExpectInputErrorOnly(path, [&] { rovbench::LoadSuite(path); });
  return 0;
}
