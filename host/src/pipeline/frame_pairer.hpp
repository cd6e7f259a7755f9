#pragma once
// Pairs the RGB and thermal frames that SensorSync released (the poses cover them: that is the
// one place a frame waits for its pose) into the frames the pipeline maps: an RGB + thermal pair
// when their stamps lie within the tolerance, a single frame when its partner cannot come any
// more (the other camera has sent a later frame, or nothing for the partner timeout).
#include <deque>
#include <optional>

#include "core/image.hpp"
#include "core/time.hpp"

namespace thermomap::host {

struct FramePair {
  std::optional<Image> rgb, thermal;  // at least one
  Nanoseconds stamp() const { return rgb ? rgb->stamp : thermal->stamp; }
};

class FramePairer {
 public:
  FramePairer(Nanoseconds tolerance, Nanoseconds partnerTimeout) : tolerance_(tolerance), timeout_(partnerTimeout) {}

  // The stream's first stamp: a camera that never sent anything has been silent since then.
  void setStart(Nanoseconds first) { first_ = first; }
  // The newest stamp of any sensor: how long a silent camera has been silent.
  void noteStamp(Nanoseconds stamp) { latest_ = std::max(latest_, stamp); }
  // A camera's frames come in stamp order (the pipeline drops those that do not).
  void push(Image frame, bool rgb);

  // The next frame that is ready, in stamp order; with `flushing` (end of input) every frame is,
  // paired where a partner is there.
  std::optional<FramePair> next(bool flushing);
  bool empty() const { return rgbQ_.empty() && thermalQ_.empty(); }

 private:
  Nanoseconds tolerance_, timeout_;
  Nanoseconds first_ = 0, latest_ = 0;
  Nanoseconds lastRgb_ = -1, lastThermal_ = -1;  // the newest stamp each camera sent
  std::deque<Image> rgbQ_, thermalQ_;
};

}  // namespace thermomap::host
