#include "drivers/sensor_message.hpp"

namespace thermomap::drivers {

Nanoseconds stampOf(const SensorMessage& message) {
  return std::visit([](const auto& d) { return d.stamp; }, message.data);
}

}  // namespace thermomap::drivers
