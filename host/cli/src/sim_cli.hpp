#pragma once
// The simulator's command-line options, shared by `thermomap simulate`, `map` and `bench`.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/sim/simulator.hpp"

namespace thermomap::host {

struct SimArgs {
  std::string scene = "plaza";
  std::string time = "11:46";
  double duration = 60;
  std::string lidar = "avia";
  std::uint64_t seed = 1;
  std::string rig;
  bool noiseFree = false;
  double dropRate = 0;
  double staticStart = drivers::sim::SimOptions{}.staticStart;
  std::string motion = "walk";
  std::vector<std::string> outages;
};

// Adds --scene --time --duration --lidar --seed --noise-free --drop-rate --static-start --motion
// --outage (the caller adds --rig, which fills args.rig).
void addSimOptions(CLI::App& app, SimArgs& args);
// Throws InputError naming the option.
drivers::sim::SimOptions toSimOptions(const SimArgs& args);
drivers::sim::Outage parseOutage(const std::string& text);  // "SENSOR:START:END"

}  // namespace thermomap::host
