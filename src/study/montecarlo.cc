#include "rovbench/study/montecarlo.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "rovbench/common/errors.h"
#include "rovbench/control/controller.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/sim/batch_closed_loop.h"
#include "rovbench/sim/batch_plant.h"

namespace rovbench {

namespace {

// clang-format off
constexpr std::array<MetricInfo, kMonteCarloMetricCount> kMetrics{{
    {"x_iae", "m s"}, {"x_ise", "m^2 s"}, {"x_itae", "m s^2"}, {"x_error_2norm", "m s^0.5"},
    {"y_iae", "m s"}, {"y_ise", "m^2 s"}, {"y_itae", "m s^2"}, {"y_error_2norm", "m s^0.5"},
    {"z_iae", "m s"}, {"z_ise", "m^2 s"}, {"z_itae", "m s^2"}, {"z_error_2norm", "m s^0.5"},
    {"position_iae", "m s"}, {"position_error_2norm", "m s^0.5"}, {"position_error_final", "m"},
    {"x_settling_time_s", "s"}, {"y_settling_time_s", "s"}, {"z_settling_time_s", "s"},
    {"psi_settling_time_s", "s"},
    {"x_overshoot_pct", "%"}, {"y_overshoot_pct", "%"}, {"z_overshoot_pct", "%"},
    {"effort_abs", "V s"}, {"effort_sq", "V^2 s"}, {"time_saturated_s", "s"},
    {"max_abs_roll", "rad"}, {"max_abs_pitch", "rad"},
}};
// clang-format on
constexpr int kFirstSettling = 15, kLastSettling = 18;  // the columns that may be +inf
constexpr int kLastMaybeMissing = 21;                   // settling and overshoot may be missing

// What every sample shares, built once per call. Not movable: the allocator points at `nominal`.
struct Study {
  Study(const MonteCarloOptions& o, std::vector<ResolvedParameter> p)
      : options(o),
        parameters(std::move(p)),
        nominal(MakeModel(o.vehicle, "nominal vehicle")),
        allocator(nominal, o.allocation, o.allocation_weights),
        noisy(!o.scenario.noise_std.isZero(0.0)) {
    for (const ControllerSpec& s : o.controllers) labels.push_back(ControllerLabel(s));
  }
  Study(const Study&) = delete;
  Study& operator=(const Study&) = delete;

