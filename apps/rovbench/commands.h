// Subcommands of the rovbench command line; each file registers one.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace rovbench::cli {

/// A registered subcommand runs this after parsing; it returns the process exit status.
using Action = std::function<int()>;

Action AddSimulate(CLI::App& app);
Action AddVehicle(CLI::App& app);
Action AddAnalyze(CLI::App& app);
Action AddControl(CLI::App& app);
Action AddCompare(CLI::App& app);
Action AddExperiment(CLI::App& app);
Action AddIdentify(CLI::App& app);
Action AddView(CLI::App& app);
Action AddLive(CLI::App& app);
Action AddMonteCarlo(CLI::App& app);
Action AddSuite(CLI::App& app);

}  // namespace rovbench::cli
