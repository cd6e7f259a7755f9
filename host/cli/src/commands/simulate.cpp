// thermomap simulate: a simulated handheld-rig sequence (a ROS1 bag, an MCAP file or a rosbag2
// SQLite3 directory) with its ground truth.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "core/error.hpp"
#include "drivers/bag_format.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/recorder.hpp"
#include "drivers/sim/simulator.hpp"
#include "cli/commands.hpp"
#include "sim_cli.hpp"

namespace thermomap::host {

Command addSimulateCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  struct Args {
    SimArgs sim;
    std::string out;
    std::string format = "ros1";
  };
  auto args = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("simulate", "Simulate the handheld rig in a built-in scene: a bag with ground truth");
  addSimOptions(*c.app, args->sim);
  c.app->add_option("--out", args->out, "Output directory")->required();
  c.app->add_option("--rig", args->sim.rig, "Rig YAML to simulate instead of the default rig");
  c.app->add_option("--format", args->format,
                    "Bag format: ros1 (sequence.bag), mcap (sequence.mcap) or sqlite3 (the rosbag2 directory sequence/)")
      ->capture_default_str()
      ->check(CLI::IsMember({"ros1", "mcap", "sqlite3"}));
  c.run = [args] {
    const drivers::BagFormat format = drivers::parseBagFormat(args->format);
    const drivers::sim::SimOptions o = toSimOptions(args->sim);

    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    const drivers::sim::Simulator sim(o);  // validates everything before any output
    std::cerr << "simulate: scene " << o.scene << " at " << args->sim.time << ", " << o.duration << " s, "
              << lidarModelName(o.rig.lidar.model) << ", seed " << o.seed << ", " << drivers::sim::motionName(o.motion)
              << " motion\n";
    std::cerr << "simulate: scene and temperature field ready (" << elapsed() << " s)\n";
    drivers::sim::writeSequence(sim, args->out, [&](double fraction, const std::string& note) {
      std::fprintf(stderr, "simulate: %5.1f%% %s (%.1f s)\n", 100.0 * fraction, note.c_str(), elapsed());
    }, format);
    std::cerr << "simulate: wrote " << args->out << " in " << elapsed() << " s\n";
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
