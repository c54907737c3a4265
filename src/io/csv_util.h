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
#include "rovbench/io/atomic_file.h"

namespace rovbench::csvutil {

/// The longest line and the most columns a CSV reader accepts (docs/reliability.md): a result file
/// has some 30 columns of 25 bytes at most.
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 16;
inline constexpr std::size_t kMaxColumns = 1024;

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

/// Writes `buf` to `tmp` (the temporary of an atomic write of `path`). The file was named correctly
/// (WriteFileAtomically checked it), so a refusal is the system's: IoError "PATH: cannot write:
/// REASON" naming `path` (errors.h), exit status 1.
inline void WriteBytes(const std::string& tmp, const std::string& path, const fmt::memory_buffer& buf) {
  WriteTextToTemporary(tmp, path, std::string_view(buf.data(), buf.size()));
}

/// Reads a text file line by line, counting lines and dropping a Windows '\r', for messages that
/// name "path:line".
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  }
  /// The next line into line(); false at the end of the file. A line longer than kMaxLineBytes is an
  /// InputError naming it: no file the project writes comes near, and reading one whole would let a
  /// binary file given by mistake take the memory.
  bool Next() {
    in_.getline(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    const auto n = static_cast<std::size_t>(in_.gcount());
    if (in_.bad()) return false;
    if (in_.fail()) {
      if (in_.eof() && n == 0) return false;
      ++line_no_;
      throw Error(fmt::format("a line longer than {} bytes (is this a CSV file?)", kMaxLineBytes));
    }
    ++line_no_;
    // gcount counts the '\n' getline took but did not store; the last line may have none.
    line_.assign(buf_.data(), in_.eof() ? n : n - 1);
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
  std::vector<char> buf_ = std::vector<char>(kMaxLineBytes + 1);
  std::string line_;
  int line_no_ = 0;
};

}  // namespace rovbench::csvutil
