#include "rovbench/io/drag_table.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <system_error>
#include <vector>

#include "csv_util.h"
#include "rovbench/common/errors.h"

namespace rovbench {

DragTable ReadDragTable(const std::string& path) {
  // Not csvutil::LineReader: its messages and its handling of '\r' are the identification record's,
  // and this format has kept its own since it was first read.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read the drag table", path));
  DragTable t;
  std::vector<double> speed, force;
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    // A table is a few dozen short rows; a long line is a file given by mistake.
    if (line.size() > csvutil::kMaxLineBytes)
      throw InputError(
          fmt::format("{}:{}: a line longer than {} bytes", path, line_no, csvutil::kMaxLineBytes));
    const std::string_view text = csvutil::Trim(line);
    if (text.empty() || text[0] == '#') continue;
    const std::vector<std::string_view> c = csvutil::SplitCells(text);
    if (!header) {
      if (c.size() == 2 && c[0] == "speed_m_s" && c[1] == "force_N") {
        t.rotation = false;
      } else if (c.size() == 2 && c[0] == "speed_rad_s" && c[1] == "moment_N_m") {
        t.rotation = true;
      } else {
        throw InputError(
            fmt::format("{}:{}: expected the header speed_m_s,force_N or speed_rad_s,moment_N_m, "
                        "found '{}'",
                        path, line_no, text));
      }
      header = true;
      continue;
    }
    if (c.size() != 2) {
      throw InputError(fmt::format("{}:{}: {} cells, expected 2 (speed, force)", path, line_no, c.size()));
    }
    for (int j = 0; j < 2; ++j) {
      double v = 0.0;
      const std::string_view s = c[static_cast<std::size_t>(j)];
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
        throw InputError(
            fmt::format("{}:{}: column {}: '{}' is not a finite number", path, line_no, j + 1, s));
      }
      (j == 0 ? speed : force).push_back(v);
    }
  }
  if (!header) throw InputError(fmt::format("{}: empty, expected the header speed_m_s,force_N", path));
  if (speed.empty()) throw InputError(fmt::format("{}:{}: no rows after the header", path, line_no));
  t.speed = Eigen::Map<const VecX>(speed.data(), static_cast<Eigen::Index>(speed.size()));
  t.force = Eigen::Map<const VecX>(force.data(), static_cast<Eigen::Index>(force.size()));
  return t;
}

}  // namespace rovbench
