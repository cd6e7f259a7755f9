#pragma once
// Decoders of the ROS1 messages thermomap reads, from their serialized bytes alone (no ROS
// headers: the bag reader hands the raw record bytes, and the fuzz targets the same). Each throws
// InputError with a short, stable reason when the message cannot be used; the caller counts
// skipped messages by that reason. Kept C++17-clean for the rosbag translation unit.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/pointcloud2.hpp"
#include "drivers/sensor_message.hpp"

namespace thermomap::drivers::ros {

ImuSample decodeImu(const std::uint8_t* data, std::size_t size);
DecodedCloud decodePointCloud2Message(const std::uint8_t* data, std::size_t size, const PointCloud2Options& options);
// livox_ros_driver/CustomMsg: time per point = header stamp + offset_time, ring = line.
PointCloud decodeLivoxCustom(const std::uint8_t* data, std::size_t size);
Image decodeImage(const std::uint8_t* data, std::size_t size);
Image decodeCompressedImage(const std::uint8_t* data, std::size_t size);  // OpenCV imdecode
CameraInfo decodeCameraInfo(const std::uint8_t* data, std::size_t size);
std::string decodeString(const std::uint8_t* data, std::size_t size);            // std_msgs/String
std::vector<std::uint8_t> decodePacket(const std::uint8_t* data, std::size_t size);  // ouster_ros/PacketMsg

// True for the message types decodeSensorMessage understands.
bool isSensorType(const std::string& type);

struct DecodeNotes {
  std::optional<std::string> warning;  // e.g. "PointCloud2 without a time field: time from azimuth"
};

// Dispatches on the ROS type name ("sensor_msgs/Imu"). Throws InputError for an unknown type or
// a message that cannot be decoded.
SensorMessage decodeSensorMessage(const std::string& topic, const std::string& type, const std::uint8_t* data,
                                  std::size_t size, const PointCloud2Options& options, DecodeNotes& notes);

}  // namespace thermomap::drivers::ros
