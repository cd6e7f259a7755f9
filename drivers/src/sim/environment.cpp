#include "drivers/sim/environment.hpp"

#include <algorithm>
#include <cmath>

namespace thermomap::drivers::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

Environment environmentAt(double hour) {
  Environment e;
  e.hour = hour;
  const double lat = 31.0 * kDeg, dec = 10.0 * kDeg;
  const double H = (hour - 12.0) * 15.0 * kDeg;  // hour angle
  e.sunDir = Eigen::Vector3d(-std::cos(dec) * std::sin(H),
                             std::sin(dec) * std::cos(lat) - std::cos(dec) * std::sin(lat) * std::cos(H),
                             std::sin(dec) * std::sin(lat) + std::cos(dec) * std::cos(lat) * std::cos(H))
                 .normalized();
  const double sinElev = e.sunDir.z();
  e.sunElevation = std::asin(sinElev);
  e.sunIrradiance = sinElev > 0 ? 950.0 * std::pow(sinElev, 0.35) : 0.0;
  // Diffuse sky, civil twilight fading out 6 degrees below the horizon, a street-light floor.
  const double twilight = std::clamp((e.sunElevation / kDeg + 6.0) / 8.0, 0.0, 1.0);
  e.skyLight = 110.0 * std::pow(std::max(0.0, sinElev), 0.6) + 8.0 * twilight * twilight + 0.3;
  // Air: 13 C at 03:00, 25 C at 15:00.
  e.airTemperature = 19.0 + 6.0 * std::sin(2 * M_PI * (hour - 9.0) / 24.0);
  e.skyTemperature = e.airTemperature - 22.0;
  e.reflectedTemperature = e.airTemperature - 8.0;
  return e;
}

}  // namespace thermomap::drivers::sim
