#include "rovbench/io/identification_data.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>
#include <system_error>

#include "csv_util.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"

namespace rovbench {

namespace {

using csvutil::SplitCells;
using csvutil::Trim;
using csvutil::WriteBytes;

// u<digits>_V with the digits the 1-based command index (no leading zero); anything else is -1.
int CommandIndex(std::string_view name) {
  if (name.size() < 4 || name.front() != 'u' || !name.ends_with("_V") || name[1] == '0') return -1;
  int index = 0;
  const char* end = name.data() + name.size() - 2;
  const auto [ptr, ec] = std::from_chars(name.data() + 1, end, index);
  if (ec != std::errc() || ptr != end) return -1;
  return index;
}

// The rule of ValidateIdentificationData: a letter, then letters or digits; not t or u<digits>.
bool ValidChannelName(std::string_view name) {
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0])) || name == "t") return false;
  if (!std::all_of(name.begin(), name.end(),
                   [](char c) { return std::isalnum(static_cast<unsigned char>(c)); }))
    return false;
  return !(name.size() > 1 && name[0] == 'u' && std::all_of(name.begin() + 1, name.end(), [](char c) {
             return std::isdigit(static_cast<unsigned char>(c));
           }));
}

}  // namespace

std::string IdentificationColumnName(const std::string& channel, const std::string& unit) {
  return channel + "_" + unit;
}

void WriteIdentificationCsv(const IdentificationData& d, const std::string& path) {
  ValidateIdentificationData(d, path);
  const Eigen::Index n_cmd = d.commands.rows();
  const Eigen::Index n_ch = d.values.rows();

  fmt::memory_buffer buf;
  fmt::format_to(std::back_inserter(buf), "t_s");
  for (Eigen::Index j = 0; j < n_cmd; ++j) fmt::format_to(std::back_inserter(buf), ",u{}_V", j + 1);
  for (Eigen::Index i = 0; i < n_ch; ++i) {
    const auto c = static_cast<std::size_t>(i);
    fmt::format_to(std::back_inserter(buf), ",{}", IdentificationColumnName(d.channels[c], d.units[c]));
  }
  buf.push_back('\n');
  // 17 significant digits: every double reads back to itself (from_chars rounds correctly).
  for (Eigen::Index k = 0; k < d.t.size(); ++k) {
    fmt::format_to(std::back_inserter(buf), "{:.17g}", d.t(k));
    for (Eigen::Index j = 0; j < n_cmd; ++j)
      fmt::format_to(std::back_inserter(buf), ",{:.17g}", d.commands(j, k));
    for (Eigen::Index i = 0; i < n_ch; ++i)
      fmt::format_to(std::back_inserter(buf), ",{:.17g}", d.values(i, k));
    buf.push_back('\n');
  }
  WriteFileAtomically(path, [&](const std::string& tmp) { WriteBytes(tmp, path, buf); });
}

