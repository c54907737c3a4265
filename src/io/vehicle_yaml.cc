#include "rovbench/io/vehicle_yaml.h"

#include <fmt/format.h>

#include <array>
#include <filesystem>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/io/mat_interchange.h"
#include "yaml_util.h"

namespace rovbench {

namespace {

ThrusterModel ReadThrusterModel(const yamlio::Ctx& c) {
  c.OnlyKeys({"model", "time_constant_s", "rate_limit_N_s", "thrust_coefficient_N_s2", "reference_thrust_N",
              "dead_zone_V", "reverse_ratio", "thrust_curve"});
  ThrusterModel m;
  if (c.Has("model"))
    m.kind = static_cast<ThrusterModel::Kind>(c.Child("model").OneOf({"static", "first-order", "propeller"}));
  auto num = [&](const char* key, double* out) {
    if (c.Has(key)) *out = c.Child(key).Number();
  };
  num("time_constant_s", &m.time_constant_s);
  num("rate_limit_N_s", &m.rate_limit_N_s);
  num("thrust_coefficient_N_s2", &m.thrust_coefficient_N_s2);
  num("reference_thrust_N", &m.reference_thrust_N);
  num("dead_zone_V", &m.dead_zone_V);
  num("reverse_ratio", &m.reverse_ratio);
  if (c.Has("thrust_curve")) {
    const yamlio::Ctx t = c.Child("thrust_curve");
    t.OnlyKeys({"voltage_V", "thrust_N"});
    m.curve_V = t.Child("voltage_V").Numbers();
    m.curve_N = t.Child("thrust_N").Numbers();
  }
  // The same checks as ValidateVehicle's, here so that the message names the line.
  try {
    ValidateThrusterModel(m, c.source, c.key);
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string prefix = c.source + ": " + c.key + ".";
    c.Fail(what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  }
  return m;
}

}  // namespace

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
  th.OnlyKeys({"gain_N_per_V", "command_min_V", "command_max_V", "configuration_matrix",
               "four_thruster_geometry", "dynamics"});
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
  if (th.Has("dynamics")) {
    // One map for every thruster, or a list of one map per thruster.
    const yamlio::Ctx d = th.Child("dynamics");
    if (d.node.IsSequence()) {
      if (static_cast<int>(d.node.size()) != n)
        d.Fail(fmt::format("needs {} entries (one per thruster), got {}", n, d.node.size()));
      for (int i = 0; i < n; ++i)
        v.thruster_models.push_back(ReadThrusterModel(d.Item(static_cast<std::size_t>(i))));
    } else {
      v.thruster_models.assign(static_cast<std::size_t>(n), ReadThrusterModel(d));
    }
  }
  // Physical consistency (positive-definite M, signs) is checked on the whole vehicle; the
  // message then names the file and the key.
  ValidateVehicle(v, root.source);
  return v;
}

// ---- Patches -----------------------------------------------------------------------------------

constexpr std::array<const char*, 3> kPatchMatrices = {"added_mass_si", "linear_damping_si",
                                                       "quadratic_damping_si"};
constexpr std::array<const char*, 6> kDofs = {"u", "v", "w", "p", "q", "r"};

// One entry of a patch with the node it came from, so that a value the vehicle rejects is
// reported at its own line and key.
struct PatchEntry {
  int matrix;  // index into kPatchMatrices
  int dof;
  double value;
  yamlio::Ctx ctx;
};

struct ParsedPatch {
  VehiclePatch patch;
  std::vector<PatchEntry> entries;
  yamlio::Ctx base_ctx, patch_ctx;
};

std::map<int, double>& EntryMap(VehiclePatch& p, int matrix) {
  return matrix == 0 ? p.added_mass : (matrix == 1 ? p.linear_damping : p.quadratic_damping);
}
const std::map<int, double>& EntryMap(const VehiclePatch& p, int matrix) {
  return matrix == 0 ? p.added_mass : (matrix == 1 ? p.linear_damping : p.quadratic_damping);
}

ParsedPatch ParsePatch(const yamlio::Ctx& root) {
  namespace fs = std::filesystem;
  root.OnlyKeys({"base", "name", "patch"});
  ParsedPatch out{{}, {}, root.Child("base"), root.Child("patch")};
  VehiclePatch& p = out.patch;
  p.base = out.base_ctx.String();
  if (p.base.empty()) out.base_ctx.Fail("expected built-in or the path of a vehicle file");
  if (p.base != "built-in") {
    // Relative to the patch's own directory, so that a patch and its base move together.
    const fs::path base(p.base);
    p.base_path = base.is_absolute()
                      ? base.string()
                      : (fs::path(root.source).parent_path() / base).lexically_normal().string();
  }
  if (root.Has("name")) {
    p.name = root.Child("name").String();
    if (p.name.empty())
      root.Child("name").Fail("must not be empty (leave the key out to keep the base's name)");
  }
  const yamlio::Ctx& patch = out.patch_ctx;
  patch.OnlyKeys({kPatchMatrices[0], kPatchMatrices[1], kPatchMatrices[2]});
  for (int m = 0; m < static_cast<int>(kPatchMatrices.size()); ++m) {
    if (!patch.Has(kPatchMatrices[m])) continue;
    const yamlio::Ctx entries = patch.Child(kPatchMatrices[m]);
    entries.OnlyKeys({kDofs[0], kDofs[1], kDofs[2], kDofs[3], kDofs[4], kDofs[5]});
    for (int d = 0; d < 6; ++d) {
      if (!entries.Has(kDofs[d])) continue;
      const yamlio::Ctx e = entries.Child(kDofs[d]);
      const double value = e.Number();
      EntryMap(p, m)[d] = value;
      out.entries.push_back({m, d, value, e});
    }
  }
  return out;
}

// Sets one diagonal entry. The checks that one entry decides on its own are made here, so that the
// message names its line and key; `fail` reports them.
template <typename FailFn>
void SetEntry(Vehicle* v, int matrix, int dof, double value, const FailFn& fail) {
  if (matrix == 0) {
    const double m = RigidBodyMass(*v)(dof, dof);
    if (!(m + value > 0.0)) {
      fail(fmt::format("{} would make the mass matrix entry M({},{}) = {} + {} non-positive", value, dof + 1,
                       dof + 1, m, value));
    }
    v->added_mass(dof, dof) = value;
  } else {
    // Damping is stored as a positive magnitude (D_L = -diag(X_u, ...)); a negative one adds energy.
    if (value < 0.0) fail(fmt::format("{} is negative: damping is a non-negative magnitude", value));
    (matrix == 1 ? v->linear_damping : v->quadratic_damping)(dof, dof) = value;
  }
}

Vehicle FromPatch(const yamlio::Ctx& root) {
  const ParsedPatch parsed = ParsePatch(root);
  const VehiclePatch& p = parsed.patch;
  Vehicle v;
  if (p.base_path.empty()) {
    v = BenchmarkVehicle();
  } else if (HasMatExtension(p.base_path)) {
    // A MAT vehicle (mat_interchange.h) is never a patch; its errors name the file and variable.
    try {
      v = ReadVehicleMat(p.base_path);
    } catch (const InputError& e) {
      parsed.base_ctx.Fail(fmt::format("cannot load the base vehicle: {}", e.what()));
    }
  } else {
    yamlio::Ctx base;
    try {
      base = yamlio::ParseFile(p.base_path);
    } catch (const InputError& e) {
      parsed.base_ctx.Fail(fmt::format("cannot load the base vehicle: {}", e.what()));
    }
    if (base.Has("base")) {
      parsed.base_ctx.Fail(fmt::format(
          "{} is itself a vehicle patch; a patch's base must be a vehicle file or built-in", p.base_path));
    }
    v = FromCtx(base);  // its errors name the base file, line and key
  }
  if (!p.name.empty()) v.name = p.name;
  for (const PatchEntry& e : parsed.entries) {
    SetEntry(&v, e.matrix, e.dof, e.value, [&](const std::string& why) { e.ctx.Fail(why); });
  }
  // What no single entry decides (positive definiteness with off-diagonal terms): named at the
  // patch key, with the base it was applied to.
  // The line of the `patch` key itself (its value's mark is the first entry's line in block style).
  int line = parsed.patch_ctx.node.Mark().line;
  for (const auto& kv : root.node) {
    if (kv.first.IsScalar() && kv.first.Scalar() == "patch") line = kv.first.Mark().line;
  }
  ValidateVehicle(v, fmt::format("{}:{}: patch (applied to {})", root.source, line + 1, p.base));
  return v;
}

Vehicle FromAny(const yamlio::Ctx& root) { return root.Has("base") ? FromPatch(root) : FromCtx(root); }

}  // namespace

