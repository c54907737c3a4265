// report.html of a suite run, on a Suite and SuiteResult built by hand: a 300 s run at 100 Hz with a
// baseline, and a scenario whose run failed before logging anything.
#include "rovbench/report/suite_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rovbench {
namespace {

constexpr int kSamples = 30001;  // 300 s at 0.01 s
constexpr int kSpike = 12345;    // a one-sample spike of the run's x, which downsampling must keep
const char* const kReason = "controller <b>&\"x\" died at t = 3 s";

// A run towards x = y = 2 m with time constant `tau` [s], a slow heave and yaw, six commands.
ClosedLoopResult SyntheticRun(double tau, int samples = kSamples) {
  ClosedLoopResult r;
  r.t.resize(samples);
  r.states = MatX::Zero(12, samples);
  r.commands = MatX::Zero(6, samples);
  r.reference = MatX::Zero(6, samples);
  for (int k = 0; k < samples; ++k) {
    const double t = 0.01 * k;
    r.t(k) = t;
    r.states(0, k) = 2.0 * (1.0 - std::exp(-t / tau));
    r.states(1, k) = 2.0 * (1.0 - std::exp(-t / (1.5 * tau)));
    r.states(2, k) = 0.1 * std::sin(0.05 * t);
    r.states(5, k) = 0.2 * std::sin(0.02 * t);
    for (int j = 0; j < 6; ++j) r.commands(j, k) = 5.0 * std::sin(0.1 * t + j) * std::exp(-t / 100.0);
    r.reference(0, k) = 2.0;
    r.reference(1, k) = 2.0;
  }
  return r;
}

SuiteMetricValues Metrics(double value) {
  SuiteMetricValues m;
  m.fill(value);
  return m;
}

// Two scenarios: book_task (succeeded, logged with a baseline) and lost_thruster (failed, no log).
std::pair<Suite, SuiteResult> Sample() {
  Suite suite;
  suite.name = "core";
  suite.version = 3;
  suite.content_hash = "sha256:0123abcd";
  suite.vehicle.command_min_V = VecX::Constant(6, -10.0);
  suite.vehicle.command_max_V = VecX::Constant(6, 10.0);
  SuiteScenario a;
  a.name = "book_task";
  a.description = "the book's set-point x = y = 2 m";
  a.weight = 2.0;
  a.criteria = {{static_cast<int>(SuiteMetric::PositionFinal), 0.05}};
  a.reference = {{static_cast<int>(SuiteMetric::PositionIae), 40.0}};
  SuiteScenario b;
  b.name = "lost_thruster";
  b.description = "T5 lost at 20 s & <recovered>";
  suite.scenarios = {a, b};

  SuiteResult result;
  Scorecard& card = result.scorecard;
  card.suite = suite.name;
  card.suite_version = suite.version;
  card.suite_hash = suite.content_hash;
  card.rovbench_version = "0.1.0";
  card.controller.label = "my<ctl>";
  card.controller.kind = "plugin";
  card.controller.type = "lqr";
  card.controller.origin = "/tmp/libctl.so";
  card.score = 58.26;
  ScenarioScore sa;
  sa.name = a.name;
  sa.weight = a.weight;
  sa.success = true;
  sa.score = 87.349;
  sa.metrics = Metrics(0.125);
  sa.metrics[static_cast<std::size_t>(SuiteMetric::PositionSettling)] =
      std::numeric_limits<double>::infinity();
  ScenarioScore sb;
  sb.name = b.name;
  sb.success = false;
  sb.score = 0.0;
  sb.failure = kReason;
  sb.metrics = Metrics(std::nan(""));
  card.scenarios = {sa, sb};

  SuiteRunLog la;
  la.scenario = a.name;
  la.run = SyntheticRun(20.0);
  la.run.states(0, kSpike) += 8.0;
  la.baseline = SyntheticRun(30.0);
  la.task = "set-point x 2, y 2";
  SuiteRunLog lb;
  lb.scenario = b.name;
  result.logs = {la, lb};
  return {suite, result};
}

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

// The text from `open` up to and including the first `close` after it; "" when absent.
std::string Between(const std::string& s, const std::string& open, const std::string& close) {
  const std::size_t a = s.find(open);
  if (a == std::string::npos) return "";
  const std::size_t b = s.find(close, a);
  return b == std::string::npos ? "" : s.substr(a, b + close.size() - a);
}

struct Polyline {
  std::string series;
  std::vector<std::pair<double, double>> points;
};

std::vector<Polyline> Polylines(const std::string& svg) {
  std::vector<Polyline> out;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) {
    const std::string tag = svg.substr(at, svg.find("/>", at) - at);
    Polyline p;
    const std::size_t series = tag.find("data-series=\"");
    if (series != std::string::npos) {
      p.series = tag.substr(series + 13);
      p.series = p.series.substr(0, p.series.find('"'));
    }
    std::string pts = tag.substr(tag.find("points=\"") + 8);
    pts = pts.substr(0, pts.find('"'));
    const char* c = pts.c_str();
    char* end = nullptr;
    while (*c != '\0') {
      const double x = std::strtod(c, &end);
      if (end == c || *end != ',') break;
      const double y = std::strtod(end + 1, &end);
      p.points.emplace_back(x, y);
      c = end;
      while (*c == ' ') ++c;
    }
    out.push_back(p);
  }
  return out;
}

