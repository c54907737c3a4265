#include "cli_util.h"

#include <fmt/format.h>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "rovbench/common/errors.h"

namespace rovbench::cli {

namespace {

// The one comma splitter of the command line: items with surrounding blanks trimmed.
std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> items;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front()))) item.erase(0, 1);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.back()))) item.pop_back();
    items.push_back(item);
    if (comma == std::string::npos) return items;
    pos = comma + 1;
  }
}

bool ToNumber(const std::string& s, double* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0' && errno != ERANGE && std::isfinite(*v);
}

const char* kNames = "x, y, z, phi, theta, psi, u, v, w, p, q, r";

}  // namespace

std::vector<double> ParseNumbers(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  const std::vector<std::string> items = Split(text);
  for (std::size_t i = 0; i < items.size(); ++i) {
    double v = 0.0;
    if (!ToNumber(items[i], &v)) {
      throw InputError(
          fmt::format("{}: '{}' is not a finite number (entry {} of '{}')", flag, items[i], i + 1, text));
    }
    out.push_back(v);
  }
  return out;
}

VecX ParseVector(const std::string& text, const std::string& flag, int n, const std::string& what) {
  const std::vector<double> v = ParseNumbers(text, flag);
  if (static_cast<int>(v.size()) != n) {
    throw InputError(fmt::format("{}: {} values given, expected {} ({})", flag, v.size(), n, what));
  }
  return Eigen::Map<const VecX>(v.data(), n);
}

Vec12 ParseNamedStates(const std::string& text, const std::string& flag, std::set<std::string>* named) {
  Vec12 x = Vec12::Zero();
  if (text.empty()) return x;
  std::set<std::string> seen;
  for (const std::string& item : Split(text)) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError(fmt::format("{}: '{}' is not name=value (names: {})", flag, item, kNames));
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    int index = -1;
    for (int i = 0; i < 12; ++i) {
      if (name == kStateNames[i]) index = i;
    }
    if (index < 0) throw InputError(fmt::format("{}: unknown state '{}' (names: {})", flag, name, kNames));
    if (!seen.insert(name).second) throw InputError(fmt::format("{}: '{}' given twice", flag, name));
    double v = 0.0;
    if (!ToNumber(value, &v))
      throw InputError(fmt::format("{}: {}: '{}' is not a finite number", flag, name, value));
    x(index) = v;
  }
  if (named != nullptr) *named = seen;
  return x;
}

std::vector<std::string> SplitNames(const std::string& text, const std::string& flag) {
  std::vector<std::string> out = Split(text);
  for (const std::string& item : out) {
    if (item.empty()) throw InputError(fmt::format("{}: empty entry in '{}'", flag, text));
  }
  return out;
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) fmt::print(stderr, "rovbench: warning: {}\n", w);
}

}  // namespace rovbench::cli
