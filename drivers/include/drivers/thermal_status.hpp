#pragma once
// A thermal camera's flat-field correction (FFC) state, as recorded beside its images: a
// std_msgs/String on `<image topic>/status` whose text is one small JSON object
// (docs/formats.md, "Thermal camera status"):
//   {"ffc": "in_progress", "stamp_ns": 1700000042300000000}
// It holds for the frames stamped from stamp_ns on, until the next message. While a correction
// is in progress the shutter is closed and the camera repeats its last image (FLIR Boson and
// Lepton telemetry: "FFC in progress"); the mapper skips those frames.
#include <string>

#include "core/time.hpp"

namespace thermomap::drivers {

struct ThermalStatus {
  Nanoseconds stamp = 0;  // the first frame it holds for (its stamp as recorded)
  bool ffcInProgress = false;
};

// "<imageTopic>/status".
std::string thermalStatusTopic(const std::string& imageTopic);

std::string encodeThermalStatus(const ThermalStatus& status);
// Without stamp_ns the state holds from `bagTime` (the message's) on. The ffc states are
// Lepton's: idle, imminent, in_progress, complete; only in_progress freezes the image. Throws
// InputError "<where>: <field>: <why>" for text that is not such an object: not JSON, a missing or
// unknown ffc state, a stamp_ns that is not an integer. Other keys are ignored.
ThermalStatus decodeThermalStatus(const std::string& text, Nanoseconds bagTime, const std::string& where);

}  // namespace thermomap::drivers
