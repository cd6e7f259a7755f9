// The thermomap command-line program. Exit codes: 0 success, 1 bad input or failure, 2 usage.
#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

#include "core/error.hpp"
#include "cli/commands.hpp"

int main(int argc, char** argv) {
  using namespace thermomap;
  CLI::App app{"thermomap: LiDAR + IMU + visible + thermal camera fusion into a 3D thermal map, on Vulkan compute"};
  app.set_version_flag("--version", "thermomap 0.1.0");
  app.require_subcommand(1);

  host::GlobalOptions options;
  try {
    options.gpu = gpu::ContextOptions::fromEnvironment();
  } catch (const std::exception& e) {
    std::cerr << "thermomap: " << e.what() << "\n";
    return 2;
  }
  app.add_option("--device", options.gpu.device,
                 "Vulkan device: index or name substring (default: $THERMOMAP_DEVICE, else discrete > integrated > "
                 "virtual > CPU)");
  app.add_flag("--validation", options.gpu.validation,
               "Enable the Vulkan validation layer (also THERMOMAP_VALIDATION=1)");

  const std::vector<host::Command> commands = {
      host::addDevicesCommand(app, options),
      host::addColouriseCommand(app, options),
      host::addRenderCommand(app, options),
      host::addSimulateCommand(app, options),
      host::addFuseCommand(app, options),
      host::addCalibrateCommand(app, options),
      host::addMapCommand(app, options),
      host::addEvalCommand(app, options),
      host::addBenchCommand(app, options),
      host::addRecordCommand(app, options),
      host::addBagInfoCommand(app, options),
      host::addBagRepairCommand(app, options),
      host::addOdometryCommand(app, options),
      host::addEvalTrajectoryCommand(app, options),
      host::addConvertCommand(app, options),
      host::addCompareCommand(app, options),
      host::addExportCommand(app, options),
      host::addReportCommand(app, options),
      host::addViewCommand(app, options),
  };

  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    args = host::expandResume(args);
  } catch (const std::exception& e) {  // the store of `map --resume DIR`
    std::cerr << "thermomap: " << e.what() << "\n";
    return 1;
  }
  options.command.assign(args.begin() + std::ptrdiff_t(host::subcommandIndex(args)), args.end());
  try {
    app.parse(std::vector<std::string>(args.rbegin(), args.rend()));  // CLI11 takes them last first
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (const host::Command& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const UsageError& e) {
    std::cerr << "thermomap: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {  // InputError, GpuError, VulkanError, ...: one clear line
    std::cerr << "thermomap: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
