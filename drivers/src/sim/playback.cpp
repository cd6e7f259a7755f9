#include "drivers/sim/playback.hpp"

#include <algorithm>
#include <vector>

namespace thermomap::drivers::sim {
namespace {

struct Event {
  Nanoseconds stamp;
  Sensor sensor;
  int index;
};

}  // namespace

void playSequence(const Simulator& sim, const std::function<bool(const SensorMessage&)>& sink,
                  const std::function<void(double)>& progress) {
  const Rig& rig = sim.rig();
  std::vector<Event> events;
  for (Sensor s : {Sensor::Imu, Sensor::Lidar, Sensor::Rgb, Sensor::Thermal})
    for (int k = 0; k < sim.frameCount(s); ++k)
      if (sim.delivered(s, k)) events.push_back({sim.recordedStamp(s, sim.frameTime(s, k)), s, k});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.stamp < b.stamp; });

  std::size_t done = 0, nextReport = 0;
  SensorMessage m;
  for (const Event& e : events) {
    bool more = true;
    switch (e.sensor) {
      case Sensor::Imu:
        m.topic = rig.imu.topic;
        m.data = sim.imu()[static_cast<std::size_t>(e.index)];
        more = sink(m);
        break;
      case Sensor::Lidar:
        m.topic = rig.lidar.topic;
        m.data = sim.lidarScan(e.index);
        more = sink(m);
        break;
      case Sensor::Rgb:
      case Sensor::Thermal: {
        const RigCamera& cam = e.sensor == Sensor::Rgb ? rig.rgb : rig.thermal;
        m.topic = cam.imageTopic;
        m.data = e.sensor == Sensor::Rgb ? sim.rgbFrame(e.index) : sim.thermalFrame(e.index);
        more = sink(m);
        if (more) {
          m.topic = cam.infoTopic;
          m.data = CameraInfo{e.stamp, cam.model};
          more = sink(m);
        }
        break;
      }
    }
    if (!more) return;
    ++done;
    if (progress && done >= nextReport) {
      progress(static_cast<double>(done) / static_cast<double>(events.size()));
      nextReport = done + events.size() / 20 + 1;
    }
  }
  if (progress) progress(1.0);
}

std::vector<ThermalStatus> thermalStatusChanges(const Simulator& sim) {
  std::vector<ThermalStatus> changes;
  for (int k = 0; k < sim.frameCount(Sensor::Thermal); ++k) {
    const bool frozen = sim.thermalFrozen(k);
    if (!changes.empty() && changes.back().ffcInProgress == frozen) continue;
    changes.push_back({sim.recordedStamp(Sensor::Thermal, sim.frameTime(Sensor::Thermal, k)), frozen});
  }
  return changes;
}

}  // namespace thermomap::drivers::sim
