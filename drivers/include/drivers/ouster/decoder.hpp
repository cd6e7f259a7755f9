#pragma once
// Ouster packet decoding: a pure function of the packet bytes and the sensor metadata (no pcap,
// no rosbag, no sockets), shared by the pcap and bag readers, the live UDP source and the fuzz
// targets. Points come out in the sensor frame (lidar_to_sensor_transform applied), in metres,
// with ring = beam index, intensity = signal (reflectivity where the profile has no signal),
// and a time per point from its column's timestamp. IMU samples come out in the sensor frame
// too (imu_to_sensor_transform's rotation), in m/s^2 and rad/s.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/sensor_data.hpp"
#include "drivers/ouster/metadata.hpp"

namespace thermomap::drivers::ouster {

// Assembles lidar packets into scans by frame id: a packet of a new frame completes the previous
// scan. Bad packets (wrong size or type) and bad columns (invalid, measurement id out of range)
// are skipped and counted by reason.
class LidarDecoder {
 public:
  using ScanSink = std::function<void(PointCloud&&)>;
  explicit LidarDecoder(const Metadata& metadata);

  void addPacket(const std::uint8_t* data, std::size_t size, const ScanSink& sink);
  void flush(const ScanSink& sink);  // emits the scan in progress, if any

  const std::map<std::string, std::uint64_t>& skipped() const { return skipped_; }
  std::uint64_t scans() const { return scans_; }
  std::uint64_t incompleteScans() const { return incomplete_; }  // fewer columns than a frame has

 private:
  void addColumn(const std::uint8_t* column, std::uint64_t timestamp, std::uint32_t measurementId);
  void emit(const ScanSink& sink);

  Metadata meta_;
  std::size_t packetSize_;
  std::vector<float> direction_;  // per (column, beam): unit vector in the sensor frame, 3 floats
  std::vector<float> origin_;     // per (column, beam): beam origin in the sensor frame (m), 3 floats
  std::vector<float> beamOffset_;  // lidar_origin_to_beam_origin in m
  std::map<std::string, std::uint64_t> skipped_;
  std::uint64_t scans_ = 0, incomplete_ = 0;

  bool active_ = false;
  std::uint32_t frameId_ = 0;
  std::vector<bool> seen_;
  std::size_t columns_ = 0;
  std::uint64_t firstTime_ = UINT64_MAX;  // the earliest column time of the scan in progress
  PointCloud cloud_;
  std::vector<std::uint64_t> times_;
};

// One IMU packet -> its samples (one for the legacy profile, several for ACCEL32_GYRO32_NMEA).
// Throws InputError("Ouster IMU packet of N bytes, expected M") for a packet of the wrong size.
std::vector<ImuSample> decodeImuPacket(const Metadata& metadata, const std::uint8_t* data, std::size_t size);

}  // namespace thermomap::drivers::ouster
