#include "core/sensor_data.hpp"

#include <algorithm>

namespace thermomap {

Nanoseconds PointCloud::endStamp() const {
  const auto last = std::max_element(timeOffset.begin(), timeOffset.end());
  return stamp + (last == timeOffset.end() ? 0 : static_cast<Nanoseconds>(*last));
}

}  // namespace thermomap
