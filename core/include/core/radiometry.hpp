#pragma once
// Long-wave radiometry of a thermal camera, in one place for the simulator, the mapping pipeline
// and the evaluation: the radiance a camera with emissivity 1 reads (the apparent temperature) is
// the surface's own emission plus what it reflects of its surroundings,
//   T_apparent^4 = emissivity * T_surface^4 + (1 - emissivity) * T_reflected^4   (kelvin),
// the band-integrated (Stefan-Boltzmann) form thermographers' software uses. Atmospheric
// transmission is taken as 1 (short ranges).

namespace thermomap {

// Object parameters of a surface as a thermal camera's software sets them.
struct ObjectParameters {
  double emissivity = 0.95;     // (0, 1]
  double reflectedC = 20.0;     // reflected apparent temperature, degrees C
};

// What a camera with emissivity 1 reads of a surface at `surfaceC` (degrees C).
double apparentTemperature(double surfaceC, double emissivity, double reflectedC);
// The inverse: the surface temperature behind an apparent reading; NaN where the reflection alone
// would be brighter than the reading (no surface temperature explains it).
double surfaceTemperature(double apparentC, double emissivity, double reflectedC);
// d surface / d apparent at `apparentC`: how a spread of apparent readings maps onto the surface.
double surfaceSlope(double apparentC, double emissivity, double reflectedC);

}  // namespace thermomap
