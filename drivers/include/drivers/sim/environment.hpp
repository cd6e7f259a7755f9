#pragma once
// Weather and light at a local solar time of day (a clear day at 31 deg N, declination +10 deg:
// sunrise about 05:36, sunset about 18:24): sun direction and irradiance, diffuse sky light, air
// and sky temperatures.
#include <Eigen/Core>

#include "core/radiometry.hpp"  // apparentTemperature, surfaceTemperature

namespace thermomap::drivers::sim {

struct Environment {
  double hour = 12;                                    // local solar time, hours
  Eigen::Vector3d sunDir = Eigen::Vector3d::UnitZ();   // unit, towards the sun (x east, y north, z up)
  double sunElevation = 0;                             // rad, negative below the horizon
  double sunIrradiance = 0;                            // W/m^2 normal to the sun (0 at night)
  double skyLight = 0;                                 // diffuse light on a horizontal surface, W/m^2
  double airTemperature = 20;                          // degrees C
  double skyTemperature = 0;                           // apparent temperature of the sky, degrees C
  double reflectedTemperature = 10;                    // what surfaces reflect into the thermal camera
};

Environment environmentAt(double hour);

}  // namespace thermomap::drivers::sim
