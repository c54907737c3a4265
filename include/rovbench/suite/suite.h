// The benchmark suite (docs/suite.md): a versioned list of closed-loop scenarios, each with success
// criteria, a weight and fixed reference values, on which one controller is run and scored.
//
// Scoring (docs/suite.md has a worked example). For a scored metric m >= 0 with reference value
// r > 0 from the suite file, s(m) = r / (r + m): 1 at m = 0, 1/2 at m = r, towards 0 as m grows, so
// bounded and decreasing in every metric. A scenario's score is 100 times the mean of s over its
// scored metrics when the run succeeds (it completed and met every criterion), else 0. For a family of
// vehicles (a seeded sample of drawn vehicles), each metric enters with the mean of s(median) and
// s(95th percentile) over the samples that succeeded, times the success rate; the family succeeds
// when its success rate reaches min_success_rate. The suite's score is the weighted mean of the
// scenarios' scores. All of it is in [0, 100], and none of it depends on other runs.
//
// Determinism: every run (scenario, sample) is independent, on its own controller and buffers, so
// the scorecard is the same bit for bit for any thread count.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"
#include "rovbench/study/journal.h"
#include "rovbench/study/uncertainty.h"

namespace rovbench {

/// The metrics of a run that the suite records, criteria bound and scores use (docs/suite.md). The
/// position error is e_p(t) = |eta_d,xyz(t) - eta_xyz(t)| [m], the heading error
/// e_h(t) = |wrap(psi_d(t) - psi(t))| [rad]; integrals by the trapezoidal rule over the samples.
enum class SuiteMetric {
  PositionIae,          ///< int e_p dt [m s]
  PositionIse,          ///< int e_p^2 dt [m^2 s]
  PositionItae,         ///< int t e_p dt [m s^2]
  PositionRms,          ///< sqrt(ISE / T) [m]
  PositionMax,          ///< max e_p [m]
  PositionFinal,        ///< e_p at the end [m]
  PositionSteadyState,  ///< mean e_p over the last 10 % of the run [m]
  PositionSettling,     ///< first time after which e_p stays within the settle band [s]; +inf: never
  HeadingIae,           ///< int e_h dt [rad s]
  HeadingIse,           ///< [rad^2 s]
  HeadingItae,          ///< [rad s^2]
  HeadingRms,           ///< [rad]
  HeadingMax,           ///< [rad]
  HeadingSteadyState,   ///< [rad]
  HeadingSettling,      ///< [s]; +inf: never
  Effort,               ///< int sum_j |u_j| dt [V s]
  TimeSaturated,        ///< time with some command on its limit [s]
  MaxRoll,              ///< max |phi| [rad]
  MaxPitch,             ///< max |theta| [rad]
};
inline constexpr int kSuiteMetricCount = 19;
using SuiteMetricValues = std::array<double, kSuiteMetricCount>;

struct SuiteMetricInfo {
  const char* name;  ///< the key in suite files and scorecards, e.g. "position_iae"
  const char* unit;  ///< e.g. "m s"
};
const std::array<SuiteMetricInfo, kSuiteMetricCount>& SuiteMetrics();
/// The index of a metric by name; std::nullopt for an unknown one.
std::optional<int> FindSuiteMetric(const std::string& name);

/// The bands of the settling times.
struct SettleBands {
  double position_m = 0.05;   ///< [m]
  double heading_rad = 0.05;  ///< [rad]
};

/// Computes the metrics of a logged run.
SuiteMetricValues ComputeSuiteMetrics(const ClosedLoopResult& r, double control_period_s,
                                      const SettleBands& bands = {});

/// A seeded sample of drawn vehicles (and currents, initial states) on which a scenario is run.
struct SuiteFamily {
  int samples = 20;        ///< >= 1
  std::uint64_t seed = 1;  ///< sample i draws from std::mt19937_64(SampleSeed(seed, i))
  UncertaintySpec uncertainty;
  double min_success_rate = 0.9;  ///< in (0, 1]
};

/// One scenario of a suite.
struct SuiteScenario {
  std::string name;         ///< unique in the suite; [a-z0-9_-]
  std::string description;  ///< one line
  double weight = 1.0;      ///< > 0
  ControlScenario task;     ///< the loop (its `controllers:` list is not used)
  /// The plant's vehicle when it differs from the suite's (heavier, thruster dynamics): the
  /// controller is still designed on the suite's vehicle. Must share its thruster configuration.
  std::optional<Vehicle> plant_vehicle;
  std::string plant_vehicle_source;  ///< the file it came from, for messages
  std::optional<SuiteFamily> family;
  /// Success criteria: metric index and the largest value it may take.
  std::vector<std::pair<int, double>> criteria;
  /// Scored metrics: metric index and its reference value r > 0 (s = r / (r + m)).
  std::vector<std::pair<int, double>> reference;
  SettleBands bands;
};

struct Suite {
  std::string name = "rovbench";
  int version = 1;
  std::string description;
  std::string source;        ///< the file, for messages
  std::string content_hash;  ///< "sha256:<hex>" of the suite file and every file it names
  Vehicle vehicle;           ///< the nominal vehicle: controllers are designed on it
  std::string vehicle_source = "built-in vehicle";
  std::vector<SuiteScenario> scenarios;
};

/// InputError naming suite.source and the scenario for: no scenarios, duplicate or malformed
/// names, a non-positive weight, no scored metric, a non-positive reference value, a non-finite
/// criterion, a plant vehicle whose thrusters differ from the suite vehicle's, a bad family or an
/// invalid scenario.
void ValidateSuite(const Suite& suite);

/// The scenarios whose names are in `names` (in the suite's order); every name must exist
/// (InputError naming it). Empty `names`: the whole suite.
Suite SelectScenarios(const Suite& suite, const std::vector<std::string>& names);

/// Who was scored: what the scorecard records of the controller.
struct ControllerIdentity {
  std::string label;                                ///< e.g. "pid-p", "my-lqr", "python:ctl.py:MyController"
  std::string kind;                                 ///< "built-in", "plugin", "python", "exec"
  std::string type;                                 ///< the type name
  std::string preset;                               ///< "" for a type without presets
  std::vector<std::pair<std::string, VecX>> gains;  ///< overrides
  std::string origin;  ///< plugin file, Python FILE:CLASS, exec command; "" for built-in
};

/// One scenario's outcome.
struct ScenarioScore {
  std::string name;
  double weight = 1.0;
  bool success = false;
  double score = 0.0;   ///< [0, 100]
  std::string failure;  ///< why it failed (a run's error with its time, or a criterion), "" on success
  /// A single run: its metrics (NaN when the run failed). A family: the medians over the samples
  /// that succeeded (NaN when none did).
  SuiteMetricValues metrics;
  // Families only (samples > 1):
  int samples = 1;
  int succeeded = 0;
  double success_rate = 0.0;
  SuiteMetricValues p95;  ///< 95th percentiles (type 7, study/montecarlo.h Quantile)
};

struct Scorecard {
  static constexpr int kSchemaVersion = 1;  ///< of scorecard.json (docs/suite.md)
  std::string suite;
  int suite_version = 1;
  std::string suite_hash;
  std::string rovbench_version;
  ControllerIdentity controller;
  std::vector<ScenarioScore> scenarios;
  double score = 0.0;  ///< weighted mean of the scenarios' scores
};

/// The logged runs of one scenario, kept for the report and the result files at
/// SuiteRunOptions::log_period_s: the scenario's run (a family's first sample), the family's other
/// samples, and, when asked for, the tuned PID-P baseline's run on the same scenario.
struct SuiteRunLog {
  std::string scenario;
  ClosedLoopResult run;                        ///< empty (0 samples) when the run failed before any
  std::vector<ClosedLoopResult> more_samples;  ///< a family's samples 1 .. samples-1, in order
  std::optional<ClosedLoopResult> baseline;    ///< the tuned PID-P's
  std::string task;                            ///< one line on the reference, for titles
};

struct SuiteTiming {
  std::vector<std::pair<std::string, double>> scenarios;  ///< wall time of each scenario's runs [s]
  double total_s = 0.0;
  int threads = 1;
};

struct SuiteResult {
  Scorecard scorecard;
  std::vector<SuiteRunLog> logs;  ///< one per scenario, in order
  SuiteTiming timing;
};

struct SuiteRunOptions {
  int threads = 1;  ///< worker threads (>= 1); the scorecard does not depend on it
  /// Families' samples run in batches of up to 16 on the SIMD lanes (sim/batch_closed_loop.h;
  /// docs/batch.md); off, one at a time on the scalar loop. Samples whose draw does not batch (noise,
  /// the navigation filter, thruster faults, a tether) run on the scalar loop either way.
  /// Batched and scalar runs agree to the batched loop's agreement, not bit for bit.
  bool batch = true;
  bool baseline = true;  ///< also run the tuned PID-P on each scenario (one run), for the report
  bool keep_logs = true;
  /// The spacing of the kept logs [s]: every k-th controller sample with k = round(log_period_s /
  /// control_period_s) >= 1 (0 keeps every sample). A full-rate 300 s log is 13 MB of CSV; at
  /// 0.1 s the whole v1 suite's logs are about a tenth of that each. Metrics always use every sample.
  double log_period_s = 0.1;
  /// Called on the calling thread after each finished run with (done, total); may throw to cancel.
  std::function<void(long done, long total)> progress;

