// rovbench suite: the benchmark (docs/suite.md). `list` shows a suite's scenarios, `run` scores one
// controller on it, `compare` ranks scorecards in a leaderboard.
#include <fmt/format.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "external_flags.h"
#include "interrupt.h"
#include "rovbench/app/external.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/scorecard.h"
#include "rovbench/io/suite_yaml.h"
#include "rovbench/report/suite_report.h"
#include "rovbench/suite/suite.h"

namespace rovbench::cli {

namespace {

struct SuiteFlags {
  std::string suite, scenarios, controller, preset, out, format = "text";
  std::vector<std::string> dirs;
  ExternalFlags external;
  int threads = 1;
  std::string batch = "auto";
  bool no_baseline = false, quiet = false, resume = false;
  CLI::Option* controller_opt = nullptr;
  const CLI::App* run_cmd = nullptr;  // for the journal's key
};

Suite Load(const SuiteFlags& f) {
  const std::string path = f.suite.empty() ? DefaultSuitePath() : f.suite;
  if (!std::filesystem::exists(path)) throw InputError(fmt::format("--suite: {}: no such file", path));
  return LoadSuite(path);
}

int List(const SuiteFlags& f) {
  const Suite s = Load(f);
  fmt::print("{} v{} ({}), {}\n", s.name, s.version, s.content_hash, s.source);
  if (!s.description.empty()) fmt::print("{}\n", s.description);
  fmt::print("{:<26} {:>6} {:>8}  {}\n", "scenario", "weight", "runs", "description");
  for (const SuiteScenario& sc : s.scenarios) {
    fmt::print("{:<26} {:>6g} {:>8}  {}\n", sc.name, sc.weight, sc.family ? sc.family->samples : 1,
               sc.description);
  }
  return 0;
}

int Run(const SuiteFlags& f) {
  if (f.out.empty()) throw InputError("--out: required (the directory for scorecard.json and report.html)");
  if (f.threads < 1) throw InputError(fmt::format("--threads: must be >= 1, got {}", f.threads));
  if (f.batch != "auto" && f.batch != "off")
    throw InputError(fmt::format("--batch: '{}' is not auto or off", f.batch));
  std::error_code ec;
  if (std::filesystem::exists(f.out, ec) && !std::filesystem::is_directory(f.out, ec))
    throw InputError(fmt::format("--out: {} is a file, not a directory", f.out));
  Suite suite = Load(f);
  suite = SelectScenarios(
      suite, f.scenarios.empty() ? std::vector<std::string>{} : SplitNames(f.scenarios, "--scenarios"));
  const std::optional<ControllerSpec> external = LoadExternal(f.external);
  if (external && f.controller_opt->count() > 0)
    throw InputError("--controller: not with --exec or --python (they name the controller)");
  ControllerSpec spec;
  if (external) {
    spec = *external;
  } else {
    spec.type = f.controller;
    spec.preset = f.preset;
    ControllerLabel(spec);  // an unknown type or preset is bad input here, not at the first run
  }
  SuiteRunOptions o;
  o.threads = f.threads;
  o.batch = f.batch == "auto";
  o.baseline = !f.no_baseline;
  if (!f.quiet && ::isatty(STDERR_FILENO) == 1) {
    o.progress = [](long done, long total) {
      fmt::print(stderr, "\rrovbench suite: {}/{} runs", done, total);
      if (done == total) fmt::print(stderr, "\n");
    };
  }
  const ControllerIdentity identity = IdentifyController(spec);
  // SIGINT and SIGTERM stop the suite cleanly; the runs done so far are in the journal, which
  // --resume continues (docs/suite.md#interrupting-and-resuming).
  const StopOnSignals signals;
  o.stop = signals.flag();
  JournalKey key = KeyFromFlags(f.run_cmd, {"--threads", "--quiet", "--resume"}, {"--plugin", "--python"});
  // The suite's hash covers the suite file and every file it names.
  key.emplace_back("suite", suite.content_hash);
  key.emplace_back("controller", fmt::format("{} ({}, {}, {})", identity.label, identity.kind, identity.type,
                                             identity.preset));
  OutputJournal journal(f.out, "suite.journal", key, f.resume);
  o.completed = journal.records();
  o.checkpoint = [&](const std::string& record) { journal.Append(record); };
  SuiteResult r;
  try {
    r = RunSuite(suite, spec, identity, o);
  } catch (const Cancelled& e) {
    if (o.progress) fmt::print(stderr, "\n");
    fmt::print(stderr,
               "rovbench: interrupted by {}: {}; the finished runs are kept in {}, and the same command with "
               "--resume continues\n",
               signals.name(), e.what(), journal.path());
    return signals.exit_status();
  }
  // A failed write keeps the journal: --resume then writes the files without running again.
  WriteSuiteDirectory(f.out, suite, r);
  journal.Remove();
  if (!f.quiet) {
    const Scorecard& c = r.scorecard;
    fmt::print("{} on {} v{}: score {:.1f}\n", c.controller.label, c.suite, c.suite_version, c.score);
    fmt::print("{:<26} {:>6} {:>7}  {}\n", "scenario", "passed", "score", "failure");
    for (const ScenarioScore& s : c.scenarios) {
      std::string why = s.failure.substr(0, s.failure.find('\n'));
      if (why.size() > 100) why = why.substr(0, 100) + "...";
      fmt::print("{:<26} {:>6} {:>7.1f}  {}\n", s.name, s.success ? "yes" : "no", s.score, why);
    }
    fmt::print(
        "wall time {:.1f} s on {} thread(s)\nwrote {}/scorecard.json, scorecard.md, report.html, runs/\n",
        r.timing.total_s, r.timing.threads, f.out);
  }
  return 0;  // failed runs are results: the scorecard says which and why
}

int Compare(const SuiteFlags& f) {
  const LeaderboardFormat format = ParseLeaderboardFormat(f.format, "--format");
  if (f.dirs.empty()) throw InputError("suite compare: give the output directories of `suite run`");
  std::vector<std::pair<std::string, Scorecard>> cards;
  for (const std::string& d : f.dirs) {
    const std::string path = (std::filesystem::path(d) / "scorecard.json").string();
    if (!std::filesystem::exists(path)) throw InputError(fmt::format("{}: no scorecard.json in it", d));
    cards.emplace_back(path, ReadScorecard(path));
  }
  const std::string text = Leaderboard(cards, format);
  if (!f.out.empty()) WriteTextAtomically(f.out, text);
  if (!f.quiet) fmt::print("{}", text);
  return 0;
}

}  // namespace

Action AddSuite(CLI::App& app) {
  auto f = std::make_shared<SuiteFlags>();
  auto* s = app.add_subcommand("suite", "The benchmark: score a controller on the versioned scenario suite");
  s->require_subcommand(1);
  const std::string suite_help = "Suite file (default: suites/rovbench-v1.yaml)";
  auto* list = s->add_subcommand("list", "List the suite's scenarios");
  list->add_option("--suite", f->suite, suite_help);
  auto* run = s->add_subcommand("run", "Run one controller on the suite and write its scorecard and report");
  run->add_option("--suite", f->suite, suite_help);
  f->controller_opt =
      run->add_option("--controller", f->controller, "A controller type, built-in or from --plugin (pid-p)");
  f->controller = "pid-p";
  run->add_option("--preset", f->preset, "Its gain preset (the type's default)");
  AddExternalFlags(run, &f->external);
  run->add_option("--scenarios", f->scenarios, "Comma-separated scenario names (default: all)");
  run->add_option("--threads", f->threads, "Worker threads (1); the scorecard does not depend on it");
  run->add_option("--batch", f->batch,
                  "auto (default): a family's samples run in batches on the SIMD lanes (docs/batch.md); off: "
                  "one at a time on the scalar loop");
  run->add_option("--out", f->out,
                  "Output directory (created): scorecard.json, scorecard.md, timing.json, "
                  "report.html, runs/");
  run->add_flag("--no-baseline", f->no_baseline, "Do not also run the tuned PID-P for the report's overlays");
  run->add_flag("--quiet", f->quiet, "Print nothing on success");
  run->add_flag("--resume", f->resume,
                "Continue the interrupted run of the same command whose journal is in --out "
                "(docs/suite.md#interrupting-and-resuming)");
  f->run_cmd = run;
  auto* cmp = s->add_subcommand("compare", "A leaderboard of `suite run` output directories");
  cmp->add_option("dirs", f->dirs, "Output directories of suite run")->required();
  cmp->add_option("--format", f->format, "text (default), markdown, csv, json");
  cmp->add_option("--out", f->out, "Also write the leaderboard to this file");
  cmp->add_flag("--quiet", f->quiet, "Print nothing on success");
  return [f, list, run, cmp]() {
    if (list->parsed()) return List(*f);
    if (run->parsed()) return Run(*f);
    if (cmp->parsed()) return Compare(*f);
    return 2;
  };
}

}  // namespace rovbench::cli