Vehicle VehicleFromYaml(const std::string& text, const std::string& source) {
  const yamlio::Ctx root = yamlio::Parse(text, source);
  if (!root.node.IsMap())
    throw InputError(fmt::format("{}: expected a YAML map of keys at the top level", source));
  return FromAny(root);
}

Vehicle LoadVehicle(const std::string& path) {
  // A .mat file is MATLAB's (the book's rovmodel75kg.mat or WriteVehicleMat's); anything else is YAML.
  if (HasMatExtension(path)) return ReadVehicleMat(path);
  return FromAny(yamlio::ParseFile(path));
}

std::optional<VehiclePatch> ReadVehiclePatch(const std::string& path) {
  if (HasMatExtension(path)) return std::nullopt;  // a MAT vehicle is never a patch
  const yamlio::Ctx root = yamlio::ParseFile(path);
  if (!root.Has("base")) return std::nullopt;
  return ParsePatch(root).patch;
}

Vehicle ApplyVehiclePatch(const Vehicle& base, const VehiclePatch& patch, const std::string& source) {
  Vehicle v = base;
  if (!patch.name.empty()) v.name = patch.name;
  for (int m = 0; m < static_cast<int>(kPatchMatrices.size()); ++m) {
    for (const auto& entry : EntryMap(patch, m)) {
      // Not a structured binding: the lambda below uses the index, and clang before 16 cannot capture
      // one (make asan builds with Debian's clang 14).
      const int dof = entry.first;
      if (dof < 0 || dof > 5)
        throw InputError(fmt::format("{}: patch: DOF index {} is not 0..5", source, dof));
      SetEntry(&v, m, dof, entry.second, [&](const std::string& why) {
        throw InputError(fmt::format("{}: patch.{}.{}: {}", source, kPatchMatrices[m], kDofs[dof], why));
      });
    }
  }
  ValidateVehicle(v, source);
  return v;
}