std::string PlotOf(const std::string& section, const std::string& kind) {
  return Between(section, "<svg class=\"plot\" data-plot=\"" + kind + "\"", "</svg>");
}

TEST(SuiteReport, ScorecardHasARowPerScenarioWithItsFigures) {
  const auto [suite, result] = Sample();
  const std::string html = SuiteReportHtml(suite, result);
  std::string table = Between(html, "<table id=\"scorecard\">", "</table>");
  ASSERT_FALSE(table.empty());
  for (std::size_t at; (at = table.find("<wbr>")) != std::string::npos;) table.erase(at, 5);  // header breaks
  EXPECT_EQ(Count(table, "<tr data-scenario="), 2u);
  const std::string row_a = Between(table, "<tr data-scenario=\"book_task\"", "</tr>");
  const std::string row_b = Between(table, "<tr data-scenario=\"lost_thruster\"", "</tr>");
  EXPECT_LT(table.find("book_task"), table.find("lost_thruster"));  // the scorecard's order
  EXPECT_NE(row_a.find("the book&#39;s set-point x = y = 2 m"), std::string::npos) << row_a;
  EXPECT_NE(row_a.find(">87.3<"), std::string::npos) << row_a;  // one decimal
  EXPECT_NE(row_a.find("\u2713"), std::string::npos);
  EXPECT_NE(row_a.find(">0.125<"), std::string::npos);
  EXPECT_NE(row_b.find("\u2717"), std::string::npos);
  EXPECT_NE(row_b.find(">\u2014<"), std::string::npos) << row_b;  // NaN metrics of the failed run
  EXPECT_EQ(row_b.find("0.125"), std::string::npos);
  for (const char* m : {"position_iae [m s]", "position_rms [m]", "heading_rms [rad]", "effort [V s]",
                        "time_saturated [s]", "max_roll [rad]", "max_pitch [rad]"}) {
    EXPECT_NE(table.find(m), std::string::npos) << m;
  }
  // The header: suite, version, hash, controller, score, version of rovbench.
  const std::string head = html.substr(0, html.find("<table id=\"scorecard\">"));
  for (const char* s :
       {"core", "v3", "sha256:0123abcd", "my&lt;ctl&gt;", "plugin", "/tmp/libctl.so", "58.3", "0.1.0"}) {
    EXPECT_NE(head.find(s), std::string::npos) << s;
  }
  // The metric details: a settling time of +inf never came.
  const std::string section =
      Between(html, "<section class=\"scenario\" id=\"scenario-book_task\"", "</section>");
  EXPECT_NE(Between(section, "position_settling [s]", "</tr>").find(">never<"), std::string::npos);
  EXPECT_NE(Between(section, "position_final [m]", "</tr>").find("\u2264 0.05"), std::string::npos);
}

