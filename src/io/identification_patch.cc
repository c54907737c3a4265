#include "rovbench/io/identification_patch.h"

#include <filesystem>
#include <optional>

namespace rovbench {

namespace {

namespace fs = std::filesystem;

// `target` as the patch file at `patch_file` must name it: relative to the patch's directory.
std::string RelativeTo(const std::string& target, const std::string& patch_file) {
  const fs::path t = fs::absolute(target).lexically_normal();
  const fs::path dir = fs::absolute(patch_file).parent_path().lexically_normal();
  const fs::path rel = t.lexically_relative(dir);
  return rel.empty() ? t.string() : rel.string();
}

}  // namespace

VehiclePatch ExtendVehiclePatch(const std::string& vehicle_file, const std::string& patch_file,
                                const VehiclePatch& identified) {
  VehiclePatch p;
  if (!vehicle_file.empty()) {
    if (const std::optional<VehiclePatch> given = ReadVehiclePatch(vehicle_file)) {
      p = *given;
      p.base = p.base_path.empty() ? "built-in" : RelativeTo(p.base_path, patch_file);
    } else {
      p.base = RelativeTo(vehicle_file, patch_file);
    }
  }
  for (const auto& [dof, v] : identified.added_mass) p.added_mass[dof] = v;
  for (const auto& [dof, v] : identified.linear_damping) p.linear_damping[dof] = v;
  for (const auto& [dof, v] : identified.quadratic_damping) p.quadratic_damping[dof] = v;
  return p;
}

}  // namespace rovbench
