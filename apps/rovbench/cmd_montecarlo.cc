// rovbench montecarlo: a robustness study. Each sample draws a vehicle (and current, initial state)
// from an uncertainty description, runs every controller on it and records the metrics; the summary
// gives median and 5 % / 95 % quantiles per controller, with box plots (docs/montecarlo.md).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.h"
#include "closed_loop_setup.h"
#include "commands.h"
#include "external_flags.h"
#include "interrupt.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/io/uncertainty_yaml.h"
#include "rovbench/report/montecarlo_report.h"
#include "rovbench/sim/batch_plant.h"
#include "rovbench/study/montecarlo.h"

namespace rovbench::cli {

namespace {

struct MonteCarloFlags {
  ClosedLoopFlags loop;
  ExternalFlags external;
  std::string uncertainty, controllers, out, design = "nominal";
  long samples = 100;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string seed = "1";  // text: CLI11 would wrap "-1" around to 2^64 - 1
  std::string batch = "auto";
  bool quiet = false, resume = false;
  const CLI::App* cmd = nullptr;  // for the journal's key
};

// --batch auto|off|B.
long ParseBatch(const std::string& text) {
  if (text == "auto") return kBatchAuto;
  if (text == "off") return kBatchOff;
  long v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end || v < 1 || v > 1000000) {
    throw InputError(fmt::format("--batch: '{}' is not auto, off or a lane count from 1 to 1000000", text));
  }
  return v;
}

// A decimal integer in [0, 2^64).
std::uint64_t ParseSeed(const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw InputError(fmt::format("--seed: '{}' is not an integer from 0 to 18446744073709551615", text));
  }
  return v;
}

// `[#####.....] 512/1000 samples, 12.3 s, eta 11.0 s` on one terminal line, redrawn at most ten
// times a second (and at the end).
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(Clock::now()), last_(start_) {}
  void Update(long done, long total) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const double frac = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const int filled = static_cast<int>(frac * kWidth);
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const std::string eta = done > 0 ? fmt::format(", eta {:.1f} s", elapsed / static_cast<double>(done) *
                                                                         static_cast<double>(total - done))
                                     : "";
    fmt::print(stderr, "\r[{}{}] {}/{} samples, {:.1f} s{}   ",
               std::string(static_cast<std::size_t>(filled), '#'),
               std::string(static_cast<std::size_t>(kWidth - filled), '.'), done, total, elapsed, eta);
    drawn_ = done < total;
    if (!drawn_) fmt::print(stderr, "\n");
    std::fflush(stderr);
  }
  /// Ends a bar left unfinished by a failing run, so that the error message starts its own line.
  void Abandon() {
    if (drawn_) fmt::print(stderr, "\n");
    drawn_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  bool drawn_ = false;  // a bar is on the line
  Clock::time_point start_, last_;
};

