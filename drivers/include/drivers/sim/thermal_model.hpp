#pragma once
// Surface temperature over the day, evaluated at every face-grid vertex: air temperature
// (lagged by the material's inertia) + absorbed sunlight by incidence angle with cast shadows,
// low-pass filtered over the previous hours (so peaks come after noon and walls keep heat after
// sunset) + night sky cooling of up-facing surfaces + the planted anomalies.
#include <vector>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

// Fills every FaceGrid's temperature and sunlight at `hour` (local solar time) and each
// anomaly's temperature. Multi-threaded.
void computeSurfaceField(SceneSetup& setup, double hour);

}  // namespace thermomap::drivers::sim
