#include "rovbench/io/scorecard.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/results.h"

namespace rovbench {

namespace {

using Json = nlohmann::ordered_json;

Json Value(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

Json Metrics(const SuiteMetricValues& m) {
  Json j = Json::object();
  for (int i = 0; i < kSuiteMetricCount; ++i)
    j[SuiteMetrics()[static_cast<std::size_t>(i)].name] = Value(m[static_cast<std::size_t>(i)]);
  return j;
}

std::string Cell(double v, const char* fmt_spec = "{:.4g}") {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "never";
  return fmt::format(fmt::runtime(fmt_spec), v);
}

// Reading back: every access names the file and the key.
struct In {
  std::string path;
  [[noreturn]] void Fail(const std::string& key, const std::string& why) const {
    throw InputError(fmt::format("{}: {}: {}", path, key, why));
  }
  const Json& Get(const Json& j, const std::string& key, const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) Fail(where.empty() ? key : where + "." + key, "missing");
    return j.at(key);
  }
  std::string String(const Json& j, const std::string& key, const std::string& where = "") const {
    const Json& v = Get(j, key, where);
    if (!v.is_string()) Fail(where.empty() ? key : where + "." + key, "must be a string");
    return v.get<std::string>();
  }
  double Number(const Json& j, const std::string& key, const std::string& where = "") const {
    const Json& v = Get(j, key, where);
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (v.is_string() && v.get<std::string>() == "inf") return std::numeric_limits<double>::infinity();
    if (!v.is_number()) Fail(where.empty() ? key : where + "." + key, "must be a number, null or \"inf\"");
    return v.get<double>();
  }
  /// A count or a version: a whole number in [0, 2^31); anything else (1e43, -1, 2.5, null) would
  /// not survive the conversion to int (UBSan found 1e43 through the fuzzer).
  int Count(const Json& j, const std::string& key, const std::string& where = "") const {
    const double x = Number(j, key, where);
    if (!(x >= 0.0 && x < 2147483648.0 && x == std::floor(x)))
      Fail(where.empty() ? key : where + "." + key, fmt::format("must be a whole number >= 0, got {}", x));
    return static_cast<int>(x);
  }
};

}  // namespace

std::string ScorecardJson(const Scorecard& c) {
  Json j;
  j["schema"] = "rovbench-scorecard";
  j["schema_version"] = Scorecard::kSchemaVersion;
  j["suite"] = {{"name", c.suite}, {"version", c.suite_version}, {"hash", c.suite_hash}};
  j["rovbench_version"] = c.rovbench_version;
  Json gains = Json::object();
  for (const auto& [name, v] : c.controller.gains)
    gains[name] = std::vector<double>(v.data(), v.data() + v.size());
  j["controller"] = {{"label", c.controller.label},
                     {"kind", c.controller.kind},
                     {"type", c.controller.type},
                     {"preset", c.controller.preset},
                     {"gains", gains},
                     {"origin", c.controller.origin}};
  j["score"] = c.score;
  Json scenarios = Json::array();
  for (const ScenarioScore& s : c.scenarios) {
    Json e;
    e["name"] = s.name;
    e["weight"] = s.weight;
    e["success"] = s.success;
    e["score"] = s.score;
    e["failure"] = s.failure.empty() ? Json(nullptr) : Json(s.failure);
    e["samples"] = s.samples;
    e["succeeded"] = s.succeeded;
    e["success_rate"] = s.success_rate;
    e["metrics"] = Metrics(s.metrics);
    if (s.samples > 1) e["p95"] = Metrics(s.p95);
    scenarios.push_back(std::move(e));
  }
  j["scenarios"] = std::move(scenarios);
  return j.dump(2) + "\n";
}

Scorecard ReadScorecard(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(fmt::format("{}: cannot open file", path));
  std::stringstream ss;
  ss << f.rdbuf();
  Json j;
  try {
    j = Json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not JSON: {}", path, e.what()));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond a double (1e400): nlohmann refuses it with its own exception (the fuzzer's find).
    throw InputError(fmt::format("{}: a number out of the range of a double: {}", path, e.what()));
  }
  const In in{path};
  if (!j.is_object() || !j.contains("schema") || j["schema"] != "rovbench-scorecard")
    in.Fail("schema", "not a rovbench scorecard");
  if (in.Number(j, "schema_version") != Scorecard::kSchemaVersion) {
    in.Fail("schema_version", fmt::format("this rovbench reads version {}, the file has {}",
                                          Scorecard::kSchemaVersion, in.Number(j, "schema_version")));
  }
  Scorecard c;
  const Json& suite = in.Get(j, "suite", "");
  c.suite = in.String(suite, "name", "suite");
  c.suite_version = in.Count(suite, "version", "suite");
  c.suite_hash = in.String(suite, "hash", "suite");
  c.rovbench_version = in.String(j, "rovbench_version");
  const Json& ctl = in.Get(j, "controller", "");
  c.controller.label = in.String(ctl, "label", "controller");
  c.controller.kind = in.String(ctl, "kind", "controller");
  c.controller.type = in.String(ctl, "type", "controller");
  c.controller.preset = in.String(ctl, "preset", "controller");
  c.controller.origin = in.String(ctl, "origin", "controller");
  c.score = in.Number(j, "score");
  const Json& list = in.Get(j, "scenarios", "");
  if (!list.is_array()) in.Fail("scenarios", "must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = fmt::format("scenarios[{}]", i);
    const Json& e = list[i];
    ScenarioScore s;
    s.name = in.String(e, "name", where);
    s.weight = in.Number(e, "weight", where);
    const Json& ok = in.Get(e, "success", where);
    if (!ok.is_boolean()) in.Fail(where + ".success", "must be true or false");
    s.success = ok.get<bool>();
    s.score = in.Number(e, "score", where);
    const Json& failure = in.Get(e, "failure", where);
    s.failure = failure.is_string() ? failure.get<std::string>() : "";
    s.samples = in.Count(e, "samples", where);
    s.succeeded = in.Count(e, "succeeded", where);
    s.success_rate = in.Number(e, "success_rate", where);
    const Json& m = in.Get(e, "metrics", where);
    s.p95.fill(std::numeric_limits<double>::quiet_NaN());
    for (int k = 0; k < kSuiteMetricCount; ++k) {
      const char* name = SuiteMetrics()[static_cast<std::size_t>(k)].name;
      s.metrics[static_cast<std::size_t>(k)] = in.Number(m, name, where + ".metrics");
      if (s.samples > 1)
        s.p95[static_cast<std::size_t>(k)] = in.Number(in.Get(e, "p95", where), name, where + ".p95");
    }
    c.scenarios.push_back(std::move(s));
  }
  return c;
}

std::string ScorecardMarkdown(const Scorecard& c) {
  std::string out =
      fmt::format("# Scorecard: {} on {} v{}\n\n", c.controller.label, c.suite, c.suite_version);
  out += fmt::format("- controller: `{}` ({}{})\n", c.controller.label, c.controller.kind,
                     c.controller.origin.empty() ? "" : ", " + c.controller.origin);
  out += fmt::format("- suite: {} version {}, {}\n", c.suite, c.suite_version, c.suite_hash);
  out += fmt::format("- rovbench {}\n", c.rovbench_version);
  int passed = 0;
  for (const ScenarioScore& s : c.scenarios) passed += s.success ? 1 : 0;
  out += fmt::format("- **score {:.1f}** of 100; {} of {} scenarios passed\n\n", c.score, passed,
                     c.scenarios.size());
  out +=
      "| scenario | weight | passed | score | position IAE [m s] | position RMS [m] | position max [m] | "
      "final [m] "
      "| heading RMS [rad] | effort [V s] | saturated [s] | max roll [rad] | max pitch [rad] | failure |\n";
  out += "|---|---:|:---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  auto m = [](const ScenarioScore& s, SuiteMetric k) { return Cell(s.metrics[static_cast<std::size_t>(k)]); };
  for (const ScenarioScore& s : c.scenarios) {
    std::string failure = s.failure;
    std::replace(failure.begin(), failure.end(), '\n', ' ');
    std::replace(failure.begin(), failure.end(), '|', '/');
    if (failure.size() > 200) failure = failure.substr(0, 200) + "...";
    out += fmt::format(
        "| {}{} | {:g} | {} | {:.1f} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", s.name,
        s.samples > 1 ? fmt::format(" ({} of {} ok, medians)", s.succeeded, s.samples) : "", s.weight,
        s.success ? "yes" : "**no**", s.score, m(s, SuiteMetric::PositionIae), m(s, SuiteMetric::PositionRms),
        m(s, SuiteMetric::PositionMax), m(s, SuiteMetric::PositionFinal), m(s, SuiteMetric::HeadingRms),
        m(s, SuiteMetric::Effort), m(s, SuiteMetric::TimeSaturated), m(s, SuiteMetric::MaxRoll),
        m(s, SuiteMetric::MaxPitch), failure);
  }
  return out;
}

std::string TimingJson(const SuiteTiming& t) {
  Json j;
  j["threads"] = t.threads;
  j["total_s"] = t.total_s;
  Json s = Json::object();
  for (const auto& [name, wall] : t.scenarios) s[name] = wall;
  j["scenarios_s"] = s;
  return j.dump(2) + "\n";
}

void WriteSuiteFiles(const std::string& dir, const SuiteResult& r) {
  const std::filesystem::path d(dir);
  WriteTextAtomically((d / "scorecard.json").string(), ScorecardJson(r.scorecard));
  WriteTextAtomically((d / "scorecard.md").string(), ScorecardMarkdown(r.scorecard));
  WriteTextAtomically((d / "timing.json").string(), TimingJson(r.timing));
  std::error_code ec;
  std::filesystem::create_directories(d / "runs", ec);
  if (ec) throw IoError(fmt::format("{}: cannot create directory: {}", (d / "runs").string(), ec.message()));
  for (const SuiteRunLog& log : r.logs) {
    const bool family = !log.more_samples.empty();
    const std::string first = family ? log.scenario + "_s00.csv" : log.scenario + ".csv";
    if (log.run.samples() > 0) WriteClosedLoopCsv(log.run, (d / "runs" / first).string());
    for (std::size_t i = 0; i < log.more_samples.size(); ++i) {
      if (log.more_samples[i].samples() > 0) {
        WriteClosedLoopCsv(log.more_samples[i],
                           (d / "runs" / fmt::format("{}_s{:02d}.csv", log.scenario, i + 1)).string());
      }
    }
    if (log.baseline && log.baseline->samples() > 0)
      WriteClosedLoopCsv(*log.baseline, (d / "runs" / (log.scenario + "_baseline.csv")).string());
  }
}

LeaderboardFormat ParseLeaderboardFormat(const std::string& name, const std::string& what) {
  if (name == "text") return LeaderboardFormat::Text;
  if (name == "markdown") return LeaderboardFormat::Markdown;
  if (name == "csv") return LeaderboardFormat::Csv;
  if (name == "json") return LeaderboardFormat::Json;
  throw InputError(fmt::format("{}: unknown format '{}' (text, markdown, csv, json)", what, name));
}

std::string Leaderboard(const std::vector<std::pair<std::string, Scorecard>>& cards,
                        LeaderboardFormat format) {
  if (cards.empty()) throw InputError("suite compare: no scorecards");
  const Scorecard& first = cards.front().second;
  std::vector<std::string> labels;
  for (const auto& [where, c] : cards) {
    if (c.suite != first.suite || c.suite_version != first.suite_version ||
        c.suite_hash != first.suite_hash) {
      throw InputError(
          fmt::format("{}: scored on {} v{} ({}), not on {} v{} ({}) like {}: scores of different "
                      "suites do not compare",
                      where, c.suite, c.suite_version, c.suite_hash, first.suite, first.suite_version,
                      first.suite_hash, cards.front().first));
    }
    std::vector<std::string> names, first_names;
    for (const ScenarioScore& s : c.scenarios) names.push_back(s.name);
    for (const ScenarioScore& s : first.scenarios) first_names.push_back(s.name);
    if (names != first_names) {
      throw InputError(
          fmt::format("{}: scored on {} scenario(s), {} on {}: a leaderboard compares runs of the same "
                      "scenarios (run both with the same --scenarios, or none)",
                      where, names.size(), cards.front().first, first_names.size()));
    }
    if (std::find(labels.begin(), labels.end(), c.controller.label) != labels.end())
      throw InputError(fmt::format("{}: controller '{}' is on the board twice", where, c.controller.label));
    labels.push_back(c.controller.label);
  }
  std::vector<const Scorecard*> ranked;
  for (const auto& [where, c] : cards) ranked.push_back(&c);
  std::stable_sort(ranked.begin(), ranked.end(), [](const Scorecard* a, const Scorecard* b) {
    return a->score != b->score ? a->score > b->score : a->controller.label < b->controller.label;
  });
  std::vector<std::string> scenarios;
  for (const ScenarioScore& s : first.scenarios) scenarios.push_back(s.name);
  auto score_of = [](const Scorecard& c, const std::string& name) -> std::string {
    for (const ScenarioScore& s : c.scenarios)
      if (s.name == name) return s.success ? fmt::format("{:.1f}", s.score) : "fail";
    return "-";
  };
  auto passed = [](const Scorecard& c) {
    int n = 0;
    for (const ScenarioScore& s : c.scenarios) n += s.success ? 1 : 0;
    return fmt::format("{}/{}", n, c.scenarios.size());
  };
  std::string out;
  if (format == LeaderboardFormat::Json) {
    Json j;
    j["suite"] = {{"name", first.suite}, {"version", first.suite_version}, {"hash", first.suite_hash}};
    Json rows = Json::array();
    int rank = 0;
    for (const Scorecard* c : ranked) {
      Json per = Json::object();
      for (const ScenarioScore& s : c->scenarios) per[s.name] = {{"success", s.success}, {"score", s.score}};
      rows.push_back({{"rank", ++rank},
                      {"controller", c->controller.label},
                      {"kind", c->controller.kind},
                      {"score", c->score},
                      {"passed", passed(*c)},
                      {"scenarios", per}});
    }
    j["leaderboard"] = rows;
    return j.dump(2) + "\n";
  }
  if (format == LeaderboardFormat::Csv) {
    out = "rank,controller,kind,score,passed";
    for (const std::string& s : scenarios) out += "," + s;
    out += "\n";
    int rank = 0;
    for (const Scorecard* c : ranked) {
      out += fmt::format("{},{},{},{:.6g},{}", ++rank, c->controller.label, c->controller.kind, c->score,
                         passed(*c));
      for (const std::string& s : scenarios) out += "," + score_of(*c, s);
      out += "\n";
    }
    return out;
  }
  if (format == LeaderboardFormat::Markdown) {
    out = fmt::format("Leaderboard on {} v{} ({})\n\n| rank | controller | kind | score | passed |",
                      first.suite, first.suite_version, first.suite_hash);
    for (const std::string& s : scenarios) out += " " + s + " |";
    out += "\n|---:|---|---|---:|:---:|";
    for (std::size_t i = 0; i < scenarios.size(); ++i) out += "---:|";
    out += "\n";
    int rank = 0;
    for (const Scorecard* c : ranked) {
      out += fmt::format("| {} | {} | {} | **{:.1f}** | {} |", ++rank, c->controller.label,
                         c->controller.kind, c->score, passed(*c));
      for (const std::string& s : scenarios) out += " " + score_of(*c, s) + " |";
      out += "\n";
    }
    return out;
  }
  out = fmt::format("leaderboard: {} v{} ({})\n", first.suite, first.suite_version, first.suite_hash);
  out += fmt::format("{:>4}  {:<24} {:<9} {:>6} {:>7}\n", "rank", "controller", "kind", "score", "passed");
  int rank = 0;
  for (const Scorecard* c : ranked) {
    out += fmt::format("{:>4}  {:<24} {:<9} {:>6.1f} {:>7}\n", ++rank, c->controller.label,
                       c->controller.kind, c->score, passed(*c));
  }
  return out;
}

}  // namespace rovbench
