#pragma once
// The Ouster sensor metadata JSON (what the sensor's get_metadata returns and the Ouster tools
// save beside a capture): packet profiles and sizes, beam intrinsics, frame transforms, ports.
// Both layouts are read: the flat one of firmware 2.x and the nested one (beam_intrinsics,
// lidar_data_format, config_params, ...) of later firmware and the SDK.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace thermomap::drivers::ouster {

enum class LidarProfile {
  Legacy,               // column blocks with 12-byte pixels, range 20 bits in mm
  Rng19Rfl8Sig16Nir16,  // single return, 12-byte pixels, range 19 bits in mm
  Rng15Rfl8Nir8,        // low data rate, 4-byte pixels, range 15 bits in 8 mm units
  Unsupported,          // another profile: the IMU still decodes, the lidar decoder refuses it
};
enum class ImuProfile {
  Legacy,             // 48 bytes: three timestamps, accel in g, gyro in deg/s
  Accel32Gyro32Nmea,  // 32-byte header, NMEA, 8 measurements in m/s^2 and rad/s, CRC
};

const char* name(LidarProfile p);

struct Metadata {
  std::string productLine;  // "OS-1-32-G"
  int columnsPerFrame = 0, columnsPerPacket = 0, pixelsPerColumn = 0;
  double framesPerSecond = 10;
  LidarProfile lidarProfile = LidarProfile::Legacy;
  std::string lidarProfileName = "LEGACY";
  ImuProfile imuProfile = ImuProfile::Legacy;
  int imuMeasurementsPerPacket = 1;
  std::vector<double> beamAltitudeDeg, beamAzimuthDeg;  // one per pixel row (beam)
  double lidarOriginToBeamOriginMm = 0;
  double beamOriginZMm = 0;  // beam_to_lidar_transform's z translation (0 where absent)
  Eigen::Matrix4d lidarToSensor = Eigen::Matrix4d::Identity();  // translation in mm
  Eigen::Matrix4d imuToSensor = Eigen::Matrix4d::Identity();    // translation in mm
  int udpPortLidar = 7502, udpPortImu = 7503;

  std::size_t lidarPacketSize() const;
  std::size_t imuPacketSize() const;
};

// Throws InputError naming `source` and the field that is missing or wrong.
Metadata parseMetadata(const std::string& json, const std::string& source);
Metadata loadMetadata(const std::string& path);

}  // namespace thermomap::drivers::ouster
