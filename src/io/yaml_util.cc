#include "yaml_util.h"

#include <utility>
#include <vector>

#include <fmt/format.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

#include "rovbench/common/errors.h"

namespace rovbench::yamlio {

namespace {
std::string Where(const std::string& source, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return source;
  return fmt::format("{}:{}", source, m.line + 1);
}
// Limits checked before yaml-cpp sees the text (docs/reliability.md). yaml-cpp parses by recursive
// descent, so a document nested a few thousand levels deep overflows the stack; no file of the
// project nests deeper than 8 levels. A file of the project is kilobytes; the size limit keeps a
// mistaken path (a log, a binary) from being read whole.
constexpr std::size_t kMaxYamlBytes = std::size_t{16} << 20;
constexpr int kMaxYamlDepth = 64;
// Node visits of one document, aliases counted each time they are met: a chain of aliases
// ("billion laughs") would otherwise make the walk below exponential.
constexpr std::size_t kMaxYamlNodes = 1'000'000;

// A bound on the nesting depth: block levels by indentation (a stack of increasing indents, plus the
// "- " and "? " that open a level on the same line) and flow levels by brackets, counted outside
// comments. Quotes are not tracked, so brackets inside a quoted string count: only a string with more
// than 64 unbalanced brackets would be refused wrongly.
void CheckNesting(const std::string& text, const std::string& source) {
  std::vector<std::size_t> indents;
  int flow = 0;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    std::size_t i = line.find_first_not_of(' ');
    if (i == std::string_view::npos || line[i] == '#' || line[i] == '\r') continue;
    if (flow == 0) {
      while (!indents.empty() && indents.back() > i) indents.pop_back();
      if (indents.empty() || indents.back() < i) indents.push_back(i);
    }
    int dashes = 0;
    while (i + 1 < line.size() && (line[i] == '-' || line[i] == '?') && line[i + 1] == ' ') {
      ++dashes;
      i = line.find_first_not_of(' ', i + 1);
      if (i == std::string_view::npos) break;
    }
    int peak = flow;
    for (std::size_t k = i; k < line.size(); ++k) {
      const char c = line[k];
      if (c == '#' && (k == 0 || line[k - 1] == ' ' || line[k - 1] == '\t')) break;
      if (c == '[' || c == '{') peak = std::max(peak, ++flow);
      if ((c == ']' || c == '}') && flow > 0) --flow;
    }
    if (static_cast<int>(indents.size()) + dashes + peak > kMaxYamlDepth) {
      throw InputError(
          fmt::format("{}:{}: nested deeper than {} levels (a YAML file of rovbench nests a few)", source,
                      line_no, kMaxYamlDepth));
    }
  }
}

// yaml-cpp keeps both entries of a key given twice in a map and node[key] returns the first, so a
// repeated key would silently lose its second value: walk the document once and refuse it, naming
// both lines and the key path.
void RejectDuplicateKeys(const YAML::Node& n, const std::string& source, const std::string& path,
                         std::size_t* visits) {
  if (++*visits > kMaxYamlNodes) {
    throw InputError(fmt::format("{}: the document expands to more than {} nodes (through aliases?)", source,
                                 kMaxYamlNodes));
  }
  if (n.IsMap()) {
    std::vector<std::pair<std::string, YAML::Mark>> seen;
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
      const std::string child = path.empty() ? k : path + "." + k;
      if (kv.first.IsScalar()) {
        for (const auto& [name, mark] : seen) {
          if (name == k) {
            throw InputError(fmt::format("{}: {}: key given twice (first at line {})",
                                         Where(source, kv.first), child, mark.line + 1));
          }
        }
        seen.emplace_back(k, kv.first.Mark());
      }
      RejectDuplicateKeys(kv.second, source, child, visits);
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      RejectDuplicateKeys(n[i], source, fmt::format("{}[{}]", path, i), visits);
  }
}
}  // namespace

void Ctx::Fail(const std::string& why) const {
  throw InputError(fmt::format("{}: {}: {}", Where(source, node), key.empty() ? "(top level)" : key, why));
}

Ctx Ctx::Child(const std::string& k) const {
  RequireMap();
  const YAML::Node c = node[k];
  const std::string path = key.empty() ? k : key + "." + k;
  if (!c) throw InputError(fmt::format("{}: {}: missing key", Where(source, node), path));
  return Ctx{source, path, c};
}

bool Ctx::Has(const std::string& k) const { return node.IsMap() && node[k]; }

Ctx Ctx::Item(std::size_t i) const { return Ctx{source, fmt::format("{}[{}]", key, i), node[i]}; }

void Ctx::RequireMap() const {
  if (!node.IsMap()) Fail("expected a map of keys");
}

void Ctx::RequireSequence() const {
  if (!node.IsSequence()) Fail("expected a list [ ... ]");
}