int Run(const MonteCarloFlags& f) {
  if (f.resume && f.out.empty()) throw InputError("--resume: needs --out (the journal is kept there)");
  const std::uint64_t seed = ParseSeed(f.seed);
  const long batch = ParseBatch(f.batch);
  if (f.samples < 1) throw InputError(fmt::format("--samples: must be >= 1, got {}", f.samples));
  if (f.threads < 1) throw InputError(fmt::format("--threads: must be >= 1, got {}", f.threads));
  if (f.design != "nominal" && f.design != "drawn") {
    throw InputError(fmt::format("--design: unknown '{}' (expected nominal or drawn)", f.design));
  }
  if (!f.out.empty() && std::filesystem::exists(f.out) && !std::filesystem::is_directory(f.out)) {
    throw InputError(fmt::format("--out: '{}' exists and is not a directory", f.out));
  }
  const auto setup = BuildClosedLoopSetup(f.loop);
  const ControlScenario& file = setup->file;

  MonteCarloOptions o;
  o.samples = f.samples;
  o.threads = f.threads;
  o.batch = batch;
  o.seed = seed;
  o.allocation = file.allocation;
  o.allocation_weights = file.allocation_weights;
  o.vehicle = setup->model.vehicle;
  o.scenario = file.scenario;
  o.design = f.design == "drawn" ? ControllerDesign::Drawn : ControllerDesign::Nominal;
  if (!f.uncertainty.empty()) o.uncertainty = LoadUncertainty(f.uncertainty);
  // Plugins first: --controllers may name their types.
  const std::optional<ControllerSpec> external = LoadExternal(f.external);
  // The controllers: --controllers, else the scenario's list, else the tuned PID-P (unless an
  // --exec or --python controller is given: it joins the list, or is the study's only one).
  o.controllers.clear();
  if (!f.controllers.empty()) {
    for (const std::string& name : SplitNames(f.controllers, "--controllers")) {
      try {
        o.controllers.push_back(ResolveController(file, name, ""));
      } catch (const InputError& e) {
        // ResolveController speaks of `control`'s --controller/--preset.
        const std::string what = e.what(), prefix = "--controller/--preset: ";
        throw InputError("--controllers: " +
                         (what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what));
      }
    }
  } else if (!file.controllers.empty()) {
    o.controllers = file.controllers;
  } else if (!external) {
    o.controllers.push_back(ControllerSpec{});
  }
  if (external) o.controllers.push_back(*external);
  std::vector<std::string> labels;
  for (const ControllerSpec& s : o.controllers) {
    const std::string label = ControllerLabel(s);
    if (std::find(labels.begin(), labels.end(), label) != labels.end()) {
      throw InputError(fmt::format("--controllers: '{}' is listed twice", label));
    }
    labels.push_back(label);
  }
  // Every check (the uncertainty against the vehicle, the controllers' gains) before minutes of runs.
  ValidateMonteCarloOptions(o);

  // SIGINT and SIGTERM stop the study cleanly; with --out, the samples done so far are in the
  // journal, which --resume continues (docs/montecarlo.md#interrupting-and-resuming).
  const StopOnSignals signals;
  o.stop = signals.flag();
  std::unique_ptr<OutputJournal> journal;
  long kept = 0;  // samples in the journal
  if (!f.out.empty()) {
    journal = std::make_unique<OutputJournal>(
        f.out, "montecarlo.journal",
        KeyFromFlags(f.cmd, {"--threads", "--quiet", "--resume"},
                     {"--vehicle", "--scenario", "--uncertainty", "--plugin", "--python"}),
        f.resume);
    for (const std::string& record : journal->records()) {
      for (SampleResult& s : DecodeSamples(record, journal->path())) o.completed.push_back(std::move(s));
    }
    kept = static_cast<long>(o.completed.size());
    o.checkpoint = [&](const std::vector<const SampleResult*>& samples) {
      journal->Append(EncodeSamples(samples));
      kept += static_cast<long>(samples.size());
    };
  }

  ProgressBar bar(!f.quiet && ::isatty(STDERR_FILENO) == 1);
  MonteCarloResult r;
  try {
    r = RunMonteCarlo(o, [&](long done, long total) { bar.Update(done, total); });
  } catch (const Cancelled&) {
    bar.Abandon();
    if (journal && journal->open()) {
      fmt::print(stderr,
                 "rovbench: interrupted by {}: {} of {} samples done, kept in {}; the same command with "
                 "--resume continues\n",
                 signals.name(), kept, f.samples, journal->path());
    } else {
      fmt::print(stderr, "rovbench: interrupted by {} before any sample completed: nothing written\n",
                 signals.name());
    }
    return signals.exit_status();
  } catch (...) {
    bar.Abandon();
    throw;
  }
  const MonteCarloSummary s = Summarize(r);
  const std::string title = fmt::format("Monte Carlo, {} samples (seed {}): {} on {}", f.samples, seed,
                                        setup->task, o.vehicle.name);
  std::vector<std::string> drawn;
  for (const ResolvedParameter& p : r.parameters) drawn.push_back(p.name);
  const Vec3 c = o.scenario.environment.current_ned_m_s;
  const std::string description = fmt::format(
      "- vehicle: {} ({})\n- task: {}; current N {:g}, E {:g}, D {:g} m/s; {} allocation; {:g} s at {:g} Hz\n"
      "- uncertainty: {}; {} parameters: {}\n- controllers designed on the {} vehicle\n"
      "- seed {}: sample i draws from std::mt19937_64(SampleSeed({}, i)) (SplitMix64, docs/montecarlo.md)",
      o.vehicle.name, setup->vehicle_source, setup->task, c(0), c(1), c(2), AllocationName(o.allocation),
      o.scenario.duration_s, 1.0 / o.scenario.control_period_s,
      f.uncertainty.empty() ? "the default, +-30 % uniform on every added-mass and damping coefficient"
                            : f.uncertainty,
      drawn.size(), fmt::join(drawn, ", "), f.design, seed, seed);
  if (!f.out.empty()) {
    // A failed write keeps the journal: --resume then writes the files without running again.
    WriteMonteCarloReport(r, f.out, title, description);
    journal->Remove();
  }
  if (!f.quiet) {
    fmt::print(
        "{}\n{} parameters drawn per sample; {} controller(s); {} thread(s); {:.2f} s wall ({:.3g} "
        "samples/s)\n\n",
        title, r.parameters.size(), r.controllers.size(), f.threads, r.wall_time_s,
        static_cast<double>(f.samples) / std::max(r.wall_time_s, 1e-9));
    fmt::print("{}", FormatSummary(s, SummaryFormat::Text));
    if (o.batch != kBatchOff) {
      // Say where the samples ran: a draw that does not batch falls back to the scalar loop.
      long lanes = 0;
      const SampleResult* scalar = nullptr;
      for (const SampleResult& sample : r.samples) {
        lanes += sample.on_lanes ? 1 : 0;
        if (!sample.not_batched.empty() && scalar == nullptr) scalar = &sample;
      }
      fmt::print("{} of {} samples ran on the SIMD lanes ({})", lanes, r.samples.size(),
                 BatchPlant::InstructionSet());
      if (scalar != nullptr) fmt::print("; the others on the scalar loop: {}", scalar->not_batched);
      fmt::print("\n");
    }
    for (const ControllerSummary& c : s.controllers) {
      if (c.failed == 0) continue;
      // The first failure's reason, so that a user sees what went wrong without opening the CSV.
      for (const SampleResult& sample : r.samples) {
        const auto i = static_cast<std::size_t>(&c - s.controllers.data());
        if (!sample.outcomes[i].ok) {
          fmt::print("{}: {} failed samples; the first, sample {}: {}\n", c.label, c.failed, sample.index,
                     sample.outcomes[i].reason);
          break;
        }
      }
    }
    if (!f.out.empty()) {
      fmt::print("\nwrote    {}/samples.csv, summary.csv, summary.md, boxplots.png\n", f.out);
    }
  }
  return 0;
}

}  // namespace

