#include "rovbench/web/viewer_data.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/io/identification_data.h"
#include "rovbench/io/results.h"

namespace rovbench::web {

namespace {

constexpr std::array<const char*, 6> kReferenceColumns = {"x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d"};
// The identification record's pose and velocity channels, in state order, with their units.
constexpr std::array<std::pair<const char*, const char*>, 12> kStateChannels = {{{"x", "m"},
                                                                                 {"y", "m"},
                                                                                 {"z", "m"},
                                                                                 {"phi", "rad"},
                                                                                 {"theta", "rad"},
                                                                                 {"psi", "rad"},
                                                                                 {"u", "m_s"},
                                                                                 {"v", "m_s"},
                                                                                 {"w", "m_s"},
                                                                                 {"p", "rad_s"},
                                                                                 {"q", "rad_s"},
                                                                                 {"r", "rad_s"}}};

std::string FirstLine(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open", path));
  std::string line;
  std::getline(in, line);
  return line;
}

ViewerRun FromIdentification(const std::string& path) {
  const IdentificationData d = ReadIdentificationCsv(path);
  ViewerRun run;
  run.kind = "experiment";
  run.t = d.t;
  run.commands = d.commands;
  run.states = MatX::Zero(12, d.samples());
  for (int i = 0; i < 12; ++i) {
    const auto [name, unit] = kStateChannels[static_cast<std::size_t>(i)];
    if (!d.HasChannel(name)) continue;
    if (d.Unit(name) != unit) {
      throw InputError(
          fmt::format("{}: channel '{}' is in {}, the viewer expects {}", path, name, d.Unit(name), unit));
    }
    run.states.row(i) = d.Channel(name).transpose();
  }
  return run;
}

// A name PREFIX<digits>_SUFFIX: its index and suffix. The index is 0 (never valid) for a leading
// zero or a number too large for an int, so that the caller reports the column rather than
// silently merging `tether01_x` with `tether1_x`. Other names are not PREFIX's columns: false.
bool SplitIndexed(std::string_view name, std::string_view prefix, int* index, std::string_view* suffix) {
  if (!name.starts_with(prefix)) return false;
  const std::string_view rest = name.substr(prefix.size());
  const std::size_t underscore = rest.find('_');
  if (underscore == 0 || underscore == std::string_view::npos) return false;
  const std::string_view digits = rest.substr(0, underscore);
  if (!std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c) != 0; }))
    return false;
  int value = 0;
  const std::from_chars_result parsed = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  *index = (parsed.ec != std::errc() || digits.front() == '0') ? 0 : value;
  *suffix = rest.substr(underscore + 1);
  return true;
}

// The optional columns of a result CSV after its commands, found by name: the writer orders them
// (extension states, reference, thrust), but other tools that keep the header may not.
class ExtraColumns {
 public:
  ExtraColumns(const std::string& path, const ResultColumns& extra, int first_column)
      : path_(path), extra_(extra), first_column_(first_column) {}

  // Row of `name` in extra.values, or -1.
  int Find(std::string_view name) const {
    const auto it = std::find(extra_.names.begin(), extra_.names.end(), name);
    return it == extra_.names.end() ? -1 : static_cast<int>(it - extra_.names.begin());
  }

  // The header is line 1: errors take the reader's FILE:LINE form and name the column.
  InputError ColumnError(int row, const std::string& what) const {
    return InputError(fmt::format("{}:1: column {} '{}': {}", path_, first_column_ + row + 1,
                                  extra_.names[static_cast<std::size_t>(row)], what));
  }
  InputError MissingError(const std::string& name, const std::string& what) const {
    return InputError(fmt::format("{}:1: missing column '{}': {}", path_, name, what));
  }

  // Records `row` as `slot`, refusing a second column of the same name (the reader allows it).
  void Claim(int* slot, int row) const {
    if (*slot >= 0) throw ColumnError(row, fmt::format("repeats column {}", first_column_ + *slot + 1));
    *slot = row;
  }

