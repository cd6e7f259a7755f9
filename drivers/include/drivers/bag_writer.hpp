#pragma once
// Writes thermomap's sensor data as a ROS1 bag (rosbag_storage, no ROS install), in the message
// types real drivers publish: sensor_msgs/Imu, PointCloud2 (x y z intensity float32, t uint32 ns
// from the scan start, ring uint16 when the scan has rings), Image, CameraInfo. The rosbag
// headers stay in the .cpp.
#include <memory>
#include <string>

#include "core/camera_model.hpp"
#include "core/image.hpp"
#include "core/sensor_data.hpp"

namespace thermomap::drivers {

class BagWriter {
 public:
  // Throws InputError naming the path when the bag cannot be created.
  explicit BagWriter(const std::string& path);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  void writeImu(const std::string& topic, const std::string& frameId, const ImuSample& sample);
  void writePointCloud(const std::string& topic, const std::string& frameId, const PointCloud& cloud);
  void writeImage(const std::string& topic, const std::string& frameId, const Image& image);
  void writeCameraInfo(const std::string& topic, const std::string& frameId, Nanoseconds stamp,
                       const CameraModel& camera);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::drivers