  // Interrupting and resuming (docs/suite.md#interrupting-and-resuming). None of these changes a
  // run's result: a resumed suite's scorecard, report and logs equal the uninterrupted run's.
  /// When *stop becomes true (a signal handler's flag), no further run starts, runs that end
  /// afterwards are abandoned (the signal may have reached an external controller's process), and
  /// RunSuite throws Cancelled once the running ones returned.
  const std::atomic<bool>* stop = nullptr;
  /// Records handed to `checkpoint` by an earlier, interrupted run of the same suite and options:
  /// their runs are not run again.
  std::vector<std::string> completed;
  /// Called on the calling thread, never concurrently, with a record of each batch of runs as it
  /// completes (a family's batch, or one run, with its result and kept log, bit for bit), before
  /// `progress`; a checkpoint appends it to its journal (study/journal.h). It may throw to stop.
  std::function<void(const std::string& record)> checkpoint;
};

/// Runs `controller` on every scenario of `suite` and scores it. A controller's failure (RunError:
/// a non-finite output, a process that died, a Python exception; InputError while building it) is
/// recorded as that run's failure and the others go on; it never escapes. InputError for an invalid
/// suite or options, or a `completed` record that is damaged or names a run the suite lacks;
/// Cancelled when options.stop ended the run early.
SuiteResult RunSuite(const Suite& suite, const ControllerSpec& controller, const ControllerIdentity& identity,
                     const SuiteRunOptions& options = {});

/// The score of one metric value against its reference: r / (r + m) for m >= 0 (0 for m = +inf or
/// NaN). Exposed for the tests and the docs' worked example.
double MetricScore(double value, double reference);

}  // namespace rovbench
