#pragma once
// Internal to `thermomap record`: the per-sensor counters of a recording, printed as lines and
// written as JSON (OUT.json, or stdout with --json).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "drivers/aravis_camera.hpp"
#include "drivers/live_ouster.hpp"

namespace thermomap::host {

struct RecordedLidar {
  std::string topic, imuTopic, source;  // source: "Ouster OS-0-128 on 0.0.0.0:7502/7503"
  std::uint64_t scansWritten = 0, imuWritten = 0;
  drivers::LiveOusterCounters counters;
};

// A live camera's run: record writes its frames into the bag, map --live hands them to the mapper.
struct LiveCameraReport {
  std::string topic, device;
  std::uint64_t frames = 0;  // passed on (written or delivered)
  drivers::AravisCameraCounters counters;
};

struct RecordSummary {
  std::string bag;
  double seconds = 0;
  bool interrupted = false;
  std::optional<RecordedLidar> lidar;
  std::vector<LiveCameraReport> cameras;
};

nlohmann::json toJson(const RecordSummary& summary);
// The live sensors' own counters, one set of keys for B.bag.json and map --live's summary.json.
nlohmann::json ousterCountersJson(const drivers::LiveOusterCounters& counters);
nlohmann::json cameraCountersJson(const drivers::AravisCameraCounters& counters);
void printSummary(const RecordSummary& summary);  // to stderr, one line per stream

}  // namespace thermomap::host
