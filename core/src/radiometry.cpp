#include "core/radiometry.hpp"

#include <cmath>
#include <limits>

namespace thermomap {
namespace {
constexpr double kKelvin = 273.15;

double fourth(double t) {
  const double t2 = t * t;
  return t2 * t2;
}
}  // namespace

double apparentTemperature(double surfaceC, double emissivity, double reflectedC) {
  const double ts = surfaceC + kKelvin, tr = reflectedC + kKelvin;
  return std::sqrt(std::sqrt(emissivity * fourth(ts) + (1 - emissivity) * fourth(tr))) - kKelvin;
}

double surfaceTemperature(double apparentC, double emissivity, double reflectedC) {
  const double ta = apparentC + kKelvin, tr = reflectedC + kKelvin;
  const double emitted = (fourth(ta) - (1 - emissivity) * fourth(tr)) / emissivity;
  if (!(emitted > 0)) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(std::sqrt(emitted)) - kKelvin;
}

double surfaceSlope(double apparentC, double emissivity, double reflectedC) {
  // From T_s^4 = (T_a^4 - (1 - e) T_r^4) / e: dT_s/dT_a = T_a^3 / (e T_s^3).
  const double ts = surfaceTemperature(apparentC, emissivity, reflectedC) + kKelvin;
  const double ta = apparentC + kKelvin;
  return ta * ta * ta / (emissivity * ts * ts * ts);
}

}  // namespace thermomap
