#pragma once
// One time-stamped item from any source (bag, live driver, simulator): what the sync and the
// pipeline consume. `topic` names the stream it came from ("/imu/data", "/thermal/image_raw").
#include <string>
#include <variant>

#include "core/camera_model.hpp"
#include "core/image.hpp"
#include "core/sensor_data.hpp"

namespace thermomap::drivers {

struct CameraInfo {
  Nanoseconds stamp = 0;
  CameraModel model;
};

struct SensorMessage {
  std::string topic;
  std::variant<ImuSample, PointCloud, Image, CameraInfo> data;
};

// The stamp of what the message holds (a scan's start stamp, an image's capture stamp).
Nanoseconds stampOf(const SensorMessage& message);

}  // namespace thermomap::drivers
