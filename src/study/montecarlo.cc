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

void RunSample(const Study& st, long index, Workspace* ws, SampleResult* out) {
  const MonteCarloOptions& o = st.options;
  out->index = index;
  out->seed = SampleSeed(o.seed, static_cast<std::uint64_t>(index));
  out->outcomes.assign(o.controllers.size(), ControllerOutcome{});
  std::mt19937_64 rng(out->seed);
  DrawnSample d = Draw(st.parameters, o.vehicle, o.scenario, rng);
  out->parameters = d.values;
  if (!d.rejection.empty()) {
    FailAll(out, d.rejection);
    return;
  }
  if (st.noisy) d.scenario.noise_seed = SampleSeed(out->seed, 0);
  // A drawn vehicle that fails ValidateVehicle (M no longer positive definite, say) fails the sample.
  std::unique_ptr<Model> plant;
  try {
    plant = std::make_unique<Model>(MakeModel(d.vehicle, "drawn vehicle"));
  } catch (const InputError& e) {
    FailAll(out, e.what());
    return;
  }
  const bool nominal_design = o.design == ControllerDesign::Nominal;
  const Model& design = nominal_design ? st.nominal : *plant;
  std::unique_ptr<Allocator> drawn_allocator;
  if (!nominal_design)
    drawn_allocator = std::make_unique<Allocator>(*plant, o.allocation, o.allocation_weights);
  const Allocator& allocator = nominal_design ? st.allocator : *drawn_allocator;
  for (std::size_t c = 0; c < o.controllers.size(); ++c) {
    ControllerOutcome& oc = out->outcomes[c];
    try {
      // A fresh controller per run rather than Reset(): a reset that missed some internal state
      // (a solver's warm start) would make a sample's result depend on which samples the same
      // worker ran before it, and so on the thread count (mpc-central's Reset keeps its QP warm
      // start). With the draw and the plant model, building a PID-P costs about 5 us.
      const std::unique_ptr<Controller> controller = MakeController(o.controllers[c], design);
      RunClosedLoop(*plant, *controller, allocator, d.scenario, &ws->log);
      const MetricValues v = RunMetrics(ws->log, d.scenario.control_period_s);
      const std::string bad = CheckMetrics(v);
      if (!bad.empty()) {
        oc.reason = bad;
        continue;
      }
      oc.ok = true;
      oc.metrics = v;
    } catch (const RunError& e) {
      oc.reason = e.what();
    } catch (const InputError& e) {
      oc.reason = e.what();  // e.g. a controller that cannot be built on a drawn vehicle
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
  // The definitions and the order of every floating-point operation are ComputeMetrics's
  // (src/control/metrics.cc): the trapezoidal sums run over k in the same order, each term formed
  // the same way, so the results are identical, not merely close. Only the storage differs: the
  // errors of sample k are used and dropped instead of kept in two 6 x N matrices.
  ClosedLoopMetrics m;
  const int N = r.samples();
  if (N == 0) return ExtractMetrics(m);
  const Vec6 target = r.reference.col(N - 1);
  const double t_end = r.t(N - 1);
  const Vec6 step = PoseError(target, Vec6(r.states.col(0).head<6>()));  // ef at k = 0
  std::array<double, 6> ss_sum{}, past{};
  std::array<int, 6> ss_count{}, last_outside{};
  last_outside.fill(-1);
  Vec6 e_prev = Vec6::Zero();
  double norm_prev = 0.0, norm2_prev = 0.0, position_ise = 0.0;
  for (int k = 0; k < N; ++k) {
    const Vec6 eta = r.states.col(k).head<6>();
    const Vec6 e = PoseError(Vec6(r.reference.col(k)), eta);
    const Vec6 ef = PoseError(target, eta);
    const double norm = e.head<3>().norm(), norm2 = e.head<3>().squaredNorm();
    const double tk = r.t(k);
    if (k > 0) {
      const double t0 = r.t(k - 1), dt = tk - t0;
      for (int i = 0; i < 6; ++i) {
        DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
        d.iae += 0.5 * (std::abs(e_prev(i)) + std::abs(e(i))) * dt;
        d.ise += 0.5 * (e_prev(i) * e_prev(i) + e(i) * e(i)) * dt;
        d.itae += 0.5 * (t0 * std::abs(e_prev(i)) + tk * std::abs(e(i))) * dt;
      }
      m.position_iae += 0.5 * (norm_prev + norm) * dt;
      position_ise += 0.5 * (norm2_prev + norm2) * dt;
    }
    for (int i = 0; i < 6; ++i) {
      const auto u = static_cast<std::size_t>(i);
      if (tk >= 0.9 * t_end) {
        ss_sum[u] += e(i);
        ++ss_count[u];
      }
      past[u] = std::max(past[u], -ef(i) * (step(i) > 0 ? 1.0 : -1.0));
      if (std::abs(ef(i)) > 0.02 * std::abs(step(i))) last_outside[u] = k;
    }
    if (k + 1 < N) {
      // Commands are held over [t_k, t_k + Ts): rectangle rule.
      const double dt = r.t(k + 1) - tk;
      m.effort_abs += r.commands.col(k).cwiseAbs().sum() * dt;
      m.effort_sq += r.commands.col(k).squaredNorm() * dt;
    }
    m.max_abs_roll = std::max(m.max_abs_roll, std::abs(r.states(3, k)));
    m.max_abs_pitch = std::max(m.max_abs_pitch, std::abs(r.states(4, k)));
    e_prev = e;
    norm_prev = norm;
    norm2_prev = norm2;
  }
  for (int i = 0; i < 6; ++i) {
    const auto u = static_cast<std::size_t>(i);
    DofMetrics& d = m.dof[u];
    d.error_2norm = std::sqrt(d.ise);
    d.steady_state_error = ss_count[u] > 0 ? ss_sum[u] / ss_count[u] : e_prev(i);
    d.has_step = std::abs(step(i)) > 1e-9;
    if (d.has_step) {
      d.overshoot_pct = 100.0 * past[u] / std::abs(step(i));
      d.settling_time_s = last_outside[u] < 0        ? 0.0
                          : last_outside[u] == N - 1 ? std::numeric_limits<double>::infinity()
                                                     : r.t(last_outside[u] + 1);
    }
  }
  m.position_error_2norm = std::sqrt(position_ise);
  m.position_error_final = e_prev.head<3>().norm();
  m.time_saturated_s = static_cast<double>(r.saturated_samples) * control_period_s;
  return ExtractMetrics(m);
}

void ValidateMonteCarloOptions(const MonteCarloOptions& o) {
  if (o.samples < 1) throw InputError(fmt::format("samples: must be >= 1, got {}", o.samples));
  if (o.threads < 1) throw InputError(fmt::format("threads: must be >= 1, got {}", o.threads));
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

  const int workers = static_cast<int>(std::min<long>(o.threads, std::max<long>(total, 1)));
  if (workers <= 1) {
    Workspace ws;
    for (long i = first; i < last; ++i) {
      RunSample(st, i, &ws, slot(i));
      if (progress) progress(i - first + 1, total);
    }
  } else {
    // Workers take the next index from a shared counter and write only their sample's slot, so
    // which thread runs a sample changes nothing in its result.
    std::atomic<long> next{first};
    std::atomic<bool> stop{false};
    std::mutex mutex;
    std::condition_variable changed;
    long done = 0;
    int running = workers;
    std::exception_ptr error;
    auto work = [&]() {
      try {
        Workspace ws;
        while (!stop.load(std::memory_order_relaxed)) {
          const long i = next.fetch_add(1);
          if (i >= last) break;
          RunSample(st, i, &ws, slot(i));
          {
            const std::lock_guard<std::mutex> lock(mutex);
            ++done;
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
    // The calling thread reports progress, so the callback never runs concurrently (and a
    // binding's callback runs on the thread that holds its interpreter).
    long reported = 0;
    try {
      std::unique_lock<std::mutex> lock(mutex);
      while (running > 0 || reported < done) {
        changed.wait(lock, [&] { return done > reported || running == 0; });
        const long now = done;
        if (now > reported && progress && !stop) {
          lock.unlock();
          progress(now, total);
          lock.lock();
        }
        reported = now;
      }
    } catch (...) {
      stop = true;
      for (std::thread& t : pool) t.join();
      throw;
    }
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

MonteCarloResult RunMonteCarlo(const MonteCarloOptions& o, const MonteCarloProgress& progress) {
  return RunMonteCarlo(o, 0, o.samples, progress);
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
