#pragma once
// The subcommands of the `thermomap` program. Each lives in host/src/commands/<name>.cpp and
// adds itself to the CLI11 app, returning the function that runs it once parsed. main.cpp lists
// them; errors propagate as exceptions (InputError -> exit 1, UsageError -> exit 2).
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "gpu/context.hpp"

namespace thermomap::host {

// Options shared by every command (set by flags before the subcommand, or the environment).
struct GlobalOptions {
  gpu::ContextOptions gpu;
  std::vector<std::string> command;  // the arguments from the subcommand's name on
};

// `[global options] map --resume DIR` becomes the command that made DIR's killed run, with
// `--resume DIR` (read from DIR/store.sqlite); any other command line is returned as it is.
std::vector<std::string> expandResume(const std::vector<std::string>& args);
std::size_t subcommandIndex(const std::vector<std::string>& args);  // past the global options

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command addDevicesCommand(CLI::App& app, const GlobalOptions& options);
Command addColouriseCommand(CLI::App& app, const GlobalOptions& options);
Command addRenderCommand(CLI::App& app, const GlobalOptions& options);
Command addSimulateCommand(CLI::App& app, const GlobalOptions& options);
Command addFuseCommand(CLI::App& app, const GlobalOptions& options);
Command addCalibrateCommand(CLI::App& app, const GlobalOptions& options);
Command addMapCommand(CLI::App& app, const GlobalOptions& options);
Command addEvalCommand(CLI::App& app, const GlobalOptions& options);
Command addBenchCommand(CLI::App& app, const GlobalOptions& options);
Command addRecordCommand(CLI::App& app, const GlobalOptions& options);
Command addBagInfoCommand(CLI::App& app, const GlobalOptions& options);
Command addBagRepairCommand(CLI::App& app, const GlobalOptions& options);
Command addOdometryCommand(CLI::App& app, const GlobalOptions& options);
Command addEvalTrajectoryCommand(CLI::App& app, const GlobalOptions& options);
Command addConvertCommand(CLI::App& app, const GlobalOptions& options);
Command addCompareCommand(CLI::App& app, const GlobalOptions& options);
Command addExportCommand(CLI::App& app, const GlobalOptions& options);
Command addReportCommand(CLI::App& app, const GlobalOptions& options);
Command addViewCommand(CLI::App& app, const GlobalOptions& options);

}  // namespace thermomap::host