IdentificationData ReadIdentificationCsv(const std::string& path, const IdentificationReadOptions& options) {
  csvutil::LineReader reader(path);
  const std::string& line = reader.line();
  auto next_line = [&] { return reader.Next(); };
  auto error = [&](const std::string& what) { return reader.Error(what); };

  if (!next_line()) {
    reader.set_line_no(1);
    throw error("empty file, expected the header line t_s,u1_V,...");
  }
  // Copies: `line` is reused for the rows.
  std::vector<std::string> header;
  for (const std::string_view cell : SplitCells(line)) header.emplace_back(cell);
  if (header.size() > csvutil::kMaxColumns)
    throw error(fmt::format("{} columns; a record has at most {}", header.size(), csvutil::kMaxColumns));
  const auto n_cols = static_cast<int>(header.size());
  if (header[0] != "t_s") {
    throw error(fmt::format("missing column t_s: the header must start with it, found '{}'", header[0]));
  }
  for (int c = 0; c < n_cols; ++c) {
    if (header[c].empty()) throw error(fmt::format("column {} of the header has no name", c + 1));
    for (int b = 0; b < c; ++b) {
      if (header[b] == header[c]) {
        throw error(fmt::format("column {} '{}' repeats column {}", c + 1, header[c], b + 1));
      }
    }
  }

  // The commands: the run of u1_V, u2_V, ... right after t_s.
  int n_cmd = 0;
  while (1 + n_cmd < n_cols && CommandIndex(header[1 + n_cmd]) == n_cmd + 1) ++n_cmd;

  IdentificationData d;
  d.source = path;
  for (int c = 1 + n_cmd; c < n_cols; ++c) {
    const std::string_view name = header[c];  // views into header, which outlives them
    if (const int index = CommandIndex(name); index > 0) {
      throw error(fmt::format(
          "column {} '{}': command columns must follow t_s as u1_V, u2_V, ... in order "
          "(expected {} here)",
          c + 1, name,
          c == 1 + n_cmd ? fmt::format("u{}_V or a channel", n_cmd + 1) : std::string("a channel")));
    }
    const size_t underscore = name.find('_');
    if (underscore == std::string_view::npos || underscore == 0) {
      throw error(
          fmt::format("column {} '{}' has no unit: channel columns are <channel>_<unit> with unit one of "
                      "{}",
                      c + 1, name, fmt::join(KnownUnits(), ", ")));
    }
    const std::string channel(name.substr(0, underscore));
    const std::string unit(name.substr(underscore + 1));
    if (!ValidChannelName(channel)) {
      throw error(
          fmt::format("column {} '{}': channel name '{}' must be a letter then letters or digits, and not "
                      "'t' or u<digits>",
                      c + 1, name, channel));
    }
    const auto& known = KnownUnits();
    if (std::find(known.begin(), known.end(), unit) == known.end()) {
      throw error(fmt::format("column {} '{}': unknown unit '{}' (known: {})", c + 1, name, unit,
                              fmt::join(known, ", ")));
    }
    d.channels.push_back(channel);
    d.units.push_back(unit);
  }

  std::vector<std::string> missing;
  for (const std::string& req : options.required_columns) {
    if (std::find(header.begin(), header.end(), req) == header.end()) missing.push_back(req);
  }
  if (!missing.empty()) {
    throw error(fmt::format("missing column{} {} (the header has {})", missing.size() > 1 ? "s" : "",
                            fmt::join(missing, ", "), fmt::join(header, ",")));
  }
  if (options.thruster_count >= 0 && n_cmd != options.thruster_count) {
    throw error(fmt::format("{} command column{}, expected {} (u1_V..u{}_V)", n_cmd, n_cmd == 1 ? "" : "s",
                            options.thruster_count, options.thruster_count));
  }

  std::vector<double> values;  // row-major, n_cols per sample
  double prev_t = 0.0;
  int prev_line = 0;
  while (next_line()) {
    if (Trim(line).empty()) continue;
    const std::vector<std::string_view> cells = SplitCells(line);
    if (static_cast<int>(cells.size()) != n_cols) {
      throw error(fmt::format("{} cell{}, the header has {} columns", cells.size(),
                              cells.size() == 1 ? "" : "s", n_cols));
    }
    for (int c = 0; c < n_cols; ++c) {
      const std::string_view cell = cells[c];
      double v = 0.0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      // out of range (1e999) parses as an error too; report it as non-finite like inf.
      if (ec == std::errc::result_out_of_range && end == cell.data() + cell.size()) {
        throw error(fmt::format("column {} ({}): non-finite value '{}'", c + 1, header[c], cell));
      }
      if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size()) {
        throw error(fmt::format("column {} ({}): '{}' is not a number", c + 1, header[c], cell));
      }
      if (!std::isfinite(v))
        throw error(fmt::format("column {} ({}): non-finite value '{}'", c + 1, header[c], cell));
      values.push_back(v);
    }
    const double t = values[values.size() - static_cast<size_t>(n_cols)];
    if (prev_line > 0 && !(t > prev_t)) {
      throw error(fmt::format("time {} s does not increase (line {} has {} s)", t, prev_line, prev_t));
    }
    prev_t = t;
    prev_line = reader.line_no();
  }
  if (reader.bad()) throw InputError(fmt::format("{}: read error", path));
  if (values.empty()) {
    throw InputError(
        fmt::format("{}:{}: no data rows after the header", path, std::max(reader.line_no(), 1)));
  }

  const auto n = static_cast<Eigen::Index>(values.size() / static_cast<size_t>(n_cols));
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> table(
      values.data(), n, n_cols);
  d.t = table.col(0);
  d.commands = table.middleCols(1, n_cmd).transpose();
  d.values = table.rightCols(n_cols - 1 - n_cmd).transpose();
  return d;
}

}  // namespace rovbench
