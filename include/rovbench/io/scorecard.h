// The suite's output files (docs/suite.md): scorecard.json (schema versioned, byte-identical for the
// same controller on any run and any thread count), scorecard.md, timing.json, the runs' CSV logs,
// and the leaderboard of several scorecards (`rovbench suite compare`).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "rovbench/suite/suite.h"

namespace rovbench {

/// scorecard.json: pretty-printed JSON with keys in a fixed order and numbers in shortest
/// round-trip form. A missing value (a failed run's metric) is null; a settling time that never
/// came is the string "inf".
std::string ScorecardJson(const Scorecard& card);
/// Reads scorecard.json back. InputError naming the file and key for a file that is not a
/// scorecard, or of another schema version.
Scorecard ReadScorecard(const std::string& path);
/// scorecard.md: the suite, the controller, and a table of the scenarios with their headline metrics.
std::string ScorecardMarkdown(const Scorecard& card);
/// timing.json: the wall time of each scenario's runs and of the whole suite, and the thread count.
std::string TimingJson(const SuiteTiming& timing);

/// Writes scorecard.json, scorecard.md, timing.json and the kept logs into `dir`, which must exist,
/// each file whole or not at all: runs/NAME.csv for a single run, runs/NAME_s00.csv ... for a
/// family's samples, runs/NAME_baseline.csv for the PID-P baseline.
void WriteSuiteFiles(const std::string& dir, const SuiteResult& result);

enum class LeaderboardFormat { Text, Markdown, Csv, Json };
/// "text", "markdown", "csv", "json"; InputError naming `what` otherwise.
LeaderboardFormat ParseLeaderboardFormat(const std::string& name, const std::string& what);

/// The leaderboard of scorecards (each with the place it came from, for messages): ranked by overall
/// score (ties by label), one column per scenario. InputError when they were scored on different
/// suites (name, version or content hash) or scenarios (--scenarios), or two have the same label.
std::string Leaderboard(const std::vector<std::pair<std::string, Scorecard>>& cards,
                        LeaderboardFormat format);

}  // namespace rovbench