  // n x N actual thrust from F1_N..Fn_N, all of them or none (a partial set would draw some
  // thrusters' real thrust beside others' command, which reads as a fault); empty when none.
  MatX ActualThrust(int n_thrusters) const {
    const std::string every = fmt::format("the thrust columns are F1_N..F{}_N, all or none", n_thrusters);
    std::vector<int> rows(static_cast<std::size_t>(n_thrusters), -1);
    bool any = false;
    for (int row = 0; row < static_cast<int>(extra_.names.size()); ++row) {
      int index = 0;
      std::string_view suffix;
      if (!SplitIndexed(extra_.names[static_cast<std::size_t>(row)], "F", &index, &suffix) || suffix != "N")
        continue;
      if (index < 1 || index > n_thrusters) {
        throw ColumnError(row, fmt::format("the file has {} thrusters; {}", n_thrusters, every));
      }
      Claim(&rows[static_cast<std::size_t>(index - 1)], row);
      any = true;
    }
    if (!any) return MatX();
    MatX thrust(n_thrusters, extra_.values.cols());
    for (int i = 0; i < n_thrusters; ++i) {
      const int row = rows[static_cast<std::size_t>(i)];
      if (row < 0) throw MissingError(fmt::format("F{}_N", i + 1), every);
      thrust.row(i) = extra_.values.row(row);
    }
    return thrust;
  }

  // 3K x N node positions from tetherK_x, _y, _z for K = 1..K; the velocities _vx, _vy, _vz are
  // not drawn but must come for every node or none, so that a file cut or merged by hand (a node
  // or a component lost) is refused rather than drawn as a shorter or bent tether.
  MatX TetherNodes() const {
    constexpr std::array<std::string_view, 6> kComponents = {"x", "y", "z", "vx", "vy", "vz"};
    const std::string every =
        "a tether has tetherK_x, _y and _z (and _vx, _vy, _vz for every node or none) for K = 1, 2, ...";
    std::map<int, std::array<int, 6>> nodes;  // index -> row of each component, -1 if absent
    bool velocities = false;
    for (int row = 0; row < static_cast<int>(extra_.names.size()); ++row) {
      int index = 0;
      std::string_view suffix;
      if (!SplitIndexed(extra_.names[static_cast<std::size_t>(row)], "tether", &index, &suffix)) continue;
      const auto c = std::find(kComponents.begin(), kComponents.end(), suffix);
      if (c == kComponents.end() || index < 1) throw ColumnError(row, every);
      auto [it, fresh] = nodes.try_emplace(index);
      if (fresh) it->second.fill(-1);
      Claim(&it->second[static_cast<std::size_t>(c - kComponents.begin())], row);
      velocities = velocities || c - kComponents.begin() >= 3;
    }
    if (nodes.empty()) return MatX();
    // std::map is ordered: the last key is K, and every index below it must be there too.
    const int n_nodes = nodes.rbegin()->first;
    MatX tether(3 * n_nodes, extra_.values.cols());
    const std::array<int, 6> none = {-1, -1, -1, -1, -1, -1};
    for (int k = 1; k <= n_nodes; ++k) {
      const auto it = nodes.find(k);
      const std::array<int, 6>& rows = it == nodes.end() ? none : it->second;
      for (std::size_t c = 0; c < (velocities ? 6u : 3u); ++c) {
        if (rows[c] < 0) throw MissingError(fmt::format("tether{}_{}", k, kComponents[c]), every);
      }
      for (int c = 0; c < 3; ++c)
        tether.row(3 * (k - 1) + c) = extra_.values.row(rows[static_cast<std::size_t>(c)]);
    }
    return tether;
  }

 private:
  const std::string& path_;
  const ResultColumns& extra_;
  int first_column_;  // 0-based header column of extra's first name
};

void AppendNumbers(fmt::memory_buffer& out, const auto& row) {
  out.push_back('[');
  for (Eigen::Index k = 0; k < row.size(); ++k) {
    if (k > 0) out.push_back(',');
    fmt::format_to(std::back_inserter(out), "{:.7g}", row(k));
  }
  out.push_back(']');
}

