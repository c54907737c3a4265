// The table `rovbench compare` prints: every controller on the same vehicle and task, with the
// metrics of control/metrics.h, as text, Markdown, CSV or JSON (docs/control.md).
#pragma once

#include <string>
#include <vector>

#include "rovbench/sim/metrics.h"

namespace rovbench {

struct ComparisonRun {
  std::string label;    ///< the controller's name in the table
  bool ok = true;       ///< false: the run failed and `failure` says why; metrics are empty
  std::string failure;  ///< the RunError message
  ClosedLoopMetrics metrics;
  double wall_time_s = 0.0;
  std::string diagnostics;  ///< the controller's own report (solver statistics); may be empty
};

struct Comparison {
  std::string vehicle;  ///< the vehicle's name and source
  std::string task;     ///< the reference, current and allocation in one line
  std::vector<ComparisonRun> runs;
};

enum class ComparisonFormat { Text, Markdown, Csv, Json };
/// "text", "markdown", "csv", "json"; InputError naming --format otherwise.
ComparisonFormat ParseComparisonFormat(const std::string& name);

/// Text and Markdown: one row per controller with the headline figures (position error norms,
/// settling, overshoot, final error, effort, saturation, attitude). CSV: one row per controller
/// with every metric, per degree of freedom too; "inf" for a time that never settled. JSON: the
/// same, nested, with null for a non-finite figure.
std::string FormatComparison(const Comparison& c, ComparisonFormat format);

}  // namespace rovbench
