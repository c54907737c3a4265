// The outputs of a Monte Carlo study (`rovbench montecarlo --out DIR`, docs/montecarlo.md):
//   samples.csv   one row per sample and controller: sample, seed, controller, status, reason, the
//                 drawn parameters, the metrics (MonteCarloMetrics order)
//   summary.csv   one row per controller and metric: ok, failed, count, q05, q25, median, q75, q95
//   summary.md    the summary table (median [5 %, 95 %] per metric and controller)
//   boxplots.png  box plots per controller of six key metrics
// Numbers are written as the shortest text that reads back to the same double; a settling time that
// never came is "inf"; a missing value (failed outcome, no step) is an empty cell, never "nan".
#pragma once

#include <string>
#include <vector>

#include "rovbench/study/montecarlo.h"

namespace rovbench {

enum class SummaryFormat { Text, Markdown };

/// The summary table: one row per metric with its unit, one column per controller holding
/// "median [q05, q95]" over its ok samples ("never" for an infinite settling time, "-" for no
/// values), headed by the ok / failed counts. Text is aligned for a terminal.
std::string FormatSummary(const MonteCarloSummary& s, SummaryFormat format);

/// The contents of samples.csv and summary.csv (RFC 4180 quoting for reasons and labels).
std::string SamplesCsv(const MonteCarloResult& r);
std::string SummaryCsv(const MonteCarloSummary& s);

/// The metrics in boxplots.png: position_error_2norm, position_iae, position_error_final,
/// effort_abs, time_saturated_s, max_abs_pitch (always finite on an ok sample).
const std::vector<std::string>& BoxPlotMetrics();

/// Box plots (PLplot, PNG): one panel per metric of BoxPlotMetrics, one box per controller over its ok
/// samples. Box: 25 % to 75 % quantile; line: median; whiskers: 5 % and 95 % quantiles (the summary's,
/// type 7; not Tukey's 1.5 IQR); dots: the samples beyond the whiskers. Written atomically.
void PlotMonteCarloBoxes(const MonteCarloResult& r, const MonteCarloSummary& s, const std::string& png_path,
                         const std::string& title);

/// Writes the four files into `dir` (created if missing). Each file is written atomically, and so is
/// the set, nearly: every file is complete in its temporary before any is renamed into place, so a
/// failure while producing any of them leaves none of this run's (only a failing rename, after all
/// four were written, could leave some). `title` heads summary.md and the plot; `description` (Markdown,
/// may be empty) follows the title in summary.md: what was run, so that the file can be reproduced.
/// InputError when the directory or a file cannot be written.
void WriteMonteCarloReport(const MonteCarloResult& r, const std::string& dir, const std::string& title,
                           const std::string& description = "");

}  // namespace rovbench
