#pragma once
// A simulated sequence as the stream of messages a rig records (IMU, LiDAR scans, RGB and
// thermal images with their CameraInfo), in recorded-stamp order, on the rig's topics. The bag
// writer records exactly this stream, and the mapper can consume it in memory without a bag.
#include <functional>

#include "drivers/sensor_message.hpp"
#include "drivers/sim/simulator.hpp"

namespace thermomap::drivers::sim {

// Calls sink for every delivered message in stamp order; returning false stops. `progress`
// (optional) gets the fraction of messages done.
void playSequence(const Simulator& sim, const std::function<bool(const SensorMessage&)>& sink,
                  const std::function<void(double)>& progress = {});

}  // namespace thermomap::drivers::sim
