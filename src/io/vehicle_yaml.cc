#include "rovbench/io/vehicle_yaml.h"

#include <fmt/format.h>

#include "rovbench/model/errors.h"
#include "yaml_util.h"

namespace rovbench {

namespace {

Vehicle FromCtx(const yamlio::Ctx& root) {
  root.OnlyKeys({"name", "mass_kg", "gravity_m_s2", "weight_N", "buoyancy_N", "inertia_kg_m2",
                 "center_of_gravity_m", "center_of_buoyancy_m", "added_mass_si", "linear_damping_si",
                 "quadratic_damping_si", "thrusters"});
  Vehicle v;
  v.name = root.Child("name").String();
  v.mass_kg = root.Child("mass_kg").Number();
  v.gravity_m_s2 = root.Child("gravity_m_s2").Number();
  v.weight_N = root.Child("weight_N").Number();
  v.buoyancy_N = root.Child("buoyancy_N").Number();
  v.inertia_kg_m2 = root.Child("inertia_kg_m2").Matrix(3, 3);
  v.r_g_m = root.Child("center_of_gravity_m").Vector(3);
  v.r_b_m = root.Child("center_of_buoyancy_m").Vector(3);
  v.added_mass = root.Child("added_mass_si").Mat6OrDiagonal();
  v.linear_damping = root.Child("linear_damping_si").Mat6OrDiagonal();
  v.quadratic_damping = root.Child("quadratic_damping_si").Mat6OrDiagonal();

  const yamlio::Ctx th = root.Child("thrusters");
  th.OnlyKeys(
      {"gain_N_per_V", "command_min_V", "command_max_V", "configuration_matrix", "four_thruster_geometry"});
  v.thruster_gain = th.Child("gain_N_per_V").Number();
  const bool has_matrix = th.Has("configuration_matrix");
  const bool has_geometry = th.Has("four_thruster_geometry");
  if (has_matrix == has_geometry) {
    th.Fail(
        "give exactly one of configuration_matrix (6 rows, one column per thruster) or "
        "four_thruster_geometry");
  }
  if (has_matrix) {
    v.thruster_matrix = th.Child("configuration_matrix").Matrix(6, -1);
  } else {
    const yamlio::Ctx g = th.Child("four_thruster_geometry");
    g.OnlyKeys({"alpha_m", "beta_rad", "gamma_m", "delta_m", "epsilon_m"});
    FourThrusterGeometry geo;
    geo.alpha_m = g.Child("alpha_m").Number();
    geo.beta_rad = g.Child("beta_rad").Number();
    geo.gamma_m = g.Child("gamma_m").Number();
    geo.delta_m = g.Child("delta_m").Number();
    geo.epsilon_m = g.Child("epsilon_m").Number();
    v.thruster_matrix = FourThrusterConfiguration(geo);
  }
  const int n = v.thruster_count();
  const yamlio::Ctx lo = th.Child("command_min_V");
  const yamlio::Ctx hi = th.Child("command_max_V");
  v.command_min_V = lo.Vector(n);
  v.command_max_V = hi.Vector(n);
  for (int i = 0; i < n; ++i) {
    if (v.command_min_V(i) > v.command_max_V(i)) {
      lo.Fail(fmt::format("thruster {}: lower limit {} exceeds upper limit {}", i + 1, v.command_min_V(i),
                          v.command_max_V(i)));
    }
  }
  // Physical consistency (positive-definite M, signs) is checked on the whole vehicle; the
  // message then names the file and the key.
  ValidateVehicle(v, root.source);
  return v;
}

}  // namespace

Vehicle VehicleFromYaml(const std::string& text, const std::string& source) {
  const yamlio::Ctx root = yamlio::Parse(text, source);
  if (!root.node.IsMap())
    throw InputError(fmt::format("{}: expected a YAML map of keys at the top level", source));
  return FromCtx(root);
}

Vehicle LoadVehicle(const std::string& path) { return FromCtx(yamlio::ParseFile(path)); }

std::string VehicleToYaml(const Vehicle& v) {
  using yamlio::Mat6Text;
  using yamlio::Num;
  using yamlio::Seq;
  std::string s;
  s +=
      "# rovbench vehicle file (docs/file-formats.md). SI units; body axes x forward, y starboard, z down.\n";
  YAML::Emitter name;  // quotes and escapes the name as YAML needs
  name << YAML::DoubleQuoted << v.name;
  s += fmt::format("name: {}\n", name.c_str());
  s += fmt::format("mass_kg: {}\n", Num(v.mass_kg));
  s += fmt::format("gravity_m_s2: {}\n", Num(v.gravity_m_s2));
  s += fmt::format("weight_N: {}\n", Num(v.weight_N));
  s += fmt::format("buoyancy_N: {}\n", Num(v.buoyancy_N));
  s += "inertia_kg_m2:" + yamlio::RowsText(v.inertia_kg_m2, "  ") + "\n";
  s += fmt::format("center_of_gravity_m: {}\n", Seq(v.r_g_m));
  s += fmt::format("center_of_buoyancy_m: {}\n", Seq(v.r_b_m));
  s += "added_mass_si:" + Mat6Text(v.added_mass, "  ") + "\n";
  s += "linear_damping_si:" + Mat6Text(v.linear_damping, "  ") + "\n";
  s += "quadratic_damping_si:" + Mat6Text(v.quadratic_damping, "  ") + "\n";
  s += "thrusters:\n";
  s += fmt::format("  gain_N_per_V: {}\n", Num(v.thruster_gain));
  s += fmt::format("  command_min_V: {}\n", Seq(v.command_min_V));
  s += fmt::format("  command_max_V: {}\n", Seq(v.command_max_V));
  s += "  configuration_matrix:" + yamlio::RowsText(v.thruster_matrix, "    ") + "\n";
  return s;
}

}  // namespace rovbench
