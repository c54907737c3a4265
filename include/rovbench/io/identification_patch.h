// The vehicle patch an identification writes (`rovbench identify --out`; the patch format is
// rovbench/io/vehicle_yaml.h, docs/file-formats.md): the identified entries over the vehicle the
// record was identified against.
#pragma once

#include <string>

#include "rovbench/io/vehicle_yaml.h"

namespace rovbench {

/// The patch to write at `patch_file`: the entries of `identified` (its added_mass, linear_damping
/// and quadratic_damping maps; its base and name are ignored) over the vehicle in `vehicle_file`
/// ("" for the built-in vehicle). A plain vehicle file becomes the base. A patch given as
/// `vehicle_file` is extended instead (its base and name kept, its entries merged, identified
/// ones winning), so that identifying heave and then yaw gives one patch with both and never a
/// chain of patches. The base is written relative to `patch_file`'s directory, as a patch resolves
/// it (an absolute path where no relative one exists). InputError as ReadVehiclePatch.
VehiclePatch ExtendVehiclePatch(const std::string& vehicle_file, const std::string& patch_file,
                                const VehiclePatch& identified);

}  // namespace rovbench
