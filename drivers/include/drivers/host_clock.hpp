#pragma once
// Maps a device clock (a camera's timestamps) onto the host clock from arrival times.
//
// A frame reaches the host some time after the device stamped it (exposure readout, transfer,
// kernel and thread latency: never negative), so host_arrival - device_stamp = offset + latency.
// The smallest value seen is the best estimate of the offset: the frame that waited least. The
// estimate falls at once when a smaller value arrives and may rise by at most maxDriftPpm of
// the device time elapsed, so that a device clock running slow against the host is followed
// without letting one late frame pull the offset up. reset() after a reconnect: the device
// clock may have restarted.
#include "core/time.hpp"

namespace thermomap::drivers {

class HostClockMapper {
 public:
  explicit HostClockMapper(double maxDriftPpm = 100.0) : maxDriftPpm_(maxDriftPpm) {}

  // Updates the estimate with one arrival and returns the device stamp on the host clock.
  Nanoseconds map(Nanoseconds deviceStamp, Nanoseconds hostArrival);
  Nanoseconds offset() const { return offset_; }  // host - device
  bool valid() const { return valid_; }
  void reset() { valid_ = false; }

 private:
  double maxDriftPpm_;
  bool valid_ = false;
  Nanoseconds offset_ = 0;
  Nanoseconds lastDevice_ = 0;
};

}  // namespace thermomap::drivers
