#include "drivers/host_clock.hpp"

#include <algorithm>

namespace thermomap::drivers {

Nanoseconds HostClockMapper::map(Nanoseconds deviceStamp, Nanoseconds hostArrival) {
  const Nanoseconds sample = hostArrival - deviceStamp;
  if (!valid_ || deviceStamp < lastDevice_) {  // first frame, or the device clock went back
    offset_ = sample;
    valid_ = true;
  } else {
    const double elapsed = static_cast<double>(deviceStamp - lastDevice_);
    const auto allowance = static_cast<Nanoseconds>(elapsed * maxDriftPpm_ * 1e-6);
    offset_ = std::min(sample, offset_ + allowance);
  }
  lastDevice_ = deviceStamp;
  return deviceStamp + offset_;
}

}  // namespace thermomap::drivers
