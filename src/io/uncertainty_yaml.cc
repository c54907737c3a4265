#include "rovbench/io/uncertainty_yaml.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "ctx_readers.h"
#include "rovbench/common/errors.h"
#include "yaml_util.h"

namespace rovbench {

namespace {

using yamlio::Ctx;

struct DistributionKey {
  const char* key;
  DistributionKind kind;
  SpreadKind spread;
};

constexpr DistributionKey kDistributionKeys[] = {
    {"relative_uniform", DistributionKind::Uniform, SpreadKind::Relative},
    {"absolute_uniform", DistributionKind::Uniform, SpreadKind::Absolute},
    {"relative_normal", DistributionKind::Normal, SpreadKind::Relative},
    {"absolute_normal", DistributionKind::Normal, SpreadKind::Absolute},
    {"relative_truncated_normal", DistributionKind::TruncatedNormal, SpreadKind::Relative},
    {"absolute_truncated_normal", DistributionKind::TruncatedNormal, SpreadKind::Absolute},
};

std::string Where(const Ctx& c) {
  const int line = c.node.Mark().line;
  return line < 0 ? c.source : fmt::format("{}:{}", c.source, line + 1);
}

UncertainParameter ReadEntry(const Ctx& e, const std::string& name, bool group) {
  e.OnlyKeys({"relative_uniform", "absolute_uniform", "relative_normal", "absolute_normal",
              "relative_truncated_normal", "absolute_truncated_normal", "truncate_sigmas", "centre"});
  UncertainParameter p;
  p.name = name;
  p.where = Where(e);
  int given = 0;
  for (const DistributionKey& k : kDistributionKeys) {
    if (!e.Has(k.key)) continue;
    ++given;
    const Ctx s = e.Child(k.key);
    p.distribution.kind = k.kind;
    p.distribution.spread_kind = k.spread;
    p.distribution.spread = s.Number();
    if (p.distribution.spread < 0.0) s.Fail("the spread must be >= 0");
  }
  if (given != 1) {
    e.Fail(
        "give exactly one distribution: relative_uniform, absolute_uniform, relative_normal, "
        "absolute_normal, "
        "relative_truncated_normal or absolute_truncated_normal");
  }
  if (e.Has("truncate_sigmas")) {
    const Ctx t = e.Child("truncate_sigmas");
    if (p.distribution.kind != DistributionKind::TruncatedNormal)
      t.Fail("applies to a truncated normal only");
    p.distribution.truncate_sigmas = t.Number();
    if (!(p.distribution.truncate_sigmas > 0.0 && p.distribution.truncate_sigmas <= 10.0)) {
      t.Fail("must be in (0, 10] (standard deviations)");
    }
  }
  if (e.Has("centre")) {
    const Ctx c = e.Child("centre");
    if (group) c.Fail("a group takes no centre (each entry is centred on its own nominal value)");
    p.distribution.centre = c.Number();
  }
  return p;
}

UncertaintySpec FromCtx(const Ctx& root) {
  root.RequireMap();
  const std::vector<std::string> names = UncertaintyParameterNames();
  UncertaintySpec spec;
  std::set<std::string> seen;
  for (const auto& kv : root.node) {
    const std::string name = root.KeyName(kv.first);
    const Ctx key{root.source, name, kv.first};
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      key.Fail(
          "unknown parameter (expected added_mass, linear_damping or quadratic_damping, alone or with .u .v "
          ".w "
          ".p .q .r; current.speed_m_s; current.direction_rad; initial_state.x ... initial_state.r)");
    }
    if (!seen.insert(name).second) key.Fail("given twice");
    const Ctx entry{root.source, name, kv.second};
    const bool group = name.find('.') == std::string::npos;
    spec.parameters.push_back(ReadEntry(entry, name, group));
  }
  return spec;
}

}  // namespace

UncertaintySpec yamlio::UncertaintyFromCtx(const Ctx& root) { return FromCtx(root); }

UncertaintySpec UncertaintyFromYaml(const std::string& text, const std::string& source) {
  const Ctx root = yamlio::Parse(text, source);
  if (!root.node.IsMap())
    throw InputError(fmt::format("{}: expected a YAML map of keys at the top level", source));
  return FromCtx(root);
}

UncertaintySpec LoadUncertainty(const std::string& path) { return FromCtx(yamlio::ParseFile(path)); }

}  // namespace rovbench