Action AddMonteCarlo(CLI::App& app) {
  auto f = std::make_shared<MonteCarloFlags>();
  auto* c = app.add_subcommand(
      "montecarlo", "Robustness study: run controllers on vehicles drawn from an uncertainty description");
  AddClosedLoopFlags(c, &f->loop);
  c->add_option(
      "--uncertainty", f->uncertainty,
      "Uncertainty file (YAML); default: +-30 % uniform on every added-mass and damping coefficient");
  c->add_option("--samples", f->samples, "Number of samples (100)");
  c->add_option("--controllers", f->controllers,
                fmt::format("Comma-separated types ({}) or labels from the scenario; default: the scenario's "
                            "list, else pid-p",
                            fmt::join(ControllerTypes(), ", ")));
  AddExternalFlags(c, &f->external);
  c->add_option("--threads", f->threads,
                "Worker threads (default: the hardware's); results do not depend on it");
  c->add_option("--seed", f->seed, "Study seed (1); sample i uses SplitMix64(seed, i)");
  c->add_option("--batch", f->batch,
                "auto (default): run samples in batches on the SIMD lanes (docs/batch.md); off: one at a "
                "time on the scalar loop; or a batch size. Results do not depend on the size");
  c->add_option(
      "--design", f->design,
      "nominal (default): controllers are designed on the nominal vehicle; drawn: on each drawn one");
  c->add_option("--out", f->out, "Directory for samples.csv, summary.csv, summary.md and boxplots.png");
  c->add_flag("--quiet", f->quiet, "Print nothing on success (and no progress bar)");
  c->add_flag("--resume", f->resume,
              "Continue the interrupted run of the same command whose journal is in --out "
              "(docs/montecarlo.md#interrupting-and-resuming)");
  f->cmd = c;
  return [f]() { return Run(*f); };
}

}  // namespace rovbench::cli
