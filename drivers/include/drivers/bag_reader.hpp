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

#include "drivers/pointcloud2.hpp"
#include "drivers/sensor_message.hpp"

namespace thermomap::drivers {

// One message as stored: its serialized bytes, valid only during the callback.
struct RawBagMessage {
  const std::string& topic;
  const std::string& type;
  Nanoseconds receiveTime;
  const std::uint8_t* data;
  std::size_t size;
};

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
  // Decoded with a caveat ("/points: PointCloud2 without a time field: ..."), by message count.
  const std::map<std::string, std::uint64_t>& warnings() const;

  // Used only for clouds without a time field.
  void setPointCloud2Options(const PointCloud2Options& options);
  // The given topics' messages (all when empty) undecoded, in time order, for message types the
  // decoders above do not cover (ouster_ros/PacketMsg, std_msgs/String).
  void playRaw(const std::vector<std::string>& topics, const std::function<bool(const RawBagMessage&)>& sink);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::drivers
