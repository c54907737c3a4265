#include "rovbench/io/results.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>
#include <matio.h>

#include "csv_util.h"
#include "mat_util.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/model/types.h"

namespace rovbench {

namespace {

using csvutil::SplitCells;
using csvutil::Trim;
using csvutil::WriteBytes;

constexpr int kNumStates = 12;

std::string ColumnName(int column) {
  if (column == 0) return "t";
  if (column <= kNumStates) return kStateNames[column - 1];
  return fmt::format("u{}", column - kNumStates);
}

// Checked before any byte is written: a NaN in a result file would be read back as a valid
// sample by most tools, so it has to stop the write instead.
void CheckWritable(const SimulationResult& r, const std::string& path) {
  const Eigen::Index n_samples = r.t.size();
  if (r.states.rows() != kNumStates || r.states.cols() != n_samples || r.commands.cols() != n_samples) {
    throw RunError(fmt::format("{}: inconsistent result: {} times, {}x{} states, {}x{} commands", path,
                               n_samples, r.states.rows(), r.states.cols(), r.commands.rows(),
                               r.commands.cols()));
  }
  const int n_cmd = static_cast<int>(r.commands.rows());
  for (Eigen::Index k = 0; k < n_samples; ++k) {
    const std::string at =
        std::isfinite(r.t(k)) ? fmt::format("t = {} s (sample {})", r.t(k), k) : fmt::format("sample {}", k);
    if (!std::isfinite(r.t(k))) throw RunError(fmt::format("{}: non-finite time {} at {}", path, r.t(k), at));
    for (int i = 0; i < kNumStates; ++i) {
      if (!std::isfinite(r.states(i, k))) {
        throw RunError(
            fmt::format("{}: non-finite value {} of {} at {}", path, r.states(i, k), ColumnName(1 + i), at));
      }
    }
    for (int j = 0; j < n_cmd; ++j) {
      if (!std::isfinite(r.commands(j, k))) {
        throw RunError(fmt::format("{}: non-finite value {} of {} at {}", path, r.commands(j, k),
                                   ColumnName(1 + kNumStates + j), at));
      }
    }
  }
}

// u<digits> with the digits forming the 1-based command index; anything else is -1.
int CommandIndex(std::string_view name) {
  if (name.size() < 2 || name.front() != 'u') return -1;
  int index = 0;
  const auto [end, ec] = std::from_chars(name.data() + 1, name.data() + name.size(), index);
  if (ec != std::errc() || end != name.data() + name.size() || name[1] == '0') return -1;
  return index;
}

// Matlab's arrays are column-major like Eigen's default, so an Eigen matrix in Matlab's
// orientation can be handed to matio as is.
void WriteMatVariable(mat_t* mat, const char* name, MatX& data, const std::string& path) {
  size_t dims[2] = {static_cast<size_t>(data.rows()), static_cast<size_t>(data.cols())};
  matvar_t* var = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), MAT_F_DONT_COPY_DATA);
  if (var == nullptr) throw IoError(fmt::format("{}: cannot write: matio cannot create '{}'", path, name));
  const int status = Mat_VarWrite(mat, var, MAT_COMPRESSION_ZLIB);
  Mat_VarFree(var);
  if (status != 0) throw IoError(fmt::format("{}: cannot write: matio failed to write '{}'", path, name));
}

// One real double matrix from a MAT file, as matio reads it (column-major, like Eigen's MatX).
MatX ReadMatVariable(mat_t* mat, const char* name, const std::string& path) {
  matvar_t* var = matutil::ReadVariable(mat, name, path);
  if (var == nullptr) throw InputError(fmt::format("{}: no variable '{}'", path, name));
  const bool ok = var->class_type == MAT_C_DOUBLE && var->isComplex == 0 && var->rank == 2 &&
                  var->data != nullptr && var->nbytes / sizeof(double) >= var->dims[0] * var->dims[1];
  MatX m;
  if (ok) {
    m = Eigen::Map<const MatX>(static_cast<const double*>(var->data), static_cast<Eigen::Index>(var->dims[0]),
                               static_cast<Eigen::Index>(var->dims[1]));
  }
  Mat_VarFree(var);
  if (!ok) throw InputError(fmt::format("{}: variable '{}' must be a real double matrix", path, name));
  if (!m.allFinite()) throw InputError(fmt::format("{}: variable '{}' holds a non-finite value", path, name));
  return m;
}

}  // namespace

