// Benchmark suite files (YAML), e.g. suites/rovbench-v1.yaml. Format: docs/suite.md.
#pragma once

#include <string>

#include "rovbench/suite/suite.h"

namespace rovbench {

/// Reads and validates a suite file. Paths in it (vehicle, scenario_file, plant_vehicle) are relative
/// to the file's directory. The content hash is SHA-256 over the file's bytes and every file it names
/// (Suite::content_hash). Errors are InputError "file:line: key: message".
Suite LoadSuite(const std::string& path);

/// The suite shipped with rovbench: suites/rovbench-v1.yaml of the source tree, or of the installed
/// share directory (ROVBENCH_SUITE_DIR overrides the directory).
std::string DefaultSuitePath();

/// "sha256:" and the lower-case hex SHA-256 of `bytes`.
std::string Sha256Hex(const std::string& bytes);

}  // namespace rovbench