std::string Ctx::KeyName(const YAML::Node& k) const {
  if (!k.IsScalar()) {
    throw InputError(fmt::format("{}: {}: a key must be a name, not a list or a map", Where(source, k),
                                 key.empty() ? "(top level)" : key));
  }
  return k.Scalar();
}

void Ctx::OnlyKeys(std::initializer_list<const char*> allowed) const {
  RequireMap();
  for (const auto& kv : node) {
    const std::string k = KeyName(kv.first);
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; })) {
      std::string list;
      for (const char* a : allowed) {
        if (!list.empty()) list += ", ";
        list += a;
      }
      throw InputError(fmt::format("{}: {}: unknown key (allowed: {})", Where(source, kv.first),
                                   key.empty() ? k : key + "." + k, list));
    }
  }
}

double Ctx::Number() const {
  if (!node.IsScalar()) Fail("expected a number");
  const std::string s = node.Scalar();
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0') Fail(fmt::format("'{}' is not a number", s));
  if (errno == ERANGE && std::abs(v) > 1.0) Fail(fmt::format("'{}' is out of range for a double", s));
  if (!std::isfinite(v)) Fail(fmt::format("'{}' is not a finite number", s));
  return v;
}

std::string Ctx::String() const {
  if (!node.IsScalar()) Fail("expected a string");
  return node.Scalar();
}

int Ctx::OneOf(std::initializer_list<const char*> choices) const {
  const std::string s = String();
  int i = 0;
  std::string list;
  for (const char* c : choices) {
    if (s == c) return i;
    if (!list.empty()) list += ", ";
    list += c;
    ++i;
  }
  Fail(fmt::format("'{}' is not one of {}", s, list));
}

std::vector<double> Ctx::Numbers() const {
  RequireSequence();
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) out.push_back(Item(i).Number());
  return out;
}

VecX Ctx::Vector(int expected_size) const {
  const std::vector<double> v = Numbers();
  if (expected_size >= 0 && static_cast<int>(v.size()) != expected_size) {
    Fail(fmt::format("expected {} numbers, got {}", expected_size, v.size()));
  }
  return Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size()));
}

MatX Ctx::Matrix(int rows, int cols) const {
  RequireSequence();
  const int r = static_cast<int>(node.size());
  if (rows >= 0 && r != rows) Fail(fmt::format("expected {} rows, got {}", rows, r));
  if (r == 0) Fail("expected at least one row");
  MatX m;
  for (int i = 0; i < r; ++i) {
    const Ctx row = Item(static_cast<std::size_t>(i));
    if (!row.node.IsSequence()) row.Fail("expected a row [ ... ] of numbers");
    const VecX v = row.Vector(cols >= 0 ? cols : (i == 0 ? -1 : static_cast<int>(m.cols())));
    if (i == 0) m.resize(r, v.size());
    m.row(i) = v.transpose();
  }
  return m;
}

Mat6 Ctx::Mat6OrDiagonal() const {
  RequireSequence();
  if (node.size() > 0 && node[0].IsSequence()) return Matrix(6, 6);
  const VecX d = Vector(6);
  return Mat6(d.asDiagonal());
}

Ctx Parse(const std::string& text, const std::string& source) {
  if (text.size() > kMaxYamlBytes) {
    throw InputError(fmt::format("{}: {} bytes; a YAML file is read up to {} MiB (is it the right file?)",
                                 source, text.size(), kMaxYamlBytes >> 20));
  }
  CheckNesting(text, source);
  try {
    YAML::Node root = YAML::Load(text);
    std::size_t visits = 0;
    RejectDuplicateKeys(root, source, "", &visits);
    return Ctx{source, "", root};
  } catch (const YAML::Exception& e) {
    throw InputError(
        fmt::format("{}:{}:{}: YAML syntax error: {}", source, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

Ctx ParseFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file: {}", path, std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  Ctx c = Parse(ss.str(), path);
  if (!c.node.IsMap())
    throw InputError(fmt::format("{}: expected a YAML map of keys at the top level", path));
  return c;
}

std::string Num(double x) { return fmt::format("{}", x); }

// fmt rather than std::string operator+: GCC 12 warns falsely (-Wrestrict) on short literals + string.
std::string Seq(const VecX& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", Num(v(i)));
  return s + "]";
}

std::string RowsText(const MatX& m, const std::string& indent) {
  std::string s;
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += fmt::format("\n{}- {}", indent, Seq(m.row(i).transpose()));
  return s;
}

std::string Mat6Text(const Mat6& m, const std::string& indent) {
  const Mat6 off = m - Mat6(m.diagonal().asDiagonal());
  if (off.isZero(0.0)) return fmt::format(" {}", Seq(m.diagonal()));
  return RowsText(m, indent);
}

}  // namespace rovbench::yamlio
