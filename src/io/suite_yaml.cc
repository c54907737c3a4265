#include "rovbench/io/suite_yaml.h"

#include <fmt/format.h>
#include <openssl/evp.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "ctx_readers.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/model/vehicle.h"
#include "yaml_util.h"

namespace rovbench {

namespace {

using yamlio::Ctx;

std::string ReadBytes(const std::string& path, const std::string& named_by) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file", named_by));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A path in the suite file, relative to its directory.
std::string Resolve(const std::string& suite_path, const std::string& p) {
  const std::filesystem::path fp(p);
  if (fp.is_absolute()) return p;
  return (std::filesystem::path(suite_path).parent_path() / fp).lexically_normal().string();
}

int MetricIndex(const Ctx& key, const std::string& name) {
  const std::optional<int> i = FindSuiteMetric(name);
  if (!i) {
    std::vector<std::string> names;
    for (const SuiteMetricInfo& m : SuiteMetrics()) names.emplace_back(m.name);
    key.Fail(fmt::format("unknown metric '{}' (known: {})", name, fmt::join(names, ", ")));
  }
  return *i;
}

std::vector<std::pair<int, double>> ReadMetricMap(const Ctx& c) {
  c.RequireMap();
  std::vector<std::pair<int, double>> out;
  for (const auto& kv : c.node) {
    const std::string name = c.KeyName(kv.first);
    const Ctx key{c.source, c.key + "." + name, kv.first};
    const int i = MetricIndex(key, name);
    const Ctx value{c.source, c.key + "." + name, kv.second};
    out.emplace_back(i, value.Number());
  }
  return out;
}

struct Reader {
  std::string path;
  std::string hashed;  // the bytes the content hash covers, in reading order

  std::string Named(const Ctx& c) {
    const std::string rel = c.String();
    const std::string full = Resolve(path, rel);
    std::string where;
    try {
      hashed += '\0' + rel + '\0' + ReadBytes(full, full);
    } catch (const InputError&) {
      c.Fail(fmt::format("cannot open file {}", full));
    }
    return full;
  }

  Vehicle ReadVehicleFile(const Ctx& c, std::string* source) {
    const std::string full = Named(c);
    *source = full;
    return LoadVehicle(full);
  }

  SuiteScenario ReadScenario(const Ctx& c, const Vehicle& vehicle) {
    c.RequireMap();
    c.OnlyKeys({"name", "description", "weight", "scenario", "scenario_file", "plant_vehicle", "family",
                "success", "reference", "settle_band"});
    SuiteScenario s;
    s.name = c.Child("name").String();
    if (c.Has("description")) s.description = c.Child("description").String();
    if (c.Has("weight")) s.weight = c.Child("weight").Number();
    if (c.Has("scenario") == c.Has("scenario_file")) c.Fail("give exactly one of scenario and scenario_file");
    const int n = vehicle.thruster_count();
    if (c.Has("scenario")) {
      s.task = yamlio::ControlScenarioFromCtx(c.Child("scenario"), n);
    } else {
      const std::string full = Named(c.Child("scenario_file"));
      s.task = yamlio::ControlScenarioFromCtx(yamlio::ParseFile(full), n);
    }
    if (c.Has("plant_vehicle"))
      s.plant_vehicle = ReadVehicleFile(c.Child("plant_vehicle"), &s.plant_vehicle_source);
    if (c.Has("family")) {
      const Ctx f = c.Child("family");
      f.RequireMap();
      f.OnlyKeys({"samples", "seed", "uncertainty", "min_success_rate"});
      SuiteFamily fam;
      const double samples = f.Child("samples").Number();
      if (samples != std::floor(samples) || samples < 1 || samples > 100000)
        f.Child("samples").Fail("must be a whole number in [1, 100000]");
      fam.samples = static_cast<int>(samples);
      if (f.Has("seed")) {
        const double seed = f.Child("seed").Number();
        if (seed != std::floor(seed) || seed < 0 || seed > 9007199254740992.0)
          f.Child("seed").Fail("must be a whole number in [0, 2^53]");
        fam.seed = static_cast<std::uint64_t>(seed);
      }
      fam.uncertainty = yamlio::UncertaintyFromCtx(f.Child("uncertainty"));
      if (f.Has("min_success_rate")) fam.min_success_rate = f.Child("min_success_rate").Number();
      s.family = fam;
    }
    if (c.Has("success")) s.criteria = ReadMetricMap(c.Child("success"));
    s.reference = ReadMetricMap(c.Child("reference"));
    if (c.Has("settle_band")) {
      const Ctx b = c.Child("settle_band");
      b.RequireMap();
      b.OnlyKeys({"position_m", "heading_rad"});
      if (b.Has("position_m")) s.bands.position_m = b.Child("position_m").Number();
      if (b.Has("heading_rad")) s.bands.heading_rad = b.Child("heading_rad").Number();
    }
    return s;
  }
};

}  // namespace

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr) != 1)
    throw RunError("SHA-256: OpenSSL's EVP_Digest failed");
  std::string out = "sha256:";
  for (unsigned int i = 0; i < len; ++i) out += fmt::format("{:02x}", digest[i]);
  return out;
}

Suite LoadSuite(const std::string& path) {
  Reader r{path, ""};
  r.hashed = ReadBytes(path, path);
  const Ctx root = yamlio::ParseFile(path);
  root.OnlyKeys({"suite", "version", "description", "vehicle", "scenarios"});
  Suite s;
  s.source = path;
  s.name = root.Child("suite").String();
  const double version = root.Child("version").Number();
  if (version != std::floor(version) || version < 1 || version > 1e6)
    root.Child("version").Fail("must be a whole number >= 1");
  s.version = static_cast<int>(version);
  if (root.Has("description")) s.description = root.Child("description").String();
  if (root.Has("vehicle")) {
    s.vehicle = r.ReadVehicleFile(root.Child("vehicle"), &s.vehicle_source);
  } else {
    s.vehicle = BenchmarkVehicle();
  }
  const Ctx list = root.Child("scenarios");
  list.RequireSequence();
  for (std::size_t i = 0; i < list.node.size(); ++i)
    s.scenarios.push_back(r.ReadScenario(list.Item(i), s.vehicle));
  s.content_hash = Sha256Hex(r.hashed);
  ValidateSuite(s);
  return s;
}

std::string DefaultSuitePath() {
  const std::string file = "rovbench-v1.yaml";
  if (const char* dir = std::getenv("ROVBENCH_SUITE_DIR"); dir != nullptr && *dir != '\0')
    return std::string(dir) + "/" + file;
  // An installed program reads its share directory, found from the executable
  // (bin/../share/rovbench/suites) so that the prefix can move; a build tree the source tree's.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share/rovbench/suites" / file;
    if (std::filesystem::exists(installed, ec)) return installed.string();
  }
  const std::filesystem::path source = std::filesystem::path(ROVBENCH_SUITE_DIR) / file;
  return source.string();
}

}  // namespace rovbench