void WriteResultCsv(const SimulationResult& r, const std::string& path,
                    const std::vector<std::string>& given_names, const MatX& given) {
  CheckWritable(r, path);
  // The plant's extension states (thruster states) come first among the extra columns.
  std::vector<std::string> extra_names = r.extension_names;
  extra_names.insert(extra_names.end(), given_names.begin(), given_names.end());
  MatX extra_block;
  if (r.extension.rows() > 0 && given.rows() > 0) {
    extra_block.resize(r.extension.rows() + given.rows(), r.t.size());
    extra_block << r.extension, given;
  }
  const MatX& extra = r.extension.rows() == 0 ? given : given.rows() == 0 ? r.extension : extra_block;
  if (r.extension.rows() != static_cast<Eigen::Index>(r.extension_names.size()))
    throw RunError(fmt::format("{}: {} extension state names for {} states", path, r.extension_names.size(),
                               r.extension.rows()));
  if (extra.rows() != static_cast<Eigen::Index>(extra_names.size()) ||
      (!extra_names.empty() && extra.cols() != r.t.size())) {
    throw RunError(fmt::format("{}: {} extra column names for a {}x{} block", path, extra_names.size(),
                               extra.rows(), extra.cols()));
  }
  if (!extra.allFinite()) throw RunError(fmt::format("{}: an extra column holds a non-finite value", path));
  const int n_cmd = static_cast<int>(r.commands.rows());
  const int n_cols = 1 + kNumStates + n_cmd;

  fmt::memory_buffer buf;
  for (int c = 0; c < n_cols; ++c) {
    if (c > 0) buf.push_back(',');
    fmt::format_to(std::back_inserter(buf), "{}", ColumnName(c));
  }
  for (const std::string& name : extra_names) fmt::format_to(std::back_inserter(buf), ",{}", name);
  buf.push_back('\n');
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    fmt::format_to(std::back_inserter(buf), "{:.17g}", r.t(k));
    for (int i = 0; i < kNumStates; ++i) fmt::format_to(std::back_inserter(buf), ",{:.17g}", r.states(i, k));
    for (int j = 0; j < n_cmd; ++j) fmt::format_to(std::back_inserter(buf), ",{:.17g}", r.commands(j, k));
    for (Eigen::Index e = 0; e < extra.rows(); ++e)
      fmt::format_to(std::back_inserter(buf), ",{:.17g}", extra(e, k));
    buf.push_back('\n');
  }

  WriteFileAtomically(path, [&](const std::string& tmp) { WriteBytes(tmp, path, buf); });
}

void WriteResultMat(const SimulationResult& r, const std::string& path) {
  CheckWritable(r, path);
  MatX t = r.t;
  MatX eout = r.states.topRows(6).transpose();
  MatX bout = r.states.bottomRows(6).transpose();
  MatX u = r.commands.transpose();

  WriteFileAtomically(path, [&](const std::string& tmp) {
    mat_t* mat = Mat_CreateVer(tmp.c_str(), nullptr, MAT_FT_MAT5);
    if (mat == nullptr) throw IoError(fmt::format("{}: cannot write: matio cannot create the file", path));
    try {
      WriteMatVariable(mat, "t", t, path);
      WriteMatVariable(mat, "eout", eout, path);
      WriteMatVariable(mat, "bout", bout, path);
      WriteMatVariable(mat, "u", u, path);
    } catch (...) {
      Mat_Close(mat);
      throw;
    }
    if (Mat_Close(mat) != 0) throw IoError(fmt::format("{}: cannot write: matio failed to close", path));
  });
}

void WriteResult(const SimulationResult& r, const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".csv") {
    WriteResultCsv(r, path);
  } else if (ext == ".mat") {
    WriteResultMat(r, path);
  } else {
    throw InputError(fmt::format("{}: unknown result format '{}' (expected a .csv or .mat file)", path,
                                 ext.empty() ? std::string("no extension") : ext));
  }
}

SimulationResult ReadResultCsv(const std::string& path) { return ReadResultCsv(path, nullptr); }

SimulationResult ReadResultMat(const std::string& path) {
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (mat == nullptr) throw InputError(fmt::format("{}: cannot open as a MAT file", path));
  MatX t, eout, bout, u;
  try {
    t = ReadMatVariable(mat, "t", path);
    eout = ReadMatVariable(mat, "eout", path);
    bout = ReadMatVariable(mat, "bout", path);
    u = ReadMatVariable(mat, "u", path);
  } catch (...) {
    Mat_Close(mat);
    throw;
  }
  Mat_Close(mat);
  if (t.cols() != 1 && t.rows() == 1) t.transposeInPlace();
  const Eigen::Index n = t.rows();
  if (t.cols() != 1 || n == 0) throw InputError(fmt::format("{}: 't' must be an N x 1 vector", path));
  if (eout.rows() != n || eout.cols() != 6)
    throw InputError(fmt::format("{}: 'eout' is {}x{}, expected {}x6", path, eout.rows(), eout.cols(), n));
  if (bout.rows() != n || bout.cols() != 6)
    throw InputError(fmt::format("{}: 'bout' is {}x{}, expected {}x6", path, bout.rows(), bout.cols(), n));
  if (u.rows() != n) throw InputError(fmt::format("{}: 'u' has {} rows, expected {}", path, u.rows(), n));
  for (Eigen::Index k = 1; k < n; ++k) {
    if (!(t(k) > t(k - 1))) {
      throw InputError(
          fmt::format("{}: 't' does not increase at row {} ({} after {})", path, k + 1, t(k), t(k - 1)));
    }
  }
  SimulationResult r;
  r.t = t.col(0);
  r.states.resize(12, n);
  r.states.topRows(6) = eout.transpose();
  r.states.bottomRows(6) = bout.transpose();
  r.commands = u.transpose();
  return r;
}

