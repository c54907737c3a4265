// Small pieces shared by the CSV readers and writers (results.cc, identification_data.cc). Private to
// src/io.
#pragma once

#include <fmt/format.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "rovbench/common/errors.h"

namespace rovbench::csvutil {

inline std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

/// The comma-separated cells of a line, trimmed (views into `line`).
inline std::vector<std::string_view> SplitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  for (;;) {
    const size_t comma = line.find(',');
    cells.push_back(Trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  return cells;
}

/// Writes `buf` to `tmp` (the temporary of an atomic write of `path`); InputError naming `path`.
inline void WriteBytes(const std::string& tmp, const std::string& path, const fmt::memory_buffer& buf) {
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw InputError(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  int err = 0;
  if (std::fwrite(buf.data(), 1, buf.size(), f) != buf.size()) err = errno;
  // fclose flushes, so it can be the first to report a full disk.
  if (std::fclose(f) != 0 && err == 0) err = errno;
  if (err != 0) throw InputError(fmt::format("{}: cannot write: {}", path, std::strerror(err)));
}

/// Reads a text file line by line, counting lines and dropping a Windows '\r', for messages that
/// name "path:line".
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  }
  /// The next line into line(); false at the end of the file.
  bool Next() {
    if (!std::getline(in_, line_)) return false;
    ++line_no_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();  // files edited on Windows
    return true;
  }
  const std::string& line() const { return line_; }
  int line_no() const { return line_no_; }
  void set_line_no(int n) { line_no_ = n; }
  bool bad() const { return in_.bad(); }
  /// "path:line: what".
  InputError Error(const std::string& what) const {
    return InputError(fmt::format("{}:{}: {}", path_, line_no_, what));
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  int line_no_ = 0;
};

}  // namespace rovbench::csvutil
