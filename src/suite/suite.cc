#include "rovbench/suite/suite.h"

#include <fmt/format.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"
#include "rovbench/sim/batch_closed_loop.h"
#include "rovbench/sim/batch_plant.h"
#include "rovbench/study/montecarlo.h"
#include "rovbench/version.h"

namespace rovbench {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SuiteMetricValues NaNMetrics() {
  SuiteMetricValues v;
  v.fill(kNaN);
  return v;
}

bool GoodName(const std::string& n) {
  return !n.empty() && std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// Same thruster configuration: the allocator is built on the design vehicle and its wrench is what
// the plant gets, so T, f_T and the limits must agree (as in a Monte Carlo study).
bool SameThrusters(const Vehicle& a, const Vehicle& b) {
  return a.thruster_count() == b.thruster_count() && a.thruster_matrix == b.thruster_matrix &&
         a.thruster_gain == b.thruster_gain && a.command_min_V == b.command_min_V &&
         a.command_max_V == b.command_max_V;
}

// One run of the suite: a scenario, one of its family's samples (or its one run), or its baseline.
struct Task {
  int scenario = 0;
  int sample = -1;  // -1: the scenario's single run; >= 0: a family sample
  bool baseline = false;
};

struct TaskResult {
  bool ok = false;        // the run completed with finite metrics
  std::string reason;     // why not
  std::string criterion;  // the first criterion it missed, "" if it met all
  SuiteMetricValues metrics = NaNMetrics();
  ClosedLoopResult log;
  double wall_s = 0.0;
};

std::string FormatValue(double v) { return fmt::format("{:.4g}", v); }

// Every k-th column of the per-sample logs (the run's own samples, not interpolated).
void Decimate(ClosedLoopResult* r, int k) {
  if (k <= 1 || r->samples() == 0) return;
  const Eigen::Index n = (r->samples() - 1) / k + 1;
  auto cols = [&](MatX& m) {
    if (m.cols() == 0) return;
    MatX out(m.rows(), n);
    for (Eigen::Index j = 0; j < n; ++j) out.col(j) = m.col(j * k);
    m = std::move(out);
  };
  VecX t(n), nees(r->nees.size() > 0 ? n : 0);
  for (Eigen::Index j = 0; j < n; ++j) {
    t(j) = r->t(j * k);
    if (nees.size() > 0) nees(j) = r->nees(j * k);
  }
  r->t = std::move(t);
  r->nees = std::move(nees);
  for (MatX* m : {&r->states, &r->commands, &r->reference, &r->tau_demand, &r->tau_unmet, &r->thrust,
                  &r->estimate, &r->extension})
    cols(*m);
}

// The first criterion the metrics miss, "" if none.
std::string MissedCriterion(const SuiteScenario& s, const SuiteMetricValues& m) {
  for (const auto& [i, limit] : s.criteria) {
    const double v = m[static_cast<std::size_t>(i)];
    if (!(v <= limit)) {
      const SuiteMetricInfo& info = SuiteMetrics()[static_cast<std::size_t>(i)];
      return fmt::format("{} = {} {} > {} {}", info.name, std::isinf(v) ? "never" : FormatValue(v), info.unit,
                         FormatValue(limit), info.unit);
    }
  }
  return "";
}

struct Prepared {
  Model design;                                        // the suite's vehicle: what controllers are built on
  std::vector<std::unique_ptr<Model>> plants;          // per scenario: the plant (single runs and baselines)
  std::vector<std::unique_ptr<Allocator>> allocators;  // per scenario, on the design model
  std::vector<std::vector<ResolvedParameter>> families;  // per scenario (empty when no family)
};

// Family sample task.sample of its scenario: the drawn scenario and plant, or why the draw was
// rejected ("sample k: ...").
std::string DrawSample(const Suite& suite, const Prepared& p, const Task& task, ClosedLoopScenario* scenario,
                       std::unique_ptr<Model>* drawn) {
  const SuiteScenario& s = suite.scenarios[static_cast<std::size_t>(task.scenario)];
  const SuiteFamily& f = *s.family;
  const std::uint64_t seed = SampleSeed(f.seed, static_cast<std::uint64_t>(task.sample));
  std::mt19937_64 rng(seed);
  const Vehicle& nominal = s.plant_vehicle ? *s.plant_vehicle : suite.vehicle;
  DrawnSample d = Draw(p.families[static_cast<std::size_t>(task.scenario)], nominal, *scenario, rng);
  if (!d.rejection.empty()) return fmt::format("sample {}: {}", task.sample, d.rejection);
  if (!scenario->noise_std.isZero(0.0) || scenario->observation != Observation::State)
    d.scenario.noise_seed = SampleSeed(seed, 0);
  *drawn = std::make_unique<Model>(MakeModel(d.vehicle, "drawn vehicle"));
  *scenario = d.scenario;
  return "";
}

// The suite's metrics of a completed run's log, whether they are numbers, and the first criterion
// missed.
void Score(const SuiteScenario& s, double Ts, TaskResult* out) {
  out->metrics = ComputeSuiteMetrics(out->log, Ts, s.bands);
  out->ok = true;
  for (double v : out->metrics) {
    if (std::isnan(v) || (std::isinf(v) && v < 0)) {
      out->ok = false;
      out->reason = "a metric is not a number";
    }
  }
  if (out->ok) out->criterion = MissedCriterion(s, out->metrics);
}

// What RunTask does with a finished task's log.
void TrimLog(bool keep_log, double log_period_s, double Ts, TaskResult* out) {
  if (!keep_log) {
    out->log = ClosedLoopResult{};
  } else if (log_period_s > 0.0) {
    Decimate(&out->log, std::max(1, static_cast<int>(std::lround(log_period_s / Ts))));
  }
}

void RunTask(const Suite& suite, const Prepared& p, const ControllerSpec& spec, const Task& task,
             bool keep_log, double log_period_s, TaskResult* out) {
  const auto wall0 = std::chrono::steady_clock::now();
  const SuiteScenario& s = suite.scenarios[static_cast<std::size_t>(task.scenario)];
  const auto idx = static_cast<std::size_t>(task.scenario);
  ClosedLoopScenario scenario = s.task.scenario;
  scenario.name = s.name;
  std::unique_ptr<Model> drawn;
  const Model* plant = p.plants[idx].get();
  try {
    if (task.sample >= 0) {
      const std::string rejection = DrawSample(suite, p, task, &scenario, &drawn);
      if (!rejection.empty()) {
        out->reason = rejection;
        return;
      }
      plant = drawn.get();
    }
    ControllerSpec baseline_spec;  // the tuned PID-P
    const std::unique_ptr<Controller> controller =
        MakeController(task.baseline ? baseline_spec : spec, p.design);
    RunClosedLoop(*plant, *controller, *p.allocators[idx], scenario, &out->log);
    Score(s, scenario.control_period_s, out);
  } catch (const std::exception& e) {
    // A controller's failure (RunError from the harness, a process that died, a Python exception,
    // an InputError while building it on this scenario) is that run's result.
    out->ok = false;
    out->reason = task.sample >= 0 ? fmt::format("sample {}: {}", task.sample, e.what()) : e.what();
    out->metrics = NaNMetrics();
  }
  TrimLog(keep_log, log_period_s, scenario.control_period_s, out);
  out->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

// Family samples tasks[first, last) of one scenario on the batched closed loop
// (sim/batch_closed_loop.h), each lane logging its run for the suite's metrics; a sample whose draw
// does not batch, or a batch the loop refuses, runs task by task (RunTask). A lane's result does not
// depend on the batch, so the scorecard does not depend on the batch size or the thread count.
void RunFamilyBatch(const Suite& suite, const Prepared& p, const ControllerSpec& spec,
                    const std::vector<Task>& tasks, std::size_t first, std::size_t last, bool keep_log,
                    double log_period_s, std::vector<TaskResult>* results) {
  const auto wall0 = std::chrono::steady_clock::now();
  const SuiteScenario& s = suite.scenarios[static_cast<std::size_t>(tasks[first].scenario)];
  const auto idx = static_cast<std::size_t>(tasks[first].scenario);
  ClosedLoopScenario base = s.task.scenario;
  base.name = s.name;
  const double Ts = base.control_period_s;
  std::vector<std::unique_ptr<Model>> plants;
  std::vector<std::unique_ptr<Controller>> controllers;
  std::vector<BatchLane> lanes;
  std::vector<std::size_t> which;
  auto scalar = [&](std::size_t i) {
    RunTask(suite, p, spec, tasks[i], keep_log, log_period_s, &(*results)[i]);
  };
  const bool batches = UnbatchableScenario(base).empty();
  for (std::size_t i = first; i < last; ++i) {
    TaskResult& out = (*results)[i];
    if (!batches) {
      scalar(i);
      continue;
    }
    try {
      ClosedLoopScenario scenario = base;
      std::unique_ptr<Model> drawn;
      const std::string rejection = DrawSample(suite, p, tasks[i], &scenario, &drawn);
      if (!rejection.empty()) {
        out.reason = rejection;
        continue;
      }
      if (!UnbatchableOption(*drawn, scenario.environment).empty()) {
        scalar(i);
        continue;
      }
      controllers.push_back(MakeController(spec, p.design));
      lanes.push_back({drawn.get(), controllers.back().get(), p.allocators[idx].get(), scenario.environment,
                       scenario.initial_state});
      plants.push_back(std::move(drawn));
      which.push_back(i);
    } catch (const std::exception& e) {
      out.ok = false;
      out.reason = fmt::format("sample {}: {}", tasks[i].sample, e.what());
    }
  }
  if (lanes.empty()) return;
  std::vector<BatchLaneResult> batch;
  try {
    batch = RunBatchClosedLoop(base, lanes, true);
  } catch (const std::exception&) {
    // A controller that fails to start (a process, a plugin) or a lane the batch refuses: each task
    // alone, which records its own reason.
    for (std::size_t i : which) scalar(i);
    return;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (std::size_t l = 0; l < which.size(); ++l) {
    TaskResult& out = (*results)[which[l]];
    if (batch[l].ok) {
      out.log = std::move(batch[l].log);
      Score(s, Ts, &out);
    } else {
      out.ok = false;
      out.reason = fmt::format("sample {}: {}", tasks[which[l]].sample, batch[l].reason);
      out.metrics = NaNMetrics();
      out.log = std::move(batch[l].log);
    }
    TrimLog(keep_log, log_period_s, Ts, &out);
    out.wall_s = wall / static_cast<double>(which.size());
  }
}

// A checkpoint record (study/journal.h) of the tasks [first, last): which run each is, and its result
// with its kept log, bit for bit.
std::string EncodeRuns(const Suite& suite, const std::vector<Task>& tasks,
                       const std::vector<TaskResult>& results, std::size_t first, std::size_t last) {
  RecordWriter w;
  w.U64(last - first);
  for (std::size_t k = first; k < last; ++k) {
    const Task& t = tasks[k];
    const TaskResult& r = results[k];
    w.Str(suite.scenarios[static_cast<std::size_t>(t.scenario)].name);
    w.I64(t.sample);
    w.Bool(t.baseline);
    w.Bool(r.ok);
    w.Str(r.reason);
    w.Str(r.criterion);
    w.Doubles(r.metrics.data(), r.metrics.size());
    w.F64(r.wall_s);
    const ClosedLoopResult& l = r.log;
    w.Vector(l.t);
    for (const MatX* m : {&l.states, &l.commands, &l.reference, &l.tau_demand, &l.tau_unmet, &l.thrust,
                          &l.estimate, &l.extension})
      w.Matrix(*m);
    w.Vector(l.nees);
    for (const std::vector<std::string>* v : {&l.extension_names, &l.events}) {
      w.U64(v->size());
      for (const std::string& x : *v) w.Str(x);
    }
    w.I64(l.saturated_samples);
    w.F64(l.wall_time_s);
  }
  return w.bytes();
}

// Puts the runs of a checkpoint record into their slots; InputError for a run this suite does not
// have (the key of the journal should have caught it) or a damaged record.
void DecodeRuns(const std::string& record, const Suite& suite, const std::vector<Task>& tasks,
                std::vector<TaskResult>* results, std::vector<char>* have) {
  const std::string source = "suite checkpoint";
  RecordReader r(record, source);
  const std::uint64_t n = r.U64();
  if (n > record.size()) r.Fail();
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string name = r.Str();
    const auto sample = static_cast<int>(r.I64());
    const bool baseline = r.Bool();
    std::size_t k = 0;
    while (k < tasks.size() && !(suite.scenarios[static_cast<std::size_t>(tasks[k].scenario)].name == name &&
                                 tasks[k].sample == sample && tasks[k].baseline == baseline))
      ++k;
    if (k == tasks.size())
      throw InputError(fmt::format("{}: run {} sample {} is not a run of this suite", source, name, sample));
    TaskResult& t = (*results)[k];
    t.ok = r.Bool();
    t.reason = r.Str();
    t.criterion = r.Str();
    r.Doubles(t.metrics.data(), t.metrics.size());
    t.wall_s = r.F64();
    ClosedLoopResult& l = t.log;
    l.t = r.Vector();
    for (MatX* m : {&l.states, &l.commands, &l.reference, &l.tau_demand, &l.tau_unmet, &l.thrust, &l.estimate,
                    &l.extension})
      *m = r.Matrix();
    l.nees = r.Vector();
    for (std::vector<std::string>* v : {&l.extension_names, &l.events}) {
      const std::uint64_t m = r.U64();
      if (m > record.size()) r.Fail();
      v->clear();
      for (std::uint64_t j = 0; j < m; ++j) v->push_back(r.Str());
    }
    l.saturated_samples = static_cast<long>(r.I64());
    l.wall_time_s = r.F64();
    (*have)[k] = 1;
  }
  if (!r.AtEnd()) r.Fail();
}

double MeanScore(const SuiteScenario& s, const SuiteMetricValues& m) {
  double sum = 0.0;
  for (const auto& [i, r] : s.reference) sum += MetricScore(m[static_cast<std::size_t>(i)], r);
  return sum / static_cast<double>(s.reference.size());
}

}  // namespace

const std::array<SuiteMetricInfo, kSuiteMetricCount>& SuiteMetrics() {
  static const std::array<SuiteMetricInfo, kSuiteMetricCount> m{{
      {"position_iae", "m s"},        {"position_ise", "m^2 s"},
      {"position_itae", "m s^2"},     {"position_rms", "m"},
      {"position_max", "m"},          {"position_final", "m"},
      {"position_steady_state", "m"}, {"position_settling", "s"},
      {"heading_iae", "rad s"},       {"heading_ise", "rad^2 s"},
      {"heading_itae", "rad s^2"},    {"heading_rms", "rad"},
      {"heading_max", "rad"},         {"heading_steady_state", "rad"},
      {"heading_settling", "s"},      {"effort", "V s"},
      {"time_saturated", "s"},        {"max_roll", "rad"},
      {"max_pitch", "rad"},
  }};
  return m;
}

std::optional<int> FindSuiteMetric(const std::string& name) {
  for (int i = 0; i < kSuiteMetricCount; ++i)
    if (name == SuiteMetrics()[static_cast<std::size_t>(i)].name) return i;
  return std::nullopt;
}

SuiteMetricValues ComputeSuiteMetrics(const ClosedLoopResult& r, double Ts, const SettleBands& bands) {
  SuiteMetricValues m;
  m.fill(0.0);
  const int N = r.samples();
  if (N == 0) return NaNMetrics();
  auto at = [&](SuiteMetric k) -> double& { return m[static_cast<std::size_t>(k)]; };
  std::vector<double> ep(static_cast<std::size_t>(N)), eh(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    ep[static_cast<std::size_t>(k)] = (r.reference.col(k).head<3>() - r.states.col(k).head<3>()).norm();
    eh[static_cast<std::size_t>(k)] = std::abs(WrapAngle(r.reference(5, k) - r.states(5, k)));
  }
  const double T = r.t(N - 1) - r.t(0);
  // Trapezoidal integrals of |e|, e^2 and t|e|, and the other per-signal figures.
  auto signal = [&](const std::vector<double>& e, SuiteMetric iae, SuiteMetric ise, SuiteMetric itae,
                    SuiteMetric rms, SuiteMetric max, SuiteMetric steady, SuiteMetric settling, double band) {
    double a = 0, b = 0, c = 0, mx = e[0];
    for (int k = 1; k < N; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double h = r.t(k) - r.t(k - 1);
      a += 0.5 * h * (e[i] + e[i - 1]);
      b += 0.5 * h * (e[i] * e[i] + e[i - 1] * e[i - 1]);
      c += 0.5 * h * (r.t(k) * e[i] + r.t(k - 1) * e[i - 1]);
      mx = std::max(mx, e[i]);
    }
    at(iae) = a;
    at(ise) = b;
    at(itae) = c;
    at(rms) = T > 0 ? std::sqrt(b / T) : e[0];
    at(max) = mx;
    // The last 10 % of the run, at least the final sample.
    const double t_tail = r.t(N - 1) - 0.1 * T;
    double sum = 0;
    int count = 0;
    for (int k = N - 1; k >= 0 && (r.t(k) >= t_tail - 1e-9 * Ts || count == 0); --k) {
      sum += e[static_cast<std::size_t>(k)];
      ++count;
    }
    at(steady) = sum / count;
    // Settled from the sample after the last one outside the band; never when the last is outside.
    int last_out = -1;
    for (int k = N - 1; k >= 0; --k) {
      if (e[static_cast<std::size_t>(k)] > band) {
        last_out = k;
        break;
      }
    }
    at(settling) = last_out == N - 1 ? kInf : last_out < 0 ? 0.0 : r.t(last_out + 1);
  };
  signal(ep, SuiteMetric::PositionIae, SuiteMetric::PositionIse, SuiteMetric::PositionItae,
         SuiteMetric::PositionRms, SuiteMetric::PositionMax, SuiteMetric::PositionSteadyState,
         SuiteMetric::PositionSettling, bands.position_m);
  signal(eh, SuiteMetric::HeadingIae, SuiteMetric::HeadingIse, SuiteMetric::HeadingItae,
         SuiteMetric::HeadingRms, SuiteMetric::HeadingMax, SuiteMetric::HeadingSteadyState,
         SuiteMetric::HeadingSettling, bands.heading_rad);
  at(SuiteMetric::PositionFinal) = ep.back();
  // Commands are held over [t_k, t_k+1): a rectangle rule is the exact integral of what was applied.
  double effort = 0;
  for (int k = 0; k + 1 < N; ++k) effort += r.commands.col(k).cwiseAbs().sum() * (r.t(k + 1) - r.t(k));
  at(SuiteMetric::Effort) = effort;
  at(SuiteMetric::TimeSaturated) = static_cast<double>(r.saturated_samples) * Ts;
  at(SuiteMetric::MaxRoll) = r.states.row(3).cwiseAbs().maxCoeff();
  at(SuiteMetric::MaxPitch) = r.states.row(4).cwiseAbs().maxCoeff();
  return m;
}

double MetricScore(double value, double reference) {
  if (std::isnan(value) || std::isinf(value)) return 0.0;
  const double m = std::max(value, 0.0);
  return reference / (reference + m);
}

void ValidateSuite(const Suite& suite) {
  const std::string& src = suite.source.empty() ? std::string("suite") : suite.source;
  if (suite.scenarios.empty()) throw InputError(src + ": scenarios: the suite has none");
  std::set<std::string> names;
  for (const SuiteScenario& s : suite.scenarios) {
    const std::string at = fmt::format("{}: scenario '{}'", src, s.name);
    if (!GoodName(s.name)) throw InputError(at + ": name: must be lower-case letters, digits, '_' or '-'");
    if (!names.insert(s.name).second) throw InputError(at + ": name: given twice");
    if (!std::isfinite(s.weight) || s.weight <= 0.0) throw InputError(at + ": weight: must be > 0");
    if (s.reference.empty()) throw InputError(at + ": reference: needs at least one scored metric");
    for (const auto& [i, r] : s.reference) {
      if (i < 0 || i >= kSuiteMetricCount || !std::isfinite(r) || r <= 0.0)
        throw InputError(at + ": reference: every value must be a positive finite number");
    }
    for (const auto& [i, v] : s.criteria) {
      if (i < 0 || i >= kSuiteMetricCount || std::isnan(v))
        throw InputError(at + ": success: every bound must be a number");
    }
    if (!(s.bands.position_m > 0) || !(s.bands.heading_rad > 0) || !std::isfinite(s.bands.position_m) ||
        !std::isfinite(s.bands.heading_rad))
      throw InputError(at + ": settle_band: must be positive");
    if (s.plant_vehicle && !SameThrusters(*s.plant_vehicle, suite.vehicle)) {
      throw InputError(
          fmt::format("{}: plant_vehicle {}: its thrusters (configuration, gains, limits) must be the "
                      "suite vehicle's: the allocation is designed on the latter",
                      at, s.plant_vehicle_source));
    }
    ValidateClosedLoopScenario(s.task.scenario, at);
    if (s.family) {
      const SuiteFamily& f = *s.family;
      if (f.samples < 1 || f.samples > 100000)
        throw InputError(at + ": family.samples: must be in [1, 100000]");
      if (!(f.min_success_rate > 0.0 && f.min_success_rate <= 1.0))
        throw InputError(at + ": family.min_success_rate: must be in (0, 1]");
      ResolveUncertainty(f.uncertainty, s.plant_vehicle ? *s.plant_vehicle : suite.vehicle, s.task.scenario);
    }
  }
}

Suite SelectScenarios(const Suite& suite, const std::vector<std::string>& names) {
  if (names.empty()) return suite;
  Suite out = suite;
  out.scenarios.clear();
  for (const std::string& n : names) {
    const bool known = std::any_of(suite.scenarios.begin(), suite.scenarios.end(),
                                   [&](const SuiteScenario& s) { return s.name == n; });
    if (!known) {
      std::vector<std::string> all;
      for (const SuiteScenario& s : suite.scenarios) all.push_back(s.name);
      throw InputError(fmt::format("--scenarios: no scenario '{}' in {} (known: {})", n, suite.source,
                                   fmt::join(all, ", ")));
    }
  }
  for (const SuiteScenario& s : suite.scenarios)
    if (std::find(names.begin(), names.end(), s.name) != names.end()) out.scenarios.push_back(s);
  return out;
}

SuiteResult RunSuite(const Suite& suite, const ControllerSpec& spec, const ControllerIdentity& identity,
                     const SuiteRunOptions& options) {
  ValidateSuite(suite);
  if (options.threads < 1) throw InputError(fmt::format("--threads: must be >= 1, got {}", options.threads));
  if (!std::isfinite(options.log_period_s) || options.log_period_s < 0.0)
    throw InputError("suite: log_period_s: must be finite and >= 0");
  const auto wall0 = std::chrono::steady_clock::now();
  Prepared p{MakeModel(suite.vehicle, suite.vehicle_source), {}, {}, {}};
  // Build the controller once on the nominal model so that a bad spec is bad input, not 17 failures.
  MakeController(spec, p.design);
  for (const SuiteScenario& s : suite.scenarios) {
    p.plants.push_back(std::make_unique<Model>(
        s.plant_vehicle ? MakeModel(*s.plant_vehicle, s.plant_vehicle_source) : p.design));
    p.allocators.push_back(
        std::make_unique<Allocator>(p.design, s.task.allocation, s.task.allocation_weights));
    p.families.push_back(s.family ? ResolveUncertainty(s.family->uncertainty,
                                                       s.plant_vehicle ? *s.plant_vehicle : suite.vehicle,
                                                       s.task.scenario)
                                  : std::vector<ResolvedParameter>{});
  }
  std::vector<Task> tasks;
  for (int i = 0; i < static_cast<int>(suite.scenarios.size()); ++i) {
    const SuiteScenario& s = suite.scenarios[static_cast<std::size_t>(i)];
    if (s.family) {
      for (int k = 0; k < s.family->samples; ++k) tasks.push_back({i, k, false});
    } else {
      tasks.push_back({i, -1, false});
    }
    if (options.baseline) tasks.push_back({i, s.family ? 0 : -1, true});
  }
  std::vector<TaskResult> results(tasks.size());
  // Work items: a single task, or up to kFamilyBatch consecutive samples of one family, which run
  // as one batch on the SIMD lanes (options.batch).
  constexpr std::size_t kFamilyBatch = 16;  // 16 logs of a 300 s run: ~100 MB at once per thread
  struct Item {
    std::size_t first, last;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < tasks.size();) {
    std::size_t j = i + 1;
    if (options.batch && tasks[i].sample >= 0 && !tasks[i].baseline) {
      while (j < tasks.size() && j - i < kFamilyBatch && tasks[j].scenario == tasks[i].scenario &&
             tasks[j].sample >= 0 && !tasks[j].baseline)
        ++j;
    }
    items.push_back({i, j});
    i = j;
  }

  // Runs of a checkpoint take their slots; an item (a batch of a family, or one run) is skipped
  // when all its runs are there. The items are formed as in an uninterrupted run, so a batch runs
  // on the same lanes as it would have.
  std::vector<char> have(tasks.size(), 0);
  for (const std::string& record : options.completed) DecodeRuns(record, suite, tasks, &results, &have);
  std::vector<char> item_done(items.size(), 0);
  long already = 0;
  for (std::size_t i = 0; i < items.size(); ++i) {
    item_done[i] =
        std::all_of(have.begin() + static_cast<std::ptrdiff_t>(items[i].first),
                    have.begin() + static_cast<std::ptrdiff_t>(items[i].last), [](char c) { return c; });
    if (item_done[i]) already += static_cast<long>(items[i].last - items[i].first);
  }
  auto stopped = [&] { return options.stop != nullptr && options.stop->load(); };

  // Workers take items in order from a shared counter; each result has its own slot, so the outcome
  // does not depend on which thread ran what.
  std::atomic<std::size_t> next{0};
  std::atomic<bool> cancel{false};
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::size_t> finished;  // items run and not yet handed to the checkpoint
  std::exception_ptr worker_error;
  const int nthreads = std::max(1, std::min<int>(options.threads, static_cast<int>(items.size())));
  int running = nthreads;
  auto work = [&] {
    for (;;) {
      if (cancel.load() || stopped()) break;
      const std::size_t i = next.fetch_add(1);
      if (i >= items.size()) break;
      if (item_done[i]) continue;
      const Item& item = items[i];
      try {
        if (item.last - item.first == 1) {
          RunTask(suite, p, spec, tasks[item.first], options.keep_logs, options.log_period_s,
                  &results[item.first]);
        } else {
          RunFamilyBatch(suite, p, spec, tasks, item.first, item.last, options.keep_logs,
                         options.log_period_s, &results);
        }
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!worker_error) worker_error = std::current_exception();
        cancel = true;
      }
      // A run that ends after a stop request is abandoned: the signal may have reached an --exec or
      // --python controller's process too, which would make the run fail for no fault of its own.
      if (stopped()) break;
      {
        std::lock_guard lock(mutex);
        finished.push_back(i);
      }
      cv.notify_one();
    }
    {
      std::lock_guard lock(mutex);
      --running;
    }
    cv.notify_one();
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < nthreads; ++i) pool.emplace_back(work);
  // The calling thread hands finished items to the checkpoint and reports progress, so neither
  // callback runs concurrently.
  std::exception_ptr progress_error;
  long done = already;
  {
    std::unique_lock lock(mutex);
    while (running > 0 || !finished.empty()) {
      cv.wait(lock, [&] { return !finished.empty() || running == 0; });
      std::vector<std::size_t> batch;
      batch.swap(finished);
      if (batch.empty() || cancel.load()) continue;
      lock.unlock();
      try {
        for (std::size_t i : batch) {
          if (options.checkpoint)
            options.checkpoint(EncodeRuns(suite, tasks, results, items[i].first, items[i].last));
          const long before = done;
          done += static_cast<long>(items[i].last - items[i].first);
          // One call per run, as before checkpoints existed.
          for (long d = before + 1; d <= done && options.progress; ++d)
            options.progress(d, static_cast<long>(tasks.size()));
        }
      } catch (...) {
        progress_error = std::current_exception();
        cancel = true;
      }
      lock.lock();
    }
  }
  for (std::thread& t : pool) t.join();
  if (progress_error) std::rethrow_exception(progress_error);
  if (worker_error) std::rethrow_exception(worker_error);
  if (done < static_cast<long>(tasks.size())) {
    throw Cancelled(fmt::format("the suite was stopped after {} of {} runs", done, tasks.size()));
  }

  SuiteResult out;
  Scorecard& card = out.scorecard;
  card.suite = suite.name;
  card.suite_version = suite.version;
  card.suite_hash = suite.content_hash;
  card.rovbench_version = ROVBENCH_VERSION;
  card.controller = identity;
  out.timing.threads = options.threads;
  double weighted = 0.0, weights = 0.0;
  for (int i = 0; i < static_cast<int>(suite.scenarios.size()); ++i) {
    const SuiteScenario& s = suite.scenarios[static_cast<std::size_t>(i)];
    ScenarioScore sc;
    sc.name = s.name;
    sc.weight = s.weight;
    sc.p95 = NaNMetrics();
    SuiteRunLog log;
    log.scenario = s.name;
    log.task = s.description;
    double wall = 0.0;
    std::vector<const TaskResult*> runs;
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      if (tasks[k].scenario != i) continue;
      wall += results[k].wall_s;
      if (tasks[k].baseline) {
        if (results[k].log.samples() > 0) log.baseline = std::move(results[k].log);
        continue;
      }
      runs.push_back(&results[k]);
      if (tasks[k].sample <= 0) {
        log.run = std::move(results[k].log);
      } else {
        log.more_samples.push_back(std::move(results[k].log));
      }
    }
    if (!s.family) {
      const TaskResult& r = *runs.front();
      sc.metrics = r.metrics;
      sc.success = r.ok && r.criterion.empty();
      sc.succeeded = sc.success ? 1 : 0;
      sc.success_rate = sc.success ? 1.0 : 0.0;
      sc.failure = !r.ok ? r.reason : r.criterion;
      sc.score = sc.success ? 100.0 * MeanScore(s, sc.metrics) : 0.0;
    } else {
      sc.samples = s.family->samples;
      std::string first_failure;
      std::vector<std::vector<double>> values(kSuiteMetricCount);
      for (std::size_t k = 0; k < runs.size(); ++k) {
        const TaskResult& r = *runs[k];
        if (r.ok && r.criterion.empty()) {
          ++sc.succeeded;
          for (int m = 0; m < kSuiteMetricCount; ++m)
            values[static_cast<std::size_t>(m)].push_back(r.metrics[static_cast<std::size_t>(m)]);
        } else if (first_failure.empty()) {
          first_failure = !r.ok ? r.reason : fmt::format("sample {}: {}", k, r.criterion);
        }
      }
      sc.success_rate = static_cast<double>(sc.succeeded) / sc.samples;
      sc.metrics = NaNMetrics();
      for (int m = 0; m < kSuiteMetricCount && sc.succeeded > 0; ++m) {
        std::vector<double>& v = values[static_cast<std::size_t>(m)];
        std::sort(v.begin(), v.end());
        sc.metrics[static_cast<std::size_t>(m)] = Quantile(v, 0.5);
        sc.p95[static_cast<std::size_t>(m)] = Quantile(v, 0.95);
      }
      sc.success = sc.success_rate >= s.family->min_success_rate;
      if (!sc.success) {
        sc.failure =
            fmt::format("success rate {:.3g} < {:.3g}{}", sc.success_rate, s.family->min_success_rate,
                        first_failure.empty() ? "" : " (first: " + first_failure + ")");
      }
      double sum = 0.0;
      for (const auto& [m, ref] : s.reference) {
        sum += 0.5 * (MetricScore(sc.metrics[static_cast<std::size_t>(m)], ref) +
                      MetricScore(sc.p95[static_cast<std::size_t>(m)], ref));
      }
      sc.score = sc.success ? 100.0 * sc.success_rate * sum / static_cast<double>(s.reference.size()) : 0.0;
    }
    weighted += s.weight * sc.score;
    weights += s.weight;
    card.scenarios.push_back(std::move(sc));
    out.timing.scenarios.emplace_back(s.name, wall);
    if (options.keep_logs) out.logs.push_back(std::move(log));
  }
  card.score = weighted / weights;
  out.timing.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace rovbench
