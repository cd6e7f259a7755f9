#pragma once
// Extra named scenes for tests and benchmarks (a built-in scene plus a calibration target, say):
// once registered, buildScene(name) and so the Simulator (SimOptions::scene) find them. The
// built-in scenes cannot be replaced. Not thread-safe against concurrent buildScene calls.
#include <functional>
#include <string>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

// `make` returns a finalised SceneSetup (Scene::finalize called). Registering a name again
// replaces the earlier one; "plaza", "hall", "plant" and "random:..." throw UsageError.
void registerScene(const std::string& name, std::function<SceneSetup()> make);

}  // namespace thermomap::drivers::sim