TEST(SuiteReport, LoggedScenarioHasFivePlotsAndFailedOneSaysWhy) {
  const auto [suite, result] = Sample();
  const std::string html = SuiteReportHtml(suite, result);
  const std::string ok = Between(html, "<section class=\"scenario\" id=\"scenario-book_task\"", "</section>");
  const std::string failed =
      Between(html, "<section class=\"scenario\" id=\"scenario-lost_thruster\"", "</section>");
  ASSERT_FALSE(ok.empty());
  ASSERT_FALSE(failed.empty());
  EXPECT_EQ(Count(ok, "<svg class=\"plot\""), 5u);
  for (const char* kind : {"trajectory", "depth", "error", "heading", "commands"}) {
    const std::string svg = PlotOf(ok, kind);
    ASSERT_FALSE(svg.empty()) << kind;
    EXPECT_NE(svg.find("<title>"), std::string::npos) << kind;
    EXPECT_NE(svg.find("class=\"legend\""), std::string::npos) << kind;
    EXPECT_GE(Count(svg, "text-anchor=\"middle\">"), 3u) << kind;  // x tick labels and the axis label
  }
  // Run, reference and baseline on the state plots; run and baseline on the error; six thrusters.
  for (const char* kind : {"trajectory", "depth", "heading"}) {
    const std::vector<Polyline> lines = Polylines(PlotOf(ok, kind));
    ASSERT_EQ(lines.size(), 3u) << kind;
    EXPECT_EQ(lines[0].series, "reference");
    EXPECT_EQ(lines[1].series, "baseline");
    EXPECT_EQ(lines[2].series, "run");
  }
  EXPECT_EQ(Polylines(PlotOf(ok, "error")).size(), 2u);
  const std::vector<Polyline> commands = Polylines(PlotOf(ok, "commands"));
  ASSERT_EQ(commands.size(), 6u);
  EXPECT_EQ(commands[4].series, "T5");

  EXPECT_EQ(Count(failed, "<svg"), 0u);
  EXPECT_NE(failed.find("no data (the run failed: controller &lt;b&gt;&amp;&quot;x&quot; died at t = 3 s)"),
            std::string::npos)
      << failed;
}

TEST(SuiteReport, EscapesTextAndLoadsNothing) {
  const auto [suite, result] = Sample();
  const std::string html = SuiteReportHtml(suite, result);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_EQ(html.find("my<ctl>"), std::string::npos);
  EXPECT_EQ(html.find("<recovered>"), std::string::npos);
  EXPECT_NE(html.find("T5 lost at 20 s &amp; &lt;recovered&gt;"), std::string::npos);
  EXPECT_EQ(Count(html, "&lt;b&gt;&amp;&quot;x&quot;"), 3u);  // scorecard, section, "no data"
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);  // and the browser enforces it
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.substr(html.size() - 8), "</html>\n");
}

TEST(SuiteReport, LongLabelsAreCutInTheLegendsOnly) {
  auto [suite, result] = Sample();
  // 62 characters, the eighth of two bytes.
  const std::string label = "python:\u00c9tienne/controllers/very_long_module_name.py:Controller";
  result.scorecard.controller.label = label;
  const std::string html = SuiteReportHtml(suite, result);
  EXPECT_NE(html.substr(0, html.find("<table")).find(label), std::string::npos);  // the header has it whole
  const std::string legend = Between(PlotOf(html, "depth"), "<g class=\"legend\">", "</g>");
  EXPECT_EQ(legend.find(label), std::string::npos);
  // 47 characters (48 bytes) and an ellipsis.
  EXPECT_NE(legend.find(">" + label.substr(0, 48) + "\u2026</text>"), std::string::npos) << legend;
}

TEST(SuiteReport, LongLogsAreReducedKeepingEndsAndExtremes) {
  const auto [suite, result] = Sample();
  const std::string html = SuiteReportHtml(suite, result);
  const std::vector<Polyline> all = Polylines(html);
  ASSERT_EQ(all.size(), 3u + 3u + 2u + 3u + 6u);
  for (const Polyline& p : all) {
    EXPECT_LE(p.points.size(), kSuiteReportMaxPolylinePoints) << p.series;
    EXPECT_GE(p.points.size(), 2u) << p.series;
  }
  // A time plot's run keeps most of the budget (two extremes per bucket, less those inside a
  // stretch on one pixel row), the first and the last sample, in time order: on a time axis that
  // ends at the first and last samples, its line spans the frame from edge to edge. The constant
  // reference needs only its two ends.
  const std::string depth_svg = PlotOf(html, "depth");
  const Polyline run = Polylines(depth_svg)[2];
  EXPECT_GT(run.points.size(), 1000u);
  EXPECT_EQ(Polylines(depth_svg)[0].series, "reference");
  EXPECT_EQ(Polylines(depth_svg)[0].points.size(), 2u);
  for (std::size_t i = 1; i < run.points.size(); ++i) ASSERT_LE(run.points[i - 1].first, run.points[i].first);
  const std::string frame = Between(depth_svg, "<rect class=\"frame\"", "/>");
  const double left = std::strtod(Between(frame, "x=\"", "\" ").substr(3).c_str(), nullptr);
  const double width = std::strtod(Between(frame, "width=\"", "\" ").substr(7).c_str(), nullptr);
  ASSERT_GT(width, 100.0) << frame;
  EXPECT_NEAR(run.points.front().first, left, 0.051) << frame;
  EXPECT_NEAR(run.points.back().first, left + width, 0.051) << frame;
  // The run's one-sample 8 m spike of the error stays: its line reaches far above the baseline's,
  // whose error never exceeds 2.9 m on the same axis (0 to about 10.5 m over some 230 px).
  const std::vector<Polyline> error = Polylines(PlotOf(html, "error"));
  auto top = [](const Polyline& p) {
    double y = 1e9;
    for (const auto& pt : p.points) y = std::min(y, pt.second);
    return y;
  };
  ASSERT_EQ(error[1].series, "run");
  EXPECT_GT(top(error[0]) - top(error[1]), 100.0);
  // So does the spike on the track, whose extremes per bucket are kept in both coordinates.
  const std::vector<Polyline> track = Polylines(PlotOf(html, "trajectory"));
  EXPECT_GT(top(track[1]) - top(track[2]), 100.0);
}

