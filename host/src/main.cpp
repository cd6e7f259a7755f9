// The thermomap command-line program. Exit codes: 0 success, 1 bad input or failure, 2 usage.
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/error.hpp"
#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "host/device_report.hpp"

namespace {

int runDevices(const thermomap::gpu::ContextOptions& options) {
  const auto devices = thermomap::gpu::Context::enumerateDevices();
  const std::size_t selected = thermomap::gpu::selectDevice(devices, options.device);
  thermomap::host::printDevices(std::cout, devices, devices[selected].index);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"thermomap: LiDAR + IMU + visible + thermal camera fusion into a 3D thermal map, on Vulkan compute"};
  app.set_version_flag("--version", "thermomap 0.1.0");
  app.require_subcommand(1);

  thermomap::gpu::ContextOptions options;
  try {
    options = thermomap::gpu::ContextOptions::fromEnvironment();
  } catch (const std::exception& e) {
    std::cerr << "thermomap: " << e.what() << "\n";
    return 2;
  }
  app.add_option("--device", options.device,
                 "Vulkan device: index or name substring (default: $THERMOMAP_DEVICE, else discrete > integrated > "
                 "virtual > CPU)");
  app.add_flag("--validation", options.validation, "Enable the Vulkan validation layer (also THERMOMAP_VALIDATION=1)");

  CLI::App* devices = app.add_subcommand("devices", "List the Vulkan devices, their features and limits; mark the selected one");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*devices) return runDevices(options);
  } catch (const thermomap::InputError& e) {
    std::cerr << "thermomap: " << e.what() << "\n";
    return 1;
  } catch (const thermomap::UsageError& e) {
    std::cerr << "thermomap: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "thermomap: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
