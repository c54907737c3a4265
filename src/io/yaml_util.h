// Strict YAML reading with messages that name the file, the line and the key.
// Private to src/io.
#pragma once

#include <yaml-cpp/yaml.h>
#include <initializer_list>
#include <string>
#include <vector>

#include "rovbench/model/types.h"

namespace rovbench::yamlio {

/// A YAML node with the path of keys that led to it, for error messages.
struct Ctx {
  std::string source;  ///< file name (or "<string>")
  std::string key;     ///< dotted key path, e.g. "thrusters.command_min_V"
  YAML::Node node;

  Ctx Child(const std::string& k) const;  ///< required child of a map (error if missing)
  bool Has(const std::string& k) const;
  Ctx Item(std::size_t i) const;  ///< element of a sequence
  [[noreturn]] void Fail(const std::string& why) const;

  void RequireMap() const;
  void RequireSequence() const;
  /// Every key of this map must be in `allowed`.
  void OnlyKeys(std::initializer_list<const char*> allowed) const;
  /// The name of `key`, a key of this map; InputError naming this map when it is a list or a map
  /// (YAML allows any node as a key; yaml-cpp's as<std::string> would throw its own exception).
  std::string KeyName(const YAML::Node& key) const;

  double Number() const;  ///< a finite scalar number
  std::string String() const;
  /// A string that must be one of `choices`; returns its index.
  int OneOf(std::initializer_list<const char*> choices) const;
  std::vector<double> Numbers() const;        ///< a flat sequence of numbers
  VecX Vector(int expected_size = -1) const;  ///< a flat sequence, optionally of a fixed size
  MatX Matrix(int rows, int cols) const;      ///< a sequence of rows; -1 leaves a size free
  /// A 6x6 matrix given either as 6 numbers (the diagonal) or as 6 rows of 6.
  Mat6 Mat6OrDiagonal() const;
};

/// Parses YAML text; a syntax error throws InputError "source:line:col: message".
Ctx Parse(const std::string& text, const std::string& source);
/// Reads and parses a file; an unreadable file throws InputError naming it.
Ctx ParseFile(const std::string& path);

/// Shortest text that reads back to the same double.
std::string Num(double x);
std::string Seq(const VecX& v);
/// A 6x6 as its diagonal when the off-diagonal entries are exactly zero, else as rows.
std::string Mat6Text(const Mat6& m, const std::string& indent);
std::string RowsText(const MatX& m, const std::string& indent);

}  // namespace rovbench::yamlio
