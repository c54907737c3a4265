// Monte Carlo robustness study (docs/montecarlo.md): every sample draws a vehicle and scenario from
// an uncertainty description (study/uncertainty.h), runs every controller on it in closed loop
// (sim/closed_loop.h) and records the metrics of control/metrics.h; a summary gives their median
// and 5 % / 95 % quantiles per controller.
//
// Determinism: sample i is drawn from std::mt19937_64(SampleSeed(seed, i)) and run alone, on its own
// buffers (or on its own lane of a batch, which no other lane affects), whatever thread runs it. Its
// results therefore depend only on the options and i: the same bit for bit for any thread count,
// batch size and split of the study into ranges [first, last) (which is how a cluster runs chunks
// of one study, then joins them with ConcatenateResults). The batched loop's last bits depend on the
// instruction set (AVX-512, AVX2, SSE2: docs/batch.md); batch = kBatchOff is the same everywhere.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "rovbench/control/allocation.h"
#include "rovbench/control/factory.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/control_scenario.h"
#include "rovbench/sim/metrics.h"
#include "rovbench/study/journal.h"
#include "rovbench/study/uncertainty.h"

namespace rovbench {

/// What the controllers are designed on.
enum class ControllerDesign {
  /// Controllers (their gains, and model-based laws such as backstepping's M, C, D) and the allocation
  /// use the nominal vehicle; only the plant is drawn. This is the robustness question: a controller
  /// tuned on the identified model meets the real vehicle.
  Nominal,
  /// Controllers and allocation are built on each drawn vehicle (the model known exactly): how
  /// performance varies over a family of vehicles.
  Drawn,
};

/// MonteCarloOptions::batch: pick the batch size (kBatchAuto), or run every sample on the scalar
/// closed loop (kBatchOff).
inline constexpr long kBatchAuto = 0;
inline constexpr long kBatchOff = -1;

/// A recorded metric: the name is the column of samples.csv and summary.csv (the same names as
/// `rovbench compare --format csv`).
struct MetricInfo {
  const char* name;  ///< e.g. "x_iae"
  const char* unit;  ///< e.g. "m s"
};

/// The recorded metrics: per position DOF x, y, z the IAE, ISE, ITAE and two-norm of the error; the
/// position error's IAE, two-norm and final value; the 2 % settling time of x, y, z and psi; the
/// overshoot of x, y, z; the effort int sum|u| and int sum u^2; the time saturated; the largest roll
/// and pitch. Definitions: control/metrics.h.
inline constexpr int kMonteCarloMetricCount = 27;
const std::array<MetricInfo, kMonteCarloMetricCount>& MonteCarloMetrics();
using MetricValues = std::array<double, kMonteCarloMetricCount>;
/// A missing value (a failed outcome, a settling time without a step).
inline constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
inline MetricValues MissingMetrics() {
  MetricValues v;
  v.fill(kMissing);
  return v;
}

/// The recorded metrics of one run, in MonteCarloMetrics() order. Settling time and overshoot are
/// missing (NaN) for a degree of freedom without a step (the run ends where it started); a settling
/// time is +inf when the run never settled. Every other value is finite.
MetricValues ExtractMetrics(const ClosedLoopMetrics& m);

/// ExtractMetrics(ComputeMetrics(r, control_period_s)) bit for bit, computed in one pass over the log
/// without allocating; the study uses it. Why: ComputeMetrics builds two 6 x N error matrices (2.9 MB
/// for a 300 s run), and in a loop of runs glibc returns such blocks to the system and faults them in
/// again on every call, which measured 10-18 ms a sample on the 2-core machine, as much as the run
/// itself. The tests check both agree bit for bit on set-points, waypoints, unsettled runs and noise.
MetricValues RunMetrics(const ClosedLoopResult& r, double control_period_s);

/// One controller on one sample. Missing values are quiet NaN here, written as empty cells and never
/// counted by the summary; a failed outcome has every metric missing.
struct ControllerOutcome {
  bool ok = false;
  std::string reason;  ///< why it failed (the RunError message, a rejected draw, an invalid vehicle)
  MetricValues metrics = MissingMetrics();
};

struct SampleResult {
  long index = 0;
  std::uint64_t seed = 0;                   ///< SampleSeed(options.seed, index)
  std::vector<double> parameters;           ///< the drawn values, in MonteCarloResult::parameters order
  std::vector<ControllerOutcome> outcomes;  ///< one per controller, in options order
  /// How it ran (not part of the results): on the SIMD lanes of a batch, or, with batching on, why
  /// it ran on the scalar loop instead ("" when batching is off or it ran on the lanes).
  bool on_lanes = false;
  std::string not_batched;
};

struct MonteCarloResult {
  long first = 0, last = 0;                   ///< the sample range [first, last)
  std::vector<std::string> controllers;       ///< labels
  std::vector<ResolvedParameter> parameters;  ///< what was drawn (names, units, nominal values)
  std::vector<SampleResult> samples;          ///< last - first, by index
  double wall_time_s = 0.0;                   ///< elapsed time (the one field that is not reproducible)
};

struct MonteCarloOptions {
  long samples = 100;  ///< the study is samples 0 .. samples-1
  /// Run on every sample, in this order; labels (ControllerLabel) must be distinct.
  std::vector<ControllerSpec> controllers = {ControllerSpec{}};  // pid-p, tuned
  int threads = 1;  ///< worker threads, >= 1 (the results do not depend on it)
  /// Samples per batch on the batched closed loop (sim/batch_closed_loop.h; docs/batch.md): a lane
  /// count >= 1, kBatchAuto (8 to 64 by the study's size) or kBatchOff (the scalar loop, one sample
  /// at a time). Samples whose draw does not batch run on the scalar loop either way. The results do
  /// not depend on the batch size; batched and scalar agree to the batched plant's agreement.
  long batch = kBatchAuto;
  std::uint64_t seed = 1;  ///< the study seed; sample i uses SampleSeed(seed, i)
  AllocationMethod allocation = AllocationMethod::PseudoInverse;
  VecX allocation_weights;                           ///< for the weighted inverse; empty means ones
  Vehicle vehicle = BenchmarkVehicle();              ///< the nominal vehicle
  ClosedLoopScenario scenario = BookTaskScenario();  ///< the nominal task and environment
  /// What is uncertain. The thruster configuration is not: the harness applies the allocator's
  /// delivered wrench to the plant, so allocator and plant must share T and f_T.
  UncertaintySpec uncertainty = DefaultUncertainty();
  ControllerDesign design = ControllerDesign::Nominal;

