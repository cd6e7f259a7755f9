#pragma once
// sensor_msgs/PointCloud2 decoding from its field table and data bytes alone (no rosbag), so the
// fuzz targets build it from core/ and our sources. Every common per-point time convention is
// recognised by field name and type; the layout (offsets, types, point_step, row_step,
// endianness) always comes from the message, never from assumptions.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sensor_data.hpp"

namespace thermomap::drivers {

struct PointField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  // sensor_msgs/PointField: INT8=1 ... FLOAT64=8
  std::uint32_t count = 1;
};

struct PointCloud2Layout {
  Nanoseconds stamp = 0;  // header.stamp
  std::uint32_t height = 0, width = 0;
  std::vector<PointField> fields;
  bool isBigEndian = false;
  std::uint32_t pointStep = 0, rowStep = 0;
};

enum class PointTimeSource {
  OusterT,            // `t` uint32, ns from the scan start (header stamp)
  LivoxTimestampNs,   // `timestamp` float64, absolute ns (Livox ROS driver 2)
  HesaiTimestampS,    // `timestamp` float64, absolute s (Hesai)
  VelodyneTimeS,      // `time` float32, s relative to the header stamp
  Azimuth,            // no time field: from the azimuth of a clockwise-spinning LiDAR
};
const char* name(PointTimeSource source);

struct PointCloud2Options {
  double azimuthScanPeriod = 0.1;  // s per revolution, used only without a time field
};

struct DecodedCloud {
  PointCloud cloud;  // stamp = the earliest point time; offsets from it
  PointTimeSource timeSource = PointTimeSource::OusterT;
  std::size_t droppedPoints = 0;  // non-finite or all-zero (no return) points
};

// Throws InputError with a short, stable reason ("PointCloud2 without x field", "PointCloud2 data
// shorter than height * row_step") when the message cannot be decoded.
DecodedCloud decodePointCloud2(const PointCloud2Layout& layout, const std::uint8_t* data, std::size_t size,
                               const PointCloud2Options& options = {});

}  // namespace thermomap::drivers
