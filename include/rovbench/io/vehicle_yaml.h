// Vehicle files (YAML). Every key carries its unit; unknown and missing keys are errors.
// Format: docs/file-formats.md; example: vehicles/chin2020_benchmark.yaml.
//
// A vehicle patch is a YAML file with a top-level `base` key: a base vehicle ("built-in" or a
// vehicle file, relative to the patch's directory) and new diagonal entries of its added mass and
// damping (what `rovbench identify --out` writes). LoadVehicle and VehicleFromYaml read either.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "rovbench/model/vehicle.h"

namespace rovbench {

/// Parses and validates a vehicle or a vehicle patch; errors are InputError
/// "source:line: key: message". A patch's relative base is resolved against source's directory;
/// the base may be a MAT file (ReadVehicleMat).
Vehicle VehicleFromYaml(const std::string& text, const std::string& source = "<string>");
/// The same from a file; a path ending in .mat is read by ReadVehicleMat (io/mat_interchange.h:
/// the book's variable names, errors "path: variable: message") instead.
Vehicle LoadVehicle(const std::string& path);

/// YAML text that VehicleFromYaml reads back to an identical vehicle (shortest round-trip
/// decimal for every number).
std::string VehicleToYaml(const Vehicle& v);

/// The content of a vehicle patch file.
struct VehiclePatch {
  std::string base = "built-in";  ///< "built-in" or the base vehicle file as the patch names it
  std::string base_path;          ///< that file resolved against the patch's directory ("" for built-in)
  std::string name;               ///< a new vehicle name; "" keeps the base's
  /// DOF index (0..5 for u v w p q r) -> the new diagonal entry [SI], one map per matrix.
  std::map<int, double> added_mass, linear_damping, quadratic_damping;
};

/// The patch in `path`, or nullopt when the file is a plain vehicle file (no top-level `base`) or a
/// MAT file.
/// Checks the patch's own syntax (keys, DOF names, numbers) but does not load its base.
/// InputError "path:line: key: message" for a bad patch or an unreadable file.
std::optional<VehiclePatch> ReadVehiclePatch(const std::string& path);

/// `base` with the patch's entries set and validated (ValidateVehicle); InputError naming `source`.
Vehicle ApplyVehiclePatch(const Vehicle& base, const VehiclePatch& patch, const std::string& source);

/// A patch file's text; `base` is written as given (callers make it relative to the file's directory).
/// `comment` (may be several lines, without '#') heads the file. Numbers round-trip exactly.
std::string VehiclePatchToYaml(const VehiclePatch& patch, const std::string& comment = "");

}  // namespace rovbench
