#pragma once
// A simulated sequence as the stream of messages a rig records (IMU, LiDAR scans, RGB and
// thermal images with their CameraInfo), in recorded-stamp order, on the rig's topics. The bag
// writer records exactly this stream, and the mapper can consume it in memory without a bag.
#include <functional>
#include <vector>

#include "drivers/sensor_message.hpp"
#include "drivers/sim/simulator.hpp"
#include "drivers/thermal_status.hpp"

namespace thermomap::drivers::sim {

// Calls sink for every delivered message in stamp order; returning false stops. `progress`
// (optional) gets the fraction of messages done.
void playSequence(const Simulator& sim, const std::function<bool(const SensorMessage&)>& sink,
                  const std::function<void(double)>& progress = {});

// The thermal camera's flat-field correction states as it reports them (a bag of the sequence
// records them on <thermal topic>/status): idle from the first frame on, in_progress from the
// first frame of each correction (Simulator::thermalFrozen), idle again from the frame after it.
// Stamps as recorded, for frames delivered or not.
std::vector<ThermalStatus> thermalStatusChanges(const Simulator& sim);

}  // namespace thermomap::drivers::sim