  const MonteCarloOptions& options;
  const std::vector<ResolvedParameter> parameters;
  const Model nominal;
  const Allocator allocator;  // stateless: shared by the workers (allocation.h)
  std::vector<std::string> labels;
  const bool noisy;
};

// Per worker: the run's log, reused from sample to sample (a fresh 300 s log is 8.9 MB, whose
// first-touch page faults cost as much as the simulation).
struct Workspace {
  ClosedLoopResult log;
};

void FailAll(SampleResult* out, const std::string& reason) {
  for (ControllerOutcome& o : out->outcomes) {
    o.ok = false;
    o.reason = reason;
    o.metrics = MissingMetrics();
  }
}

// Why the metrics are unusable, or "" (a NaN would be read as "missing" downstream).
std::string CheckMetrics(const MetricValues& v) {
  for (int i = 0; i < kMonteCarloMetricCount; ++i) {
    const double x = v[static_cast<std::size_t>(i)];
    const bool may_be_missing = i >= kFirstSettling && i <= kLastMaybeMissing;
    const bool may_be_inf = i >= kFirstSettling && i <= kLastSettling;
    if (std::isnan(x) && !may_be_missing) return fmt::format("metric {} is not a number", kMetrics[i].name);
    if (std::isinf(x) && !(may_be_inf && x > 0)) return fmt::format("metric {} is {}", kMetrics[i].name, x);
  }
  return "";
}

// One sample's draw: the vehicle in the water, the scenario, the design model and its allocator.
struct Prepared {
  DrawnSample d;
  std::unique_ptr<Model> plant;
  std::unique_ptr<Allocator> drawn_allocator;
  const Model* design = nullptr;
  const Allocator* allocator = nullptr;
};

// Draws sample `index` into `out` (index, seed, parameters, one outcome per controller) and `p`;
// false when the sample failed as a whole (a rejected draw, an invalid drawn vehicle), recorded.
bool Prepare(const Study& st, long index, SampleResult* out, Prepared* p) {
  const MonteCarloOptions& o = st.options;
  out->index = index;
  out->seed = SampleSeed(o.seed, static_cast<std::uint64_t>(index));
  out->outcomes.assign(o.controllers.size(), ControllerOutcome{});
  std::mt19937_64 rng(out->seed);
  p->d = Draw(st.parameters, o.vehicle, o.scenario, rng);
  out->parameters = p->d.values;
  if (!p->d.rejection.empty()) {
    FailAll(out, p->d.rejection);
    return false;
  }
  if (st.noisy) p->d.scenario.noise_seed = SampleSeed(out->seed, 0);
  // A drawn vehicle that fails ValidateVehicle (M no longer positive definite, say) fails the sample.
  try {
    p->plant = std::make_unique<Model>(MakeModel(p->d.vehicle, "drawn vehicle"));
  } catch (const InputError& e) {
    FailAll(out, e.what());
    return false;
  }
  const bool nominal_design = o.design == ControllerDesign::Nominal;
  p->design = nominal_design ? &st.nominal : p->plant.get();
  if (!nominal_design)
    p->drawn_allocator = std::make_unique<Allocator>(*p->plant, o.allocation, o.allocation_weights);
  p->allocator = nominal_design ? &st.allocator : p->drawn_allocator.get();
  return true;
}

// The outcome of an ok run's metrics (a NaN would be read as "missing" downstream).
void Record(const MetricValues& v, ControllerOutcome* oc) {
  const std::string bad = CheckMetrics(v);
  if (!bad.empty()) {
    oc->reason = bad;
    return;
  }
  oc->ok = true;
  oc->metrics = v;
}

// Controller c on a prepared sample, by the scalar closed loop.
void RunScalar(const Study& st, const Prepared& p, std::size_t c, Workspace* ws, ControllerOutcome* oc) {
  try {
    // A fresh controller per run rather than Reset(): a reset that missed some internal state
    // (a solver's warm start) would make a sample's result depend on which samples the same
    // worker ran before it, and so on the thread count (mpc-central's Reset keeps its QP warm
    // start). With the draw and the plant model, building a PID-P costs about 5 us.
    const std::unique_ptr<Controller> controller = MakeController(st.options.controllers[c], *p.design);
    RunClosedLoop(*p.plant, *controller, *p.allocator, p.d.scenario, &ws->log);
    Record(RunMetrics(ws->log, p.d.scenario.control_period_s), oc);
  } catch (const RunError& e) {
    oc->reason = e.what();
  } catch (const InputError& e) {
    oc->reason = e.what();  // e.g. a controller that cannot be built on a drawn vehicle
  }
}

void RunSample(const Study& st, long index, Workspace* ws, SampleResult* out) {
  Prepared p;
  if (!Prepare(st, index, out, &p)) return;
  for (std::size_t c = 0; c < st.options.controllers.size(); ++c) RunScalar(st, p, c, ws, &out->outcomes[c]);
}

// Samples [first, last) on the batched closed loop (sim/batch_closed_loop.h), one batch per
// controller; a sample whose draw does not batch (thruster faults, a tether, a varying current,
// noise) runs on the scalar loop. Each lane's result does not depend on the batch, so the study's
// results are the same bit for bit for any batch size and thread count.
void RunBatch(const Study& st, long first, long last, Workspace* ws, SampleResult* out) {
  const MonteCarloOptions& o = st.options;
  const auto count = static_cast<std::size_t>(last - first);
  std::vector<Prepared> prepared(count);
  std::vector<char> ready(count, 0), batchable(count, 0);
  for (std::size_t s = 0; s < count; ++s) {
    ready[s] = Prepare(st, first + static_cast<long>(s), &out[s], &prepared[s]) ? 1 : 0;
    if (ready[s]) {
      const Prepared& p = prepared[s];
      std::string why = UnbatchableScenario(p.d.scenario);
      if (why.empty()) why = UnbatchableOption(*p.plant, p.d.scenario.environment);
      batchable[s] = why.empty();
      out[s].on_lanes = batchable[s] != 0;
      out[s].not_batched = why;
    }
  }
  for (std::size_t c = 0; c < o.controllers.size(); ++c) {
    std::vector<std::unique_ptr<Controller>> controllers;
    std::vector<BatchLane> lanes;
    std::vector<std::size_t> which;
    for (std::size_t s = 0; s < count; ++s) {
      if (!ready[s]) continue;
      if (!batchable[s]) {
        RunScalar(st, prepared[s], c, ws, &out[s].outcomes[c]);
        continue;
      }
      const Prepared& p = prepared[s];
      try {
        controllers.push_back(MakeController(o.controllers[c], *p.design));
      } catch (const InputError& e) {
        out[s].outcomes[c].reason = e.what();
        continue;
      }
      lanes.push_back({p.plant.get(), controllers.back().get(), p.allocator, p.d.scenario.environment,
                       p.d.scenario.initial_state});
      which.push_back(s);
    }
    if (lanes.empty()) continue;
    std::vector<BatchLaneResult> results;
    try {
      results = RunBatchClosedLoop(o.scenario, lanes);
    } catch (const InputError&) {
      // A lane the batch refuses (an environment a draw made invalid): each on the scalar loop,
      // which records the reason against its own sample.
      for (std::size_t s : which) RunScalar(st, prepared[s], c, ws, &out[s].outcomes[c]);
      continue;
    }
    for (std::size_t l = 0; l < which.size(); ++l) {
      ControllerOutcome& oc = out[which[l]].outcomes[c];
      if (results[l].ok) {
        Record(ExtractMetrics(results[l].metrics), &oc);
      } else {
        oc.reason = results[l].reason;
      }
    }
  }
}

}  // namespace

const std::array<MetricInfo, kMonteCarloMetricCount>& MonteCarloMetrics() { return kMetrics; }

MetricValues ExtractMetrics(const ClosedLoopMetrics& m) {
  MetricValues v;
  std::size_t k = 0;
  for (int i = 0; i < 3; ++i) {
    const DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
    v[k++] = d.iae;
    v[k++] = d.ise;
    v[k++] = d.itae;
    v[k++] = d.error_2norm;
  }
  v[k++] = m.position_iae;
  v[k++] = m.position_error_2norm;
  v[k++] = m.position_error_final;
  for (int i : {0, 1, 2, 5}) {
    const DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
    v[k++] = d.has_step ? d.settling_time_s : kMissing;
  }
  for (int i = 0; i < 3; ++i) {
    const DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
    v[k++] = d.has_step ? d.overshoot_pct : kMissing;
  }
  v[k++] = m.effort_abs;
  v[k++] = m.effort_sq;
  v[k++] = m.time_saturated_s;
  v[k++] = m.max_abs_roll;
  v[k++] = m.max_abs_pitch;
  return v;
}

MetricValues RunMetrics(const ClosedLoopResult& r, double control_period_s) {
  // MetricStream (sim/metrics.h) forms every term and sum as ComputeMetrics does, in the same order,
  // so the results are identical, not merely close; it keeps the errors of one sample instead of two
  // 6 x N matrices.
  const int N = r.samples();
  if (N == 0) return ExtractMetrics(ClosedLoopMetrics{});
  MetricStream stream(r.reference.col(N - 1), r.t(N - 1));
  VecX u(r.commands.rows());
  for (int k = 0; k < N; ++k) {
    u = r.commands.col(k);
    stream.Add(r.t(k), r.states.col(k).head<6>(), r.reference.col(k), u);
  }
  return ExtractMetrics(stream.Finish(r.saturated_samples, control_period_s));
}

void ValidateMonteCarloOptions(const MonteCarloOptions& o) {
  if (o.samples < 1) throw InputError(fmt::format("samples: must be >= 1, got {}", o.samples));
  if (o.threads < 1) throw InputError(fmt::format("threads: must be >= 1, got {}", o.threads));
  if (o.batch < kBatchOff)
    throw InputError(fmt::format("batch: must be a lane count >= 1, 0 (auto) or -1 (off), got {}", o.batch));
  if (o.controllers.empty()) throw InputError("controllers: name at least one controller");
  std::vector<std::string> labels;
  for (const ControllerSpec& s : o.controllers) {
    const std::string label = ControllerLabel(s);
    if (std::find(labels.begin(), labels.end(), label) != labels.end()) {
      throw InputError(fmt::format("controllers: '{}' is listed twice (give each a distinct label)", label));
    }
    labels.push_back(label);
  }
  const Model nominal = MakeModel(o.vehicle, "nominal vehicle");
  ValidateClosedLoopScenario(o.scenario, "scenario");
  ResolveUncertainty(o.uncertainty, o.vehicle, o.scenario);
  const Allocator allocator(nominal, o.allocation, o.allocation_weights);
  // Building each controller once checks its type, preset and gains before any sample runs.
  for (const ControllerSpec& s : o.controllers) MakeController(s, nominal);
}

long BatchSize(const MonteCarloOptions& o, long total) {
  if (o.batch == kBatchOff) return 1;
  if (o.batch > 0) return o.batch;
  // Auto: at least four chunks per thread for balance, a multiple of 8 (an AVX-512 register) from 8
  // to 64 lanes (a batch of 64 keeps its parameters, ~200 KB, in the core's L2 cache).
  const long per = (total + 4L * o.threads - 1) / (4L * o.threads);
  return std::clamp((per + 7) / 8 * 8, 8L, 64L);
}

MonteCarloResult RunMonteCarlo(const MonteCarloOptions& o, long first, long last,
                               const MonteCarloProgress& progress) {
  ValidateMonteCarloOptions(o);
  if (first < 0 || first > last || last > o.samples) {
    throw InputError(
        fmt::format("sample range [{}, {}) is not within [0, {}) (samples)", first, last, o.samples));
  }
  const auto wall0 = std::chrono::steady_clock::now();
  const Study st(o, ResolveUncertainty(o.uncertainty, o.vehicle, o.scenario));
  MonteCarloResult result;
  result.first = first;
  result.last = last;
  result.controllers = st.labels;
  result.parameters = st.parameters;
  const long total = last - first;
  result.samples.resize(static_cast<std::size_t>(total));
  auto slot = [&](long i) { return &result.samples[static_cast<std::size_t>(i - first)]; };

  // Samples of a checkpoint take their slots and are not run again. A sample's result depends only
  // on the options and its index, so the study's result does not depend on which samples came
  // from the checkpoint.
  std::vector<char> have(static_cast<std::size_t>(total), 0);
  for (const SampleResult& c : o.completed) {
    if (c.index < first || c.index >= last || have[static_cast<std::size_t>(c.index - first)] != 0 ||
        c.seed != SampleSeed(o.seed, static_cast<std::uint64_t>(c.index)) ||
        c.outcomes.size() != o.controllers.size() || c.parameters.size() != st.parameters.size()) {
      throw InputError(fmt::format(
          "completed sample {}: not a sample of this study (its range, seed, controllers or parameters "
          "differ, or it is given twice)",
          c.index));
    }
    have[static_cast<std::size_t>(c.index - first)] = 1;
    *slot(c.index) = c;
  }
  const long already = static_cast<long>(o.completed.size());
  auto stopped = [&] { return o.stop != nullptr && o.stop->load(); };

  const long chunk = BatchSize(o, total);
  // The samples of [i, min(i + chunk, last)) still to run: one at a time on the scalar loop, or
  // each consecutive run of them as one batch. Returns them, for the checkpoint.
  auto run_chunk = [&](long i, Workspace* ws) {
    const long end = std::min(last, i + chunk);
    std::vector<const SampleResult*> ran;
    for (long a = i; a < end;) {
      if (have[static_cast<std::size_t>(a - first)] != 0) {
        ++a;
        continue;
      }
      long b = a;
      while (b < end && have[static_cast<std::size_t>(b - first)] == 0) ++b;
      if (o.batch == kBatchOff) {
        for (long j = a; j < b; ++j) RunSample(st, j, ws, slot(j));
      } else {
        RunBatch(st, a, b, ws, slot(a));
      }
      for (long j = a; j < b; ++j) ran.push_back(slot(j));
      a = b;
    }
    return ran;
  };
  const long chunks = (total + chunk - 1) / chunk;
  const int workers = static_cast<int>(std::min<long>(o.threads, std::max<long>(chunks, 1)));
  long done = already;  // samples in their slots and handed to the checkpoint
  if (workers <= 1) {
    Workspace ws;
    for (long i = first; i < last && !stopped(); i += chunk) {
      const std::vector<const SampleResult*> ran = run_chunk(i, &ws);
      if (ran.empty()) continue;
      if (stopped()) break;  // abandoned: it may have met the signal
      if (o.checkpoint) o.checkpoint(ran);
      done += static_cast<long>(ran.size());
      if (progress) progress(done, total);
    }
  } else {
    // Workers take the next chunk from a shared counter and write only its samples' slots, so
    // which thread runs a sample changes nothing in its result.
    std::atomic<long> next{first};
    std::atomic<bool> stop{false};
    std::mutex mutex;
    std::condition_variable changed;
    std::vector<std::vector<const SampleResult*>> finished;  // chunks not yet handed to the checkpoint
    int running = workers;
    std::exception_ptr error;
    auto work = [&]() {
      try {
        Workspace ws;
        while (!stop.load(std::memory_order_relaxed) && !stopped()) {
          const long i = next.fetch_add(chunk);
          if (i >= last) break;
          std::vector<const SampleResult*> ran = run_chunk(i, &ws);
          if (ran.empty()) continue;
          if (stopped()) break;  // abandoned: it may have met the signal
          {
            const std::lock_guard<std::mutex> lock(mutex);
            finished.push_back(std::move(ran));
          }
          changed.notify_one();
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
      {
        const std::lock_guard<std::mutex> lock(mutex);
        --running;
      }
      changed.notify_one();
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(workers));
    for (int w = 0; w < workers; ++w) pool.emplace_back(work);
    // The calling thread runs the checkpoint and reports progress, so neither callback runs
    // concurrently (and a binding's callback runs on the thread that holds its interpreter).
    try {
      std::unique_lock<std::mutex> lock(mutex);
      while (running > 0 || !finished.empty()) {
        changed.wait(lock, [&] { return !finished.empty() || running == 0; });
        std::vector<std::vector<const SampleResult*>> batch;
        batch.swap(finished);
        long now = done;
        for (const auto& ran : batch) now += static_cast<long>(ran.size());
        if (batch.empty() || stop) continue;
        lock.unlock();
        if (o.checkpoint) {
          for (const auto& ran : batch) o.checkpoint(ran);
        }
        if (progress) progress(now, total);
        lock.lock();
        done = now;
      }
    } catch (...) {
      stop = true;
      for (std::thread& t : pool) t.join();
      throw;
    }
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  }
  if (done < total) {
    // Only a stop leaves samples unrun (an error was rethrown above).
    throw Cancelled(fmt::format("the study was stopped after {} of {} samples", done, total));
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

MonteCarloResult RunMonteCarlo(const MonteCarloOptions& o, const MonteCarloProgress& progress) {
  return RunMonteCarlo(o, 0, o.samples, progress);
}

std::string EncodeSamples(const std::vector<const SampleResult*>& samples) {
  RecordWriter w;
  w.U64(samples.size());
  for (const SampleResult* s : samples) {
    w.I64(s->index);
    w.U64(s->seed);
    w.U64(s->parameters.size());
    w.Doubles(s->parameters.data(), s->parameters.size());
    w.U64(s->outcomes.size());
    for (const ControllerOutcome& oc : s->outcomes) {
      w.Bool(oc.ok);
      w.Str(oc.reason);
      w.Doubles(oc.metrics.data(), oc.metrics.size());
    }
    // How it ran is not a result, but the command's closing line reports it.
    w.Bool(s->on_lanes);
    w.Str(s->not_batched);
  }
  return w.bytes();
}

std::vector<SampleResult> DecodeSamples(const std::string& record, const std::string& source) {
  RecordReader r(record, source);
  const std::uint64_t n = r.U64();
  if (n > record.size()) r.Fail();
  std::vector<SampleResult> out(static_cast<std::size_t>(n));
  for (SampleResult& s : out) {
    s.index = static_cast<long>(r.I64());
    s.seed = r.U64();
    const std::uint64_t np = r.U64();
    if (np > record.size()) r.Fail();
    s.parameters.resize(static_cast<std::size_t>(np));
    r.Doubles(s.parameters.data(), s.parameters.size());
    const std::uint64_t nc = r.U64();
    if (nc > record.size()) r.Fail();
    s.outcomes.resize(static_cast<std::size_t>(nc));
    for (ControllerOutcome& oc : s.outcomes) {
      oc.ok = r.Bool();
      oc.reason = r.Str();
      r.Doubles(oc.metrics.data(), oc.metrics.size());
    }
    s.on_lanes = r.Bool();
    s.not_batched = r.Str();
  }
  if (!r.AtEnd()) r.Fail();
  return out;
}

MonteCarloResult ConcatenateResults(const std::vector<MonteCarloResult>& parts) {
  if (parts.empty()) throw InputError("ConcatenateResults: no parts");
  std::vector<const MonteCarloResult*> sorted;
  for (const MonteCarloResult& p : parts) sorted.push_back(&p);
  std::sort(sorted.begin(), sorted.end(),
            [](const MonteCarloResult* a, const MonteCarloResult* b) { return a->first < b->first; });
  MonteCarloResult out;
  out.first = sorted.front()->first;
  out.last = out.first;
  out.controllers = sorted.front()->controllers;
  out.parameters = sorted.front()->parameters;
  for (const MonteCarloResult* p : sorted) {
    if (p->first != out.last) {
      throw InputError(
          fmt::format("ConcatenateResults: the parts leave a gap or overlap at sample {} (next part "
                      "starts at {})",
                      out.last, p->first));
    }
    if (p->controllers != out.controllers)
      throw InputError("ConcatenateResults: the parts ran other controllers");
    const bool same_parameters =
        p->parameters.size() == out.parameters.size() &&
        std::equal(p->parameters.begin(), p->parameters.end(), out.parameters.begin(),
                   [](const ResolvedParameter& a, const ResolvedParameter& b) { return a.name == b.name; });
    if (!same_parameters) throw InputError("ConcatenateResults: the parts drew other parameters");
    if (static_cast<long>(p->samples.size()) != p->last - p->first) {
      throw InputError(fmt::format("ConcatenateResults: part [{}, {}) holds {} samples", p->first, p->last,
                                   p->samples.size()));
    }
    out.samples.insert(out.samples.end(), p->samples.begin(), p->samples.end());
    out.last = p->last;
    out.wall_time_s += p->wall_time_s;
  }
  return out;
}

double Quantile(const std::vector<double>& x, double p) {
  if (!(p >= 0.0 && p <= 1.0))
    throw std::invalid_argument(fmt::format("Quantile: p = {} is not in [0, 1]", p));
  if (x.empty()) return kMissing;
  const double h = static_cast<double>(x.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const double frac = h - static_cast<double>(lo);
  if (frac == 0.0 || lo + 1 >= x.size()) return x[lo];
  const double a = x[lo], b = x[lo + 1];
  // a + frac (b - a) would give inf - inf = NaN for two infinite neighbours, and 0 * inf where the
  // weight is 0 (handled above).
  if (a == b) return a;
  if (std::isinf(b) && !std::isinf(a)) return b;
  if (std::isinf(a) && !std::isinf(b)) return a;
  return a + frac * (b - a);
}

MonteCarloSummary Summarize(const MonteCarloResult& r) {
  MonteCarloSummary s;
  s.samples = static_cast<long>(r.samples.size());
  for (std::size_t c = 0; c < r.controllers.size(); ++c) {
    ControllerSummary cs;
    cs.label = r.controllers[c];
    std::array<std::vector<double>, kMonteCarloMetricCount> values;
    for (const SampleResult& sample : r.samples) {
      const ControllerOutcome& o = sample.outcomes[c];
      if (!o.ok) {
        ++cs.failed;
        continue;
      }
      ++cs.ok;
      for (std::size_t m = 0; m < values.size(); ++m) {
        if (!std::isnan(o.metrics[m])) values[m].push_back(o.metrics[m]);
      }
    }
    for (std::size_t m = 0; m < values.size(); ++m) {
      std::vector<double>& v = values[m];
      std::sort(v.begin(), v.end());
      MetricSummary& ms = cs.metrics[m];
      ms.count = static_cast<long>(v.size());
      ms.q05 = Quantile(v, 0.05);
      ms.q25 = Quantile(v, 0.25);
      ms.median = Quantile(v, 0.5);
      ms.q75 = Quantile(v, 0.75);
      ms.q95 = Quantile(v, 0.95);
    }
    s.controllers.push_back(std::move(cs));
  }
  return s;
}

}  // namespace rovbench
