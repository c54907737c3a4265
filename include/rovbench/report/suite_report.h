// report.html of a benchmark suite run (`rovbench suite run --out DIR`, docs/suite.md): one
// self-contained HTML page, with no scripts and nothing fetched (styles inline, plots inline SVG,
// a Content-Security-Policy that forbids any load), so that it can be mailed, archived as a CI
// artefact or opened from disk and always shows the same thing.
//
// The page holds:
//   - a header: the suite's name, version and content hash, the controller (label, kind, type,
//     preset, gain overrides, origin), the overall score and the rovbench version;
//   - the scorecard, table#scorecard, one row tr[data-scenario=NAME] per scenario: name,
//     description, weight, success, score (1 decimal), the runs (a family's samples, how many
//     succeeded and the success rate), the failure reason and the key metrics (position_iae,
//     position_rms, position_max, position_final, heading_rms, effort, time_saturated, max_roll,
//     max_pitch in the units of SuiteMetrics(); a family's are medians);
//   - per scenario a section#scenario-NAME with every metric (and a family's 95th percentiles),
//     the criteria and reference values, the run's events, and five plots,
//     svg.plot[data-plot=trajectory|depth|error|heading|commands], of the logged run, its
//     reference and the tuned PID-P baseline when the log has one: the horizontal track (x north up,
//     y east right, equal scales) [m], depth z [m] (down) over time [s], the position error
//     |eta_d,xyz - eta_xyz| [m] over time, heading psi [deg] over time and the thruster commands
//     u_j [V] over time. A scenario without a logged sample says why instead of plotting.
// Each polyline holds at most kSuiteReportMaxPolylinePoints points: longer logs are reduced to the
// first and last samples and, per bucket, the samples holding the extremes, so that spikes stay;
// points inside a horizontal or vertical stretch of one pixel row or column are left out (a held
// set-point is two points). A non-finite sample breaks its line. A 300 s log at 100 Hz with a
// baseline gives 40-300 kB of HTML per scenario.
// Text from the suite and the result (names, labels, failure messages) is HTML-escaped; a NaN is
// shown as an em dash, a settling time of +inf as "never".
#pragma once

#include <cstddef>
#include <string>

#include "rovbench/suite/suite.h"

namespace rovbench {

/// The most points of one SVG polyline in the report (a 300 s log at 100 Hz has 30001 samples).
inline constexpr std::size_t kSuiteReportMaxPolylinePoints = 1500;

/// The page (UTF-8 HTML5). `suite` gives the descriptions, criteria, reference values and
/// vehicles of the scenarios in `result` (matched by name; a scenario missing from it is shown
/// without them). Deterministic: the same inputs give the same bytes.
std::string SuiteReportHtml(const Suite& suite, const SuiteResult& result);

/// What `rovbench suite run --out DIR` and rovbench.suite_run(out=DIR) write: the directory (created,
/// InputError naming it when it cannot be), WriteSuiteFiles's files (io/scorecard.h) and report.html,
/// each file whole or not at all.
void WriteSuiteDirectory(const std::string& dir, const Suite& suite, const SuiteResult& result);

}  // namespace rovbench