void AppendRows(fmt::memory_buffer& out, const MatX& m) {
  out.push_back('[');
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (i > 0) out.push_back(',');
    AppendNumbers(out, m.row(i));
  }
  out.push_back(']');
}

nlohmann::json Vector(const auto& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

}  // namespace

ViewerRun LoadViewerRun(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: no such file", path));
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  ViewerRun run;
  if (ext == ".mat") {
    const SimulationResult r = ReadResultMat(path);
    run.kind = "open-loop";
    run.t = r.t;
    run.states = r.states;
    run.commands = r.commands;
  } else if (FirstLine(path).rfind("t_s", 0) == 0) {
    run = FromIdentification(path);
  } else {
    ResultColumns extra;
    const SimulationResult r = ReadResultCsv(path, &extra);
    run.kind = "open-loop";
    run.t = r.t;
    run.states = r.states;
    run.commands = r.commands;
    const ExtraColumns columns(path, extra, 1 + 12 + static_cast<int>(r.commands.rows()));
    // A closed-loop run carries its reference; take it when all six columns are there.
    std::array<int, 6> rows{};
    int found = 0;
    for (std::size_t i = 0; i < kReferenceColumns.size(); ++i) {
      rows[i] = columns.Find(kReferenceColumns[i]);
      found += rows[i] >= 0;
    }
    if (found == 6) {
      run.kind = "closed-loop";
      run.reference.resize(6, r.samples());
      for (int i = 0; i < 6; ++i) run.reference.row(i) = extra.values.row(rows[static_cast<std::size_t>(i)]);
      run.targets = RestingPoses(run.reference);
    }
    run.thrust = columns.ActualThrust(static_cast<int>(r.commands.rows()));
    run.tether = columns.TetherNodes();
  }
  run.source = path;
  if (run.t.size() == 0) throw InputError(fmt::format("{}: no samples", path));
  return run;
}

std::vector<Vec6> RestingPoses(const MatX& reference) {
  // A held set-point repeats exactly; a path that moves, however slowly, changes by more than
  // round-off. Two rests within a micrometre (microradian) are one pose.
  constexpr double kStill = 1e-12, kSame = 1e-6;
  std::vector<Vec6> poses;
  for (Eigen::Index k = 1; k < reference.cols(); ++k) {
    const Vec6 now = reference.col(k);
    const Vec6 step = now - Vec6(reference.col(k - 1));
    if ((step.cwiseAbs().array() > kStill * (1.0 + now.cwiseAbs().array())).any()) continue;
    if (!poses.empty() && (poses.back() - now).cwiseAbs().maxCoeff() <= kSame) continue;
    poses.push_back(now);
  }
  return poses;
}

std::string ViewerRunJson(const ViewerRun& run, const Vehicle& vehicle) {
  fmt::memory_buffer out;
  const auto key = [&](const char* name) { fmt::format_to(std::back_inserter(out), ",\"{}\":", name); };
  fmt::format_to(std::back_inserter(out), "{{\"source\":{},\"kind\":\"{}\"",
                 nlohmann::json(std::filesystem::path(run.source).filename().string()).dump(), run.kind);
  key("t");
  AppendNumbers(out, run.t);
  key("eta");
  AppendRows(out, run.states.topRows(6));
  key("nu");
  AppendRows(out, run.states.bottomRows(6));
  key("u");
  AppendRows(out, run.commands);
  // The file's own thrust includes the thrusters' lag and faults, which f_T * command does not.
  const Eigen::Index n = run.t.size();
  if (run.thrust.size() > 0 && (run.thrust.rows() != run.commands.rows() || run.thrust.cols() != n)) {
    throw std::logic_error("ViewerRunJson: thrust must be n x N like the commands");
  }
  if (run.tether.size() > 0 && (run.tether.rows() % 3 != 0 || run.tether.cols() != n)) {
    throw std::logic_error("ViewerRunJson: tether must be 3K x N");
  }
  key("thrust");
  AppendRows(out, run.thrust.size() > 0 ? run.thrust : MatX(vehicle.thruster_gain * run.commands));
  key("reference");
  if (run.reference.size() == 0) {
    fmt::format_to(std::back_inserter(out), "null");
  } else {
    AppendRows(out, run.reference);
  }
  key("targets");
  out.push_back('[');
  for (std::size_t i = 0; i < run.targets.size(); ++i) {
    if (i > 0) out.push_back(',');
    AppendNumbers(out, run.targets[i]);
  }
  out.push_back(']');
  if (run.tether.size() > 0) {
    // Sample-major, unlike the other series: the page draws one sample's nodes as one line.
    key("tether");
    out.push_back('[');
    for (Eigen::Index k = 0; k < n; ++k) {
      if (k > 0) out.push_back(',');
      out.push_back('[');
      for (Eigen::Index j = 0; j < run.tether.rows() / 3; ++j) {
        if (j > 0) out.push_back(',');
        AppendNumbers(out, run.tether.col(k).segment<3>(3 * j));
      }
      out.push_back(']');
    }
    out.push_back(']');
  }
  nlohmann::json names = {{"eta", std::vector<std::string>(kPoseNames, kPoseNames + 6)},
                          {"nu", std::vector<std::string>(kVelocityNames, kVelocityNames + 6)}};
  names["u"] = nlohmann::json::array();
  for (Eigen::Index j = 0; j < run.commands.rows(); ++j) names["u"].push_back(fmt::format("u{}", j + 1));
  key("names");
  fmt::format_to(std::back_inserter(out), "{}}}", names.dump());
  return fmt::to_string(out);
}

