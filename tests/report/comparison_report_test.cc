// The comparison table in its four formats.
#include "rovbench/report/comparison_report.h"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

Comparison Sample() {
  Comparison c;
  c.vehicle = "rov (built-in)";
  c.task = "setpoint to x 2, y 2";
  ComparisonRun a;
  a.label = "pid-p";
  a.metrics.position_error_2norm = 4.0;
  a.metrics.dof[0].has_step = true;
  a.metrics.dof[0].settling_time_s = 36.5;
  a.metrics.dof[0].overshoot_pct = 15.0;
  a.metrics.dof[1].has_step = true;
  a.metrics.dof[1].settling_time_s = std::numeric_limits<double>::infinity();
  ComparisonRun b;
  b.label = "odd, \"name\"";
  b.ok = false;
  b.failure = "the state became non-finite at t = 3 s (x)";
  c.runs = {a, b};
  return c;
}

std::vector<std::string> Lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  for (std::string line; std::getline(is, line);) out.push_back(line);
  return out;
}

TEST(ComparisonReport, TextShowsEveryRunAndTheFailure) {
  const std::string t = FormatComparison(Sample(), ComparisonFormat::Text);
  EXPECT_NE(t.find("pid-p"), std::string::npos);
  EXPECT_NE(t.find("never"), std::string::npos) << t;  // y never settled
  EXPECT_NE(t.find("36.5"), std::string::npos) << t;
  EXPECT_NE(t.find("odd, \"name\" failed: the state became non-finite at t = 3 s (x)"), std::string::npos)
      << t;
}

TEST(ComparisonReport, MarkdownEscapesPipesInsideCells) {
  const std::vector<std::string> lines = Lines(FormatComparison(Sample(), ComparisonFormat::Markdown));
  // Header, separator and two rows have the same number of unescaped cell separators.
  auto cells = [](const std::string& line) {
    int n = 0;
    for (std::size_t i = 0; i < line.size(); ++i) n += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
    return n;
  };
  ASSERT_GE(lines.size(), 6u);
  const int header = cells(lines[2]);
  EXPECT_EQ(header, 15);  // controller + 13 columns, 15 separators
  for (int i = 3; i <= 5; ++i) EXPECT_EQ(cells(lines[static_cast<std::size_t>(i)]), header) << lines[i];
}

TEST(ComparisonReport, CsvHasOneRowPerRunAndQuotesLabels) {
  const std::vector<std::string> lines = Lines(FormatComparison(Sample(), ComparisonFormat::Csv));
  ASSERT_EQ(lines.size(), 3u);
  auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  EXPECT_EQ(count(lines[0]), 2 + 9 + 6 * 7 - 1);
  EXPECT_EQ(count(lines[1]), count(lines[0]));
  EXPECT_EQ(lines[2].rfind("\"odd, \"\"name\"\"\",failed,", 0), 0u) << lines[2];
  EXPECT_NE(lines[1].find(",inf,"), std::string::npos) << lines[1];  // y_settling_time_s
}

TEST(ComparisonReport, JsonIsValidWithNullForNonFinite) {
  const auto j = nlohmann::json::parse(FormatComparison(Sample(), ComparisonFormat::Json));
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["controller"], "pid-p");
  EXPECT_EQ(j["runs"][0]["dof"]["x"]["settling_time_s"], 36.5);
  EXPECT_TRUE(j["runs"][0]["dof"]["y"]["settling_time_s"].is_null());
  EXPECT_FALSE(j["runs"][0]["dof"]["z"].contains("settling_time_s"));  // no step in z
  EXPECT_FALSE(j["runs"][1]["ok"].get<bool>());
  EXPECT_EQ(j["vehicle"], "rov (built-in)");
}

TEST(ComparisonReport, FormatNamesAreChecked) {
  EXPECT_EQ(ParseComparisonFormat("json"), ComparisonFormat::Json);
  try {
    ParseComparisonFormat("xml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--format: unknown format 'xml'"), std::string::npos);
  }
}

}  // namespace
}  // namespace rovbench
