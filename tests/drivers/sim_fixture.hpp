#pragma once
// A noise-free simulator built once per test binary (building a scene and its temperature
// field takes about half a second).
#include <memory>

#include "drivers/sim/simulator.hpp"

namespace thermomap::test {

inline drivers::sim::SimOptions noiseFreeOptions(const std::string& scene, LidarModel lidar, double duration) {
  drivers::sim::SimOptions o;
  o.scene = scene;
  o.duration = duration;
  o.noiseFree = true;
  o.staticStart = 0;  // these tests check the walk itself, moving from t = 0
  o.rig = defaultRig(lidar);
  return o;
}

}  // namespace thermomap::test
