// Vehicle files (YAML). Every key carries its unit; unknown and missing keys are errors.
// Format: docs/file-formats.md; example: vehicles/chin2020_benchmark.yaml.
#pragma once

#include <string>

#include "rovbench/model/vehicle.h"

namespace rovbench {

/// Parses and validates a vehicle; errors are InputError "source:line: key: message".
Vehicle VehicleFromYaml(const std::string& text, const std::string& source = "<string>");
Vehicle LoadVehicle(const std::string& path);

/// YAML text that VehicleFromYaml reads back to an identical vehicle (shortest round-trip
/// decimal for every number).
std::string VehicleToYaml(const Vehicle& v);

}  // namespace rovbench