SimulationResult ReadResultCsv(const std::string& path, ResultColumns* extra) {
  csvutil::LineReader reader(path);
  const std::string& line = reader.line();
  auto next_line = [&] { return reader.Next(); };
  auto error = [&](const std::string& what) { return reader.Error(what); };

  if (!next_line()) {
    reader.set_line_no(1);
    throw error("empty file, expected a header line");
  }
  const std::vector<std::string_view> header = SplitCells(line);
  if (header.size() > csvutil::kMaxColumns)
    throw error(fmt::format("{} columns; a result file has at most {}", header.size(), csvutil::kMaxColumns));
  const int n_header = static_cast<int>(header.size());
  for (int c = 0; c <= kNumStates; ++c) {
    if (c >= n_header || header[c] != ColumnName(c)) {
      throw error(fmt::format("column {} of the header must be '{}', found '{}'", c + 1, ColumnName(c),
                              c < n_header ? std::string(header[c]) : std::string("nothing")));
    }
  }
  int n_cmd = 0;
  for (int c = kNumStates + 1; c < n_header; ++c) {
    const int index = CommandIndex(header[c]);
    if (index < 0) break;
    if (index != n_cmd + 1) {
      throw error(
          fmt::format("column {} of the header must be 'u{}', found '{}'", c + 1, n_cmd + 1, header[c]));
    }
    ++n_cmd;
  }
  // Further columns are read (and checked) only when the caller wants them.
  const int n_used = extra != nullptr ? n_header : 1 + kNumStates + n_cmd;
  // `header` views the reader's line buffer, which the data rows overwrite: keep copies.
  const std::vector<std::string> names(header.begin(), header.end());
  const auto column_name = [&](int c) { return names[static_cast<std::size_t>(c)]; };

  std::vector<double> values;  // row-major, n_used per sample
  double prev_t = 0.0;
  while (next_line()) {
    if (Trim(line).empty()) continue;
    const std::vector<std::string_view> cells = SplitCells(line);
    if (static_cast<int>(cells.size()) != n_header) {
      throw error(fmt::format("{} columns, the header has {}", cells.size(), n_header));
    }
    for (int c = 0; c < n_used; ++c) {
      const std::string_view cell = cells[c];
      double v = 0.0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size()) {
        throw error(fmt::format("column {} ({}): '{}' is not a number", c + 1, column_name(c), cell));
      }
      if (!std::isfinite(v)) {
        throw error(fmt::format("column {} ({}): non-finite value", c + 1, column_name(c)));
      }
      values.push_back(v);
    }
    const double t = values[values.size() - n_used];
    const bool first = values.size() == static_cast<size_t>(n_used);
    if (!first && !(t > prev_t)) {
      throw error(fmt::format("time {} does not increase (previous sample at {})", t, prev_t));
    }
    prev_t = t;
  }
  if (reader.bad()) throw InputError(fmt::format("{}: read error", path));

  if (values.empty()) throw InputError(fmt::format("{}: no data rows after the header", path));
  const Eigen::Index n_samples = static_cast<Eigen::Index>(values.size() / n_used);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> table(
      values.data(), n_samples, n_used);
  SimulationResult r;
  r.t = table.col(0);
  r.states = table.middleCols(1, kNumStates).transpose();
  r.commands = table.middleCols(1 + kNumStates, n_cmd).transpose();
  if (extra != nullptr) {
    const int first = 1 + kNumStates + n_cmd;
    extra->names.assign(names.begin() + first, names.end());
    extra->values = table.rightCols(n_header - first).transpose();
  }
  return r;
}

void WriteClosedLoopCsv(const ClosedLoopResult& r, const std::string& path) {
  SimulationResult log;
  log.t = r.t;
  log.states = r.states;
  log.commands = r.commands;
  // The book's plant writes what it always did; thruster models and faults add each thruster's
  // thrust and the plant's extension states.
  std::vector<std::string> names = {"x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d"};
  MatX extra = r.reference;
  log.extension = r.extension;
  log.extension_names = r.extension_names;
  if (r.thrust.rows() > 0) {
    for (Eigen::Index i = 0; i < r.thrust.rows(); ++i) names.push_back(fmt::format("F{}_N", i + 1));
    extra.resize(6 + r.thrust.rows(), r.samples());
    extra << r.reference, r.thrust;
  }
  WriteResultCsv(log, path, names, extra);
}

}  // namespace rovbench
