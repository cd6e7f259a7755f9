#pragma once
// Reads ROS1 bags (rosbag_storage, no ROS install) into thermomap's core types: sensor_msgs/Imu,
// PointCloud2 (every common per-point time convention), livox_ros_driver/CustomMsg, Image,
// CompressedImage and CameraInfo. Messages are delivered in bag time order. A message that
// cannot be decoded is skipped and counted by reason, never fatal; a bag that cannot be opened
// or a topic that is not there is one InputError naming the path (and listing the bag's topics).
// The rosbag headers stay in the .cpp.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivers/sensor_message.hpp"

namespace thermomap::drivers {

struct BagTopic {
  std::string name;
  std::string type;  // "sensor_msgs/Imu"
  std::uint64_t count = 0;
  Nanoseconds first = 0, last = 0;  // bag receive times of the first and last message
};

class BagReader {
 public:
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::string& path() const;
  std::vector<BagTopic> topics() const;
  // Throws InputError naming the bag, the missing topic, and every topic with its type.
  void requireTopic(const std::string& topic) const;

  // Plays the given topics (all decodable ones when empty) in time order. Returning false from
  // `sink` stops playback.
  void play(const std::vector<std::string>& topics, const std::function<bool(const SensorMessage&)>& sink);

  // Skipped messages by reason ("/livox/lidar: PointCloud2 without x field"), cumulative.
  const std::map<std::string, std::uint64_t>& skipped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::drivers
