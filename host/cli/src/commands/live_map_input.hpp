#pragma once
// Internal to host: `thermomap map --live`: the rig's live sensors (live_rig.hpp) as the input
// of a mapping run. The LiDAR+IMU and the cameras are fed to the pipeline as they arrive, declared
// as live streams on its merger (drivers::SensorSync: the Ouster hands out its messages about 1 s
// late, the cameras at once), until the duration is over or Ctrl-C / SIGTERM; then the sensors
// stop, what they had queued is mapped too, and the run writes its outputs as for a bag.
#include <chrono>
#include <filesystem>

#include "host/mapping_run.hpp"

namespace thermomap::host {

struct LiveMapOptions {
  double duration = 0;  // s; 0: until Ctrl-C or SIGTERM
  std::chrono::steady_clock::duration silence = std::chrono::seconds(2);  // a stream stops holding back
};

// Reads the rig: InputError naming the rig file when it has no live sensor, or no live LiDAR
// (the odometry needs it). The sensors open when the run plays the input.
MapRunInput liveMapInput(const std::filesystem::path& rigPath, const LiveMapOptions& options);

}  // namespace thermomap::host
