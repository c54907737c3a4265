// What every fuzz target shares (docs/reliability.md): the input as a file, for readers that take a
// path, and the rule that decides what is a finding.
//
// The rule: a reader given any bytes either returns or throws InputError whose message names the
// file it was given (so that a user knows which file to fix). Any other exception escaping (a
// YAML::Exception, a std::out_of_range from a library, a RunError) and a message that does not name
// the file are findings: the target prints it and aborts, and libFuzzer saves the input. Crashes,
// leaks, hangs and undefined behaviour are findings through libFuzzer and the sanitizers.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "rovbench/common/errors.h"

namespace rovbench::fuzz {

/// A directory of this process's own (tmpfs when there is one, so that the file round trip costs
/// microseconds), made at the first call and kept for the process's life.
inline const std::filesystem::path& WorkDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm")
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("rovbench-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes the input to `name` under `dir` (default: WorkDir()) and returns its path.
inline std::string WriteInput(const std::uint8_t* data, std::size_t size, const std::string& name,
                              const std::filesystem::path& dir = WorkDir()) {
  const std::string path = (dir / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

[[noreturn]] inline void Finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz finding: %s: %s\n", what, detail.c_str());
  std::abort();
}

/// Runs `read`, applying the rule above: InputError naming `source` passes, anything else is a
/// finding. An empty `source` skips the naming check (readers of a message, not of a file).
template <class F>
void ExpectInputErrorOnly(const std::string& source, F&& read) {
  try {
    read();
  } catch (const InputError& e) {
    if (!source.empty() && std::string(e.what()).find(source) == std::string::npos)
      Finding("an InputError that does not name the file", e.what());
  } catch (const std::exception& e) {
    Finding(typeid(e).name(), e.what());
  }
}

}  // namespace rovbench::fuzz