TEST(SuiteReport, ShortLogsAreDrawnWholeAndNonFiniteSamplesBreakTheLine) {
  auto [suite, result] = Sample();
  result.logs[0].run = SyntheticRun(20.0, 50);
  result.logs[0].baseline.reset();
  for (int k = 0; k < 50; ++k) result.logs[0].run.states(2, k) = 0.01 * k;  // no two on one pixel row
  result.logs[0].run.states(2, 20) = std::nan("");                          // a run that blew up mid-way
  const std::string html = SuiteReportHtml(suite, result);
  const std::vector<Polyline> depth = Polylines(PlotOf(html, "depth"));
  ASSERT_EQ(depth.size(), 3u);  // reference, and the run in two pieces around the NaN; no baseline
  EXPECT_EQ(depth[0].series, "reference");
  EXPECT_EQ(depth[0].points.size(), 2u);  // constant: its ends
  EXPECT_EQ(depth[1].points.size(), 20u);
  EXPECT_EQ(depth[2].points.size(), 29u);
  EXPECT_EQ(html.find("nan"), std::string::npos);
  EXPECT_EQ(Polylines(PlotOf(html, "error")).size(), 2u);       // the error needs z too
  EXPECT_EQ(Polylines(PlotOf(html, "trajectory")).size(), 2u);  // the NaN is in z, not on the track
}

TEST(SuiteReport, CommandLimitsAreDrawnWhereTheCommandsReachThem) {
  auto [suite, result] = Sample();
  EXPECT_EQ(Count(PlotOf(SuiteReportHtml(suite, result), "commands"), "class=\"rule\""), 0u);  // 5 V of 10
  result.logs[0].run.commands(2, 100) = 10.0;  // T3 saturates once at the upper limit
  const std::string commands = PlotOf(SuiteReportHtml(suite, result), "commands");
  EXPECT_EQ(Count(commands, "class=\"rule\""), 1u);
  EXPECT_NE(commands.find(">limits</text>"), std::string::npos);
}

TEST(SuiteReport, FamilyRowsShowSamplesAndMedians) {
  auto [suite, result] = Sample();
  ScenarioScore& f = result.scorecard.scenarios[1];
  f.samples = 20;
  f.succeeded = 18;
  f.success_rate = 0.9;
  f.metrics = Metrics(0.5);
  f.p95 = Metrics(0.75);
  const std::string html = SuiteReportHtml(suite, result);
  const std::string row = Between(html, "<tr data-scenario=\"lost_thruster\"", "</tr>");
  EXPECT_NE(row.find("20 samples, 18 succeeded (90.0 %); medians"), std::string::npos) << row;
  EXPECT_NE(row.find(">0.5<"), std::string::npos);
  const std::string section =
      Between(html, "<section class=\"scenario\" id=\"scenario-lost_thruster\"", "</section>");
  EXPECT_NE(section.find("<th>95th percentile</th>"), std::string::npos);
  EXPECT_NE(Between(section, "position_iae [m s]", "</tr>").find(">0.75<"), std::string::npos);
  // Without the family the single run has neither.
  EXPECT_EQ(Between(html, "<section class=\"scenario\" id=\"scenario-book_task\"", "</section>")
                .find("95th percentile"),
            std::string::npos);
}

TEST(SuiteReport, ScenariosWithoutALogSayWhy) {
  auto [suite, result] = Sample();
  result.logs.clear();  // keep_logs = false
  const std::string html = SuiteReportHtml(suite, result);
  EXPECT_EQ(Count(html, "<svg"), 0u);
  EXPECT_EQ(Count(html, "no data (no log was kept for this scenario)"), 2u);
  EXPECT_EQ(html, SuiteReportHtml(suite, result));  // deterministic
}

}  // namespace
}  // namespace rovbench
