#pragma once
// The subcommands of `thermomap calibrate` beyond intrinsics (host/src/calib_*.cpp).
#include <CLI/CLI.hpp>
#include <functional>

namespace thermomap::host {

// Each adds its subcommand under `calibrate` and sets `run` to the function that runs it.
void addLidarCameraSubcommand(CLI::App& calibrate, std::function<int()>& run);
void addThermalVisibleSubcommand(CLI::App& calibrate, std::function<int()>& run);

}  // namespace thermomap::host
