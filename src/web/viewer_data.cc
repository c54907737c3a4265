#include "rovbench/web/viewer_data.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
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
    // A closed-loop run carries its reference; take it when all six columns are there.
    std::array<int, 6> rows{};
    int found = 0;
    for (std::size_t i = 0; i < kReferenceColumns.size(); ++i) {
      const auto it = std::find(extra.names.begin(), extra.names.end(), kReferenceColumns[i]);
      rows[i] = it == extra.names.end() ? -1 : static_cast<int>(it - extra.names.begin());
      found += rows[i] >= 0;
    }
    if (found == 6) {
      run.kind = "closed-loop";
      run.reference.resize(6, r.samples());
      for (int i = 0; i < 6; ++i) run.reference.row(i) = extra.values.row(rows[static_cast<std::size_t>(i)]);
      run.targets = RestingPoses(run.reference);
    }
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
  key("thrust");
  AppendRows(out, MatX(vehicle.thruster_gain * run.commands));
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