std::string VehiclePatchToYaml(const VehiclePatch& patch, const std::string& comment) {
  std::string s =
      "# rovbench vehicle patch (docs/file-formats.md): the base vehicle with these diagonal entries.\n";
  if (!comment.empty()) {
    std::size_t start = 0;
    while (start <= comment.size()) {
      const std::size_t nl = comment.find('\n', start);
      const std::string line =
          comment.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
      s += line.empty() ? "#\n" : fmt::format("# {}\n", line);
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
  }
  YAML::Emitter base;  // quotes and escapes a path as YAML needs
  base << YAML::DoubleQuoted << patch.base;
  s += fmt::format("base: {}\n", base.c_str());
  if (!patch.name.empty()) {
    YAML::Emitter name;
    name << YAML::DoubleQuoted << patch.name;
    s += fmt::format("name: {}\n", name.c_str());
  }
  std::string entries;
  for (int m = 0; m < static_cast<int>(kPatchMatrices.size()); ++m) {
    const std::map<int, double>& map = EntryMap(patch, m);
    if (map.empty()) continue;
    entries += fmt::format("  {}:\n", kPatchMatrices[m]);
    for (const auto& [dof, value] : map) {
      if (dof < 0 || dof > 5) throw InputError(fmt::format("vehicle patch: DOF index {} is not 0..5", dof));
    }
    for (const auto& [dof, value] : map)
      entries += fmt::format("    {}: {}\n", kDofs[dof], yamlio::Num(value));
  }
  s += entries.empty() ? "patch: {}\n" : "patch:\n" + entries;
  return s;
}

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
  if (!v.thruster_models.empty()) {
    s += "  dynamics:\n";
    for (const ThrusterModel& m : v.thruster_models) {
      s += fmt::format("    - model: {}\n", ThrusterKindName(m.kind));
      auto put = [&](const char* key, double value, double none) {
        if (value != none) s += fmt::format("      {}: {}\n", key, Num(value));
      };
      put("time_constant_s", m.time_constant_s, 0.0);
      put("rate_limit_N_s", m.rate_limit_N_s, 0.0);
      put("thrust_coefficient_N_s2", m.thrust_coefficient_N_s2, 0.0);
      put("reference_thrust_N", m.reference_thrust_N, 0.0);
      put("dead_zone_V", m.dead_zone_V, 0.0);
      put("reverse_ratio", m.reverse_ratio, 1.0);
      if (!m.curve_V.empty()) {
        s += fmt::format(
            "      thrust_curve: {{voltage_V: {}, thrust_N: {}}}\n",
            Seq(Eigen::Map<const VecX>(m.curve_V.data(), static_cast<Eigen::Index>(m.curve_V.size()))),
            Seq(Eigen::Map<const VecX>(m.curve_N.data(), static_cast<Eigen::Index>(m.curve_N.size()))));
      }
    }
  }
  return s;
}

}  // namespace rovbench
