// rovbench: the command line. Exit status: 0 success, 2 bad flag or input file, 1 failure
// during a run.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "commands.h"
#include "rovbench/common/errors.h"
#include "rovbench/sim/batch_plant.h"
#include "rovbench/version.h"

int main(int argc, char** argv) {
  CLI::App app{"rovbench: benchmark simulator and control-design workbench for ROVs (Chin & Lau 2020)"};
  app.require_subcommand(1);
  // The batched plant's instruction set is chosen at run time (sim/batch_plant.h): say which.
  app.set_version_flag("--version", std::string("rovbench " ROVBENCH_VERSION " (SIMD lanes: ") +
                                        rovbench::BatchPlant::InstructionSet() + ")");
  // Each Add* registers its subcommand; the returned action runs after a successful parse.
  const auto sim_action = rovbench::cli::AddSimulate(app);
  const auto veh_action = rovbench::cli::AddVehicle(app);
  const auto analyze_action = rovbench::cli::AddAnalyze(app);
  const auto control_action = rovbench::cli::AddControl(app);
  const auto compare_action = rovbench::cli::AddCompare(app);
  const auto experiment_action = rovbench::cli::AddExperiment(app);
  const auto identify_action = rovbench::cli::AddIdentify(app);
  const auto view_action = rovbench::cli::AddView(app);
  const auto live_action = rovbench::cli::AddLive(app);
  const auto montecarlo_action = rovbench::cli::AddMonteCarlo(app);
  const auto suite_action = rovbench::cli::AddSuite(app);
  // CLI11 would only say "a subcommand is required"; name the word it did not know.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string sub = argv[1];
    if (sub != "simulate" && sub != "vehicle" && sub != "analyze" && sub != "control" && sub != "compare" &&
        sub != "experiment" && sub != "identify" && sub != "view" && sub != "live" && sub != "montecarlo" &&
        sub != "suite") {
      fmt::print(stderr,
                 "rovbench: error: unknown subcommand '{}' (expected simulate, analyze, control, compare, "
                 "experiment, identify, view, live, montecarlo, suite or vehicle; see --help)\n",
                 sub);
      return 2;
    }
  }
  // The same for the kind of experiment or identification, which CLI11 would also leave unnamed.
  if (argc > 1 && (std::string(argv[1]) == "experiment" || std::string(argv[1]) == "identify" ||
                   std::string(argv[1]) == "suite")) {
    const CLI::App* cmd = app.get_subcommand(argv[1]);
    std::vector<std::string> kinds;
    for (const CLI::App* k : cmd->get_subcommands({})) kinds.push_back(k->get_name());
    if (argc == 2 || (argv[2][0] != '-' && std::find(kinds.begin(), kinds.end(), argv[2]) == kinds.end())) {
      fmt::print(stderr, "rovbench: error: {}: {} (expected {}; see rovbench {} --help)\n", argv[1],
                 argc == 2 ? std::string("give the kind") : fmt::format("unknown kind '{}'", argv[2]),
                 fmt::join(kinds, ", "), argv[1]);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (app.got_subcommand("simulate")) return sim_action();
    if (app.got_subcommand("vehicle")) return veh_action();
    if (app.got_subcommand("analyze")) return analyze_action();
    if (app.got_subcommand("control")) return control_action();
    if (app.got_subcommand("compare")) return compare_action();
    if (app.got_subcommand("experiment")) return experiment_action();
    if (app.got_subcommand("identify")) return identify_action();
    if (app.got_subcommand("view")) return view_action();
    if (app.got_subcommand("live")) return live_action();
    if (app.got_subcommand("montecarlo")) return montecarlo_action();
    if (app.got_subcommand("suite")) return suite_action();
    return 2;
  } catch (const rovbench::InputError& e) {
    fmt::print(stderr, "rovbench: error: {}\n", e.what());
    return 2;
  } catch (const rovbench::RunError& e) {
    fmt::print(stderr, "rovbench: run failed: {}\n", e.what());
    return 1;
  } catch (const rovbench::IoError& e) {
    fmt::print(stderr, "rovbench: error: {}\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "rovbench: run failed: {}\n", e.what());
    return 1;
  }
}
