#pragma once
// Thermal frames that repeat an earlier image while the camera's shutter is closed for a
// flat-field correction. They show the scene as it was before the correction, from where the rig
// was then, so the pipeline skips them: by the camera's recorded flag where the input has it
// (drivers/recorded_thermal_status.hpp), else by content: a frame whose temperatures differ
// from the previous frame's by a mean of at most kToleranceK, far below any camera's NETD
// (20-100 mK makes consecutive live frames differ by 25-110 mK on average), is a repeat.
#include <cstdint>
#include <vector>

#include "core/image.hpp"
#include "drivers/recorded_thermal_status.hpp"

namespace thermomap::host {

class FrozenFrameFilter {
 public:
  enum class Verdict { Live, Flagged, Repeated };
  static constexpr double kToleranceK = 0.002;

  // `cameraOffset`: the thermal camera's time offset, which the frames reaching check() have had
  // subtracted (the recorded flags carry the stamps as recorded); `kelvinPerCount`: the scale of
  // mono16 counts (other encodings repeat only when their bytes do).
  FrozenFrameFilter(Nanoseconds cameraOffset, double kelvinPerCount) : offset_(cameraOffset), kPerCount_(kelvinPerCount) {}

  // With a recorded status the flag decides and the content is not compared.
  void setStatus(drivers::RecordedThermalStatus status) { status_ = std::move(status); }
  bool flagRecorded() const { return status_.recorded(); }

  // Frames in stamp order, each of the rig camera's size and stride (checked before).
  Verdict check(const Image& frame);

 private:
  bool repeatsPrevious(const Image& frame) const;

  Nanoseconds offset_;
  double kPerCount_;
  drivers::RecordedThermalStatus status_;
  Image previous_;  // the last frame checked by content
};

}  // namespace thermomap::host
