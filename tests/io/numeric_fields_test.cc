// Every number in every shipped YAML file, replaced in turn by a NaN and by a number beyond a double
// (issue 17 §2): the reader must refuse each with an InputError that names the file, the line and the
// key, never load it silently. The files' keys carry their units (mass_kg, duration_s), so the key in
// the message is also the unit.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "rovbench/io/scenario_yaml.h"
#include "rovbench/io/suite_yaml.h"
#include "rovbench/io/uncertainty_yaml.h"
#include "rovbench/io/vehicle_yaml.h"
#include "test_util.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;

struct NumericScalar {
  int line = 0;  // 0-based, as yaml-cpp's marks
  int column = 0;
  std::string text;
  std::string key;  // the innermost map key above it
};

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  std::strtod(s.c_str(), &end);
  return *end == '\0';
}

void Collect(const YAML::Node& n, const std::string& key, std::vector<NumericScalar>* out) {
  if (n.IsScalar()) {
    if (IsNumber(n.Scalar()) && n.Tag() != "!")
      out->push_back({n.Mark().line, n.Mark().column, n.Scalar(), key});
  } else if (n.IsSequence()) {
    for (const auto& item : n) Collect(item, key, out);
  } else if (n.IsMap()) {
    for (const auto& kv : n) Collect(kv.second, kv.first.Scalar(), out);
  }
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replaces the scalar at (line, column) in `text`, which must spell it there.
std::string Replace(const std::string& text, const NumericScalar& s, const std::string& with) {
  std::size_t at = 0;
  for (int l = 0; l < s.line; ++l) at = text.find('\n', at) + 1;
  at += static_cast<std::size_t>(s.column);
  EXPECT_EQ(text.compare(at, s.text.size(), s.text), 0)
      << "line " << s.line + 1 << " column " << s.column + 1;
  return text.substr(0, at) + with + text.substr(at + s.text.size());
}

// The shipped folders, linked into `dir` so that relative paths of the mutated copy resolve.
void LinkShippedFolders(const fs::path& dir) {
  for (const char* d : {"vehicles", "scenarios", "examples", "suites", "data"})
    fs::create_directory_symlink(fs::path(ROVBENCH_SOURCE_DIR) / d, dir / d);
}

// Mutates every number of every file (relative to the source tree) and loads each copy with `load`.
// Returns how many mutations were checked.
int CheckEveryNumber(const std::vector<std::string>& files,
                     const std::function<void(const std::string&)>& load) {
  test::TempDir tmp;
  LinkShippedFolders(tmp.path());
  int checked = 0;
  for (const std::string& rel : files) {
    const fs::path original = fs::path(ROVBENCH_SOURCE_DIR) / rel;
    const std::string text = ReadText(original);
    // The unmutated file loads: otherwise every refusal below would prove nothing.
    EXPECT_NO_THROW(load(original.string())) << rel;
    std::vector<NumericScalar> numbers;
    Collect(YAML::Load(text), "", &numbers);
    EXPECT_FALSE(numbers.empty()) << rel;
    // The copy goes into a folder of its own beside the linked ones, holding links to the original's
    // neighbours: its paths relative to itself ("../vehicles/x.yaml", "y.yaml") then resolve as the
    // original's do.
    const fs::path copy_dir = tmp.path() / ("mutated_" + original.parent_path().filename().string());
    if (!fs::exists(copy_dir)) {
      fs::create_directories(copy_dir);
      for (const auto& e : fs::directory_iterator(original.parent_path()))
        fs::create_symlink(e.path(), copy_dir / e.path().filename());
    }
    const fs::path copy = copy_dir / ("mutated_" + original.filename().string());
    for (const NumericScalar& s : numbers) {
      for (const char* bad : {"nan", "1e999"}) {
        std::ofstream(copy, std::ios::binary | std::ios::trunc) << Replace(text, s, bad);
        const std::string where = copy.string() + ":" + std::to_string(s.line + 1);
        const std::string message = test::ErrorOf([&] { load(copy.string()); });
        EXPECT_TRUE(test::Contains(message, where)) << rel << " key " << s.key << " = " << bad;
        EXPECT_TRUE(test::Contains(message, s.key)) << rel << " line " << s.line + 1 << " = " << bad;
        ++checked;
      }
    }
  }
  return checked;
}

std::vector<std::string> YamlFilesIn(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(fs::path(ROVBENCH_SOURCE_DIR) / dir))
    if (e.path().extension() == ".yaml") out.push_back(dir + "/" + e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(NumericFields, EveryNumberOfTheShippedVehiclesIsChecked) {
  const int n = CheckEveryNumber(YamlFilesIn("vehicles"), [](const std::string& p) { LoadVehicle(p); });
  EXPECT_GT(n, 100);
}

TEST(NumericFields, EveryNumberOfTheShippedOpenLoopScenariosIsChecked) {
  const int n =
      CheckEveryNumber(YamlFilesIn("examples/scenarios"), [](const std::string& p) { LoadScenario(p, 6); });
  EXPECT_GT(n, 10);
}

TEST(NumericFields, EveryNumberOfTheShippedClosedLoopScenariosIsChecked) {
  std::vector<std::string> files = YamlFilesIn("scenarios");
  for (const std::string& f : YamlFilesIn("examples/control")) files.push_back(f);
  const int n = CheckEveryNumber(files, [](const std::string& p) { LoadControlScenario(p, 6); });
  EXPECT_GT(n, 20);
}

TEST(NumericFields, EveryNumberOfTheShippedUncertaintyFileIsChecked) {
  const int n = CheckEveryNumber({"examples/montecarlo/uncertainty.yaml"},
                                 [](const std::string& p) { LoadUncertainty(p); });
  EXPECT_GT(n, 5);
}

TEST(NumericFields, EveryNumberOfTheShippedSuiteIsChecked) {
  const int n = CheckEveryNumber(YamlFilesIn("suites"), [](const std::string& p) { LoadSuite(p); });
  EXPECT_GT(n, 20);
}

}  // namespace
}  // namespace rovbench
