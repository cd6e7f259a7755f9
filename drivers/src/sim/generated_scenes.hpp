#pragma once
// The built-in scenes made in code beyond plaza and hall: the process plant and the random yard
// (buildScene "plant", "random:SEED"; both finalised).
#include <cstdint>
#include <vector>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

SceneSetup plantScene();
// The plant's handheld loop: up the stair to the platform and back, round the plant and along
// the pipe rack, 180 s from its start to the same pose.
std::vector<RouteWaypoint> plantRoute();

// A yard of buildings, pipes, tanks and clutter laid out from `seed` (the same seed, the same
// scene), its anomalies on surfaces that the walk sees within its first 25 s.
SceneSetup randomScene(std::uint64_t seed);

}  // namespace thermomap::drivers::sim