std::vector<ThrusterGlyph> ThrusterGlyphs(const Vehicle& vehicle) {
  std::vector<ThrusterGlyph> glyphs;
  const double limit =
      std::max(vehicle.command_max_V.cwiseAbs().maxCoeff(), vehicle.command_min_V.cwiseAbs().maxCoeff());
  for (int i = 0; i < vehicle.thruster_count(); ++i) {
    const Vec3 force = vehicle.thruster_matrix.col(i).head<3>();
    const Vec3 moment = vehicle.thruster_matrix.col(i).tail<3>();
    ThrusterGlyph g;
    const double norm = force.norm();
    // A pure-moment column (no force) has no line of action: draw it at the origin, pointing up.
    g.direction = norm > 1e-12 ? Vec3(force / norm) : Vec3(0, 0, -1);
    g.position_m = norm > 1e-12 ? Vec3(force.cross(moment) / (norm * norm)) : Vec3::Zero();
    g.max_thrust_N = vehicle.thruster_gain * limit;
    glyphs.push_back(g);
  }
  return glyphs;
}

std::string VehicleJson(const Vehicle& vehicle) {
  const std::vector<ThrusterGlyph> glyphs = ThrusterGlyphs(vehicle);
  Vec3 lo = vehicle.r_b_m.cwiseMin(Vec3::Zero()), hi = vehicle.r_b_m.cwiseMax(Vec3::Zero());
  nlohmann::json thrusters = nlohmann::json::array();
  for (std::size_t i = 0; i < glyphs.size(); ++i) {
    lo = lo.cwiseMin(glyphs[i].position_m);
    hi = hi.cwiseMax(glyphs[i].position_m);
    thrusters.push_back({{"name", fmt::format("T{}", i + 1)},
                         {"position_m", Vector(glyphs[i].position_m)},
                         {"direction", Vector(glyphs[i].direction)},
                         {"max_thrust_N", glyphs[i].max_thrust_N}});
  }
  const Vec3 min_size(0.8, 0.6, 0.5);
  const Vec3 centre = 0.5 * (lo + hi);
  const Vec3 half = (0.5 * (hi - lo) + Vec3::Constant(0.1)).cwiseMax(0.5 * min_size);
  const nlohmann::json doc = {
      {"name", vehicle.name},
      {"thrusters", thrusters},
      {"frame_m", {{"min", Vector(Vec3(centre - half))}, {"max", Vector(Vec3(centre + half))}}},
      {"r_b_m", Vector(vehicle.r_b_m)},
      {"r_g_m", Vector(vehicle.r_g_m)}};
  return doc.dump();
}

}  // namespace rovbench::web