  // Interrupting and resuming (docs/montecarlo.md#interrupting-and-resuming). None of these changes
  // a sample's result: a resumed study equals the uninterrupted one bit for bit.
  /// When *stop becomes true (a signal handler's flag), no further chunk of samples starts, chunks
  /// that complete afterwards are abandoned (a signal may have reached an external controller's
  /// process too), and RunMonteCarlo throws Cancelled once the running ones returned.
  const std::atomic<bool>* stop = nullptr;
  /// Samples already run (read back from a checkpoint): copied into the result and not run again.
  /// Each must be in the range run, once, with its SampleSeed and as many outcomes as controllers.
  std::vector<SampleResult> completed;
  /// Called on the calling thread, never concurrently, with the samples of each chunk as it
  /// completes, before the progress callback; a checkpoint appends them to its journal. It may
  /// throw (an IoError of the journal) to stop the run.
  std::function<void(const std::vector<const SampleResult*>& samples)> checkpoint;
};

/// Called on the calling thread only, never concurrently, after each completed sample with the
/// number done (MonteCarloOptions::completed included) and the number in the range run. It may throw to
/// cancel the run: the workers stop after their current sample and the exception propagates out of
/// RunMonteCarlo.
using MonteCarloProgress = std::function<void(long done, long total)>;

/// Checks the options without running anything: InputError for samples < 1, threads < 1, no
/// controllers or two with the same label, a bad controller spec (built once on the nominal model),
/// an invalid vehicle, scenario or uncertainty spec.
void ValidateMonteCarloOptions(const MonteCarloOptions& options);

/// Runs samples [first, last), 0 <= first <= last <= options.samples (InputError otherwise, or
/// ValidateMonteCarloOptions's errors). A sample that fails (a rejected draw, an invalid drawn vehicle,
/// a RunError in a run: non-finite state or wrench, Euler singularity, a failing controller) is
/// recorded with its reason and the others complete; any other exception stops the run and
/// propagates. Measurement noise, where the scenario has any, is seeded per sample with
/// SampleSeed(sample seed, 0).
MonteCarloResult RunMonteCarlo(const MonteCarloOptions& options, long first, long last,
                               const MonteCarloProgress& progress = {});
/// The whole study [0, options.samples).
MonteCarloResult RunMonteCarlo(const MonteCarloOptions& options, const MonteCarloProgress& progress = {});

/// The samples as a journal record (study/journal.h), bit for bit, and back. DecodeSamples throws
/// InputError naming `source` for a damaged record.
std::string EncodeSamples(const std::vector<const SampleResult*>& samples);
std::vector<SampleResult> DecodeSamples(const std::string& record, const std::string& source);

/// Joins results of consecutive ranges of one study (same controllers and parameters) into one:
/// InputError when they do not fit together. wall_time_s is the sum.
MonteCarloResult ConcatenateResults(const std::vector<MonteCarloResult>& parts);

/// The p-quantile (0 <= p <= 1) of ascending `sorted` values by linear interpolation between order
/// statistics, Hyndman & Fan (1996) type 7 (R's default, NumPy's "linear"):
///   h = (n - 1) p,  Q = x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h])  (0-based).
/// +inf values (never settled) sort last and give +inf where they are interpolated with a weight > 0.
/// NaN for an empty input.
double Quantile(const std::vector<double>& sorted, double p);

struct MetricSummary {
  long count = 0;  ///< values summarised: ok outcomes where the metric is not missing
  /// Type-7 quantiles (5, 25, 50, 75, 95 %); NaN (missing) when count is 0.
  double q05 = kMissing, q25 = kMissing, median = kMissing, q75 = kMissing, q95 = kMissing;
};

struct ControllerSummary {
  std::string label;
  long ok = 0, failed = 0;  ///< outcomes; only ok ones enter the metrics
  std::array<MetricSummary, kMonteCarloMetricCount> metrics;
};

struct MonteCarloSummary {
  long samples = 0;
  std::vector<ControllerSummary> controllers;
};

MonteCarloSummary Summarize(const MonteCarloResult& result);

}  // namespace rovbench
