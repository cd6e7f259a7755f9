// thermomap devices: every Vulkan device, the selected one marked, features and limits.
#include <iostream>

#include "cli/commands.hpp"
#include "host/device_report.hpp"

namespace thermomap::host {

Command addDevicesCommand(CLI::App& app, const GlobalOptions& options) {
  Command c;
  c.app = app.add_subcommand("devices", "List the Vulkan devices, their features and limits; mark the selected one");
  c.run = [&options] {
    const auto devices = gpu::Context::enumerateDevices();
    const std::size_t selected = gpu::selectDevice(devices, options.gpu.device);
    printDevices(std::cout, devices, devices[selected].index);
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
