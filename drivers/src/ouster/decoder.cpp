#include "drivers/ouster/decoder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.hpp"

namespace thermomap::drivers::ouster {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStandardGravity = 9.80665;

template <class T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

std::size_t pixelSize(LidarProfile p) { return p == LidarProfile::Rng15Rfl8Nir8 ? 4 : 12; }

}  // namespace

LidarDecoder::LidarDecoder(const Metadata& m) : meta_(m), packetSize_(m.lidarPacketSize()) {
  const auto cols = static_cast<std::size_t>(m.columnsPerFrame), beams = static_cast<std::size_t>(m.pixelsPerColumn);
  if (m.lidarProfile == LidarProfile::Unsupported)
    throw InputError("Ouster lidar profile " + m.lidarProfileName +
                     " is not supported (LEGACY, RNG19_RFL8_SIG16_NIR16, RNG15_RFL8_NIR8)");
  if (m.beamAltitudeDeg.size() != beams || m.beamAzimuthDeg.size() != beams)
    throw InputError("Ouster metadata: beam angle arrays do not match pixels_per_column");
  direction_.resize(cols * beams * 3);
  origin_.resize(cols * beams * 3);
  const Eigen::Matrix3d R = m.lidarToSensor.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = m.lidarToSensor.topRightCorner<3, 1>() * 1e-3;
  const double n = m.lidarOriginToBeamOriginMm * 1e-3, zOffset = m.beamOriginZMm * 1e-3;
  // The Ouster manual's range-to-XYZ: for column (measurement id) c and beam b,
  //   p = (r - n) [cos(enc + az) cos(alt), sin(enc + az) cos(alt), sin(alt)] + [n cos(enc), n sin(enc), z0],
  // enc = 2 pi (1 - c / columns), az = -azimuth angle, alt = altitude angle; then into the sensor frame.
  for (std::size_t c = 0; c < cols; ++c) {
    const double enc = 2 * kPi * (1.0 - static_cast<double>(c) / static_cast<double>(cols));
    for (std::size_t b = 0; b < beams; ++b) {
      const double az = -m.beamAzimuthDeg[b] * kPi / 180, alt = m.beamAltitudeDeg[b] * kPi / 180;
      const Eigen::Vector3d dir = R * Eigen::Vector3d(std::cos(enc + az) * std::cos(alt),
                                                      std::sin(enc + az) * std::cos(alt), std::sin(alt));
      const Eigen::Vector3d origin = R * Eigen::Vector3d(n * std::cos(enc), n * std::sin(enc), zOffset) + t;
      for (int k = 0; k < 3; ++k) {
        direction_[(c * beams + b) * 3 + static_cast<std::size_t>(k)] = static_cast<float>(dir[k]);
        origin_[(c * beams + b) * 3 + static_cast<std::size_t>(k)] = static_cast<float>(origin[k]);
      }
    }
  }
  beamOffset_.assign(1, static_cast<float>(n));
  seen_.assign(cols, false);
}

void LidarDecoder::addPacket(const std::uint8_t* data, std::size_t size, const ScanSink& sink) {
  if (size != packetSize_) {
    ++skipped_["Ouster lidar packet of " + std::to_string(size) + " bytes, expected " + std::to_string(packetSize_) +
               " for " + name(meta_.lidarProfile)];
    return;
  }
  const auto beams = static_cast<std::size_t>(meta_.pixelsPerColumn);
  if (meta_.lidarProfile == LidarProfile::Legacy) {
    const std::size_t block = 16 + 12 * beams + 4;
    for (int c = 0; c < meta_.columnsPerPacket; ++c) {
      const std::uint8_t* b = data + static_cast<std::size_t>(c) * block;
      if (load<std::uint32_t>(b + block - 4) != 0xFFFFFFFFu) {
        ++skipped_["Ouster column marked invalid"];
        continue;
      }
      const std::uint32_t frame = load<std::uint16_t>(b + 10);
      if (active_ && frame != frameId_) emit(sink);
      active_ = true;
      frameId_ = frame;
      addColumn(b + 16, load<std::uint64_t>(b), load<std::uint16_t>(b + 8));
    }
    return;
  }
  if (load<std::uint16_t>(data) != 1) {
    ++skipped_["Ouster packet of a type other than lidar on the lidar stream"];
    return;
  }
  const std::uint32_t frame = load<std::uint16_t>(data + 2);
  if (active_ && frame != frameId_) emit(sink);
  active_ = true;
  frameId_ = frame;
  const std::size_t column = 12 + pixelSize(meta_.lidarProfile) * beams;
  for (int c = 0; c < meta_.columnsPerPacket; ++c) {
    const std::uint8_t* b = data + 32 + static_cast<std::size_t>(c) * column;
    if ((load<std::uint16_t>(b + 10) & 1u) == 0) {
      ++skipped_["Ouster column marked invalid"];
      continue;
    }
    addColumn(b + 12, load<std::uint64_t>(b), load<std::uint16_t>(b + 8));
  }
}

void LidarDecoder::addColumn(const std::uint8_t* pixels, std::uint64_t timestamp, std::uint32_t mid) {
  if (mid >= static_cast<std::uint32_t>(meta_.columnsPerFrame)) {
    ++skipped_["Ouster column with a measurement id beyond columns_per_frame"];
    return;
  }
  if (seen_[mid]) {
    ++skipped_["Ouster column repeated within a frame"];
    return;
  }
  if (timestamp > static_cast<std::uint64_t>(INT64_MAX / 2)) {
    ++skipped_["Ouster column with an impossible timestamp"];
    return;
  }
  seen_[mid] = true;
  ++columns_;
  const auto beams = static_cast<std::size_t>(meta_.pixelsPerColumn);
  if (cloud_.points.capacity() == 0) {  // a new scan: room for a whole frame, no regrowth
    const std::size_t frame = static_cast<std::size_t>(meta_.columnsPerFrame) * beams;
    cloud_.points.reserve(frame);
    cloud_.intensity.reserve(frame);
    cloud_.ring.reserve(frame);
    times_.reserve(frame);
  }
  const float n = beamOffset_[0];
  for (std::size_t b = 0; b < beams; ++b) {
    std::uint32_t rangeMm = 0;
    float intensity = 0;
    switch (meta_.lidarProfile) {
      case LidarProfile::Legacy: {
        const std::uint8_t* p = pixels + 12 * b;
        rangeMm = load<std::uint32_t>(p) & 0xFFFFFu;
        intensity = load<std::uint16_t>(p + 6);
        break;
      }
      case LidarProfile::Rng19Rfl8Sig16Nir16: {
        const std::uint8_t* p = pixels + 12 * b;
        rangeMm = load<std::uint32_t>(p) & 0x7FFFFu;
        intensity = load<std::uint16_t>(p + 6);
        break;
      }
      case LidarProfile::Rng15Rfl8Nir8: {
        const std::uint8_t* p = pixels + 4 * b;
        rangeMm = (load<std::uint16_t>(p) & 0x7FFFu) * 8u;
        intensity = p[2];
        break;
      }
      case LidarProfile::Unsupported: break;
    }
    if (rangeMm == 0) continue;  // no return
    const float r = static_cast<float>(rangeMm) * 1e-3f - n;
    const std::size_t k = (static_cast<std::size_t>(mid) * beams + b) * 3;
    cloud_.points.emplace_back(r * direction_[k] + origin_[k], r * direction_[k + 1] + origin_[k + 1],
                               r * direction_[k + 2] + origin_[k + 2]);
    cloud_.intensity.push_back(intensity);
    cloud_.ring.push_back(static_cast<std::uint16_t>(b));
    times_.push_back(timestamp);
  }
  firstTime_ = std::min(firstTime_, timestamp);
}

void LidarDecoder::emit(const ScanSink& sink) {
  if (columns_ > 0) {
    PointCloud out = std::move(cloud_);
    out.stamp = static_cast<Nanoseconds>(firstTime_);
    out.timeOffset.resize(times_.size());
    bool tooLong = false;
    for (std::size_t i = 0; i < times_.size(); ++i) {
      const std::uint64_t d = times_[i] - static_cast<std::uint64_t>(out.stamp);
      tooLong |= d > 0xFFFFFFFFull;
      out.timeOffset[i] = static_cast<std::uint32_t>(std::min<std::uint64_t>(d, 0xFFFFFFFFull));
    }
    if (tooLong) {
      ++skipped_["Ouster scan whose column times span more than 4.29 s"];
    } else {
      ++scans_;
      if (columns_ < static_cast<std::size_t>(meta_.columnsPerFrame)) ++incomplete_;
      sink(std::move(out));
    }
  }
  cloud_ = PointCloud{};
  times_.clear();
  std::fill(seen_.begin(), seen_.end(), false);
  columns_ = 0;
  firstTime_ = UINT64_MAX;
  active_ = false;
}

void LidarDecoder::flush(const ScanSink& sink) { emit(sink); }

std::vector<ImuSample> decodeImuPacket(const Metadata& m, const std::uint8_t* data, std::size_t size) {
  const std::size_t expected = m.imuPacketSize();
  if (size != expected)
    throw InputError("Ouster IMU packet of " + std::to_string(size) + " bytes, expected " + std::to_string(expected));
  const Eigen::Matrix3d R = m.imuToSensor.topLeftCorner<3, 3>();
  auto vec = [](const std::uint8_t* p) {
    return Eigen::Vector3d(static_cast<double>(load<float>(p)), static_cast<double>(load<float>(p + 4)),
                           static_cast<double>(load<float>(p + 8)));
  };
  std::vector<ImuSample> out;
  auto push = [&](std::uint64_t ts, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro) {
    if (!accel.allFinite() || !gyro.allFinite() || ts > static_cast<std::uint64_t>(INT64_MAX / 2)) return;
    out.push_back({static_cast<Nanoseconds>(ts), R * gyro, R * accel});
  };
  if (m.imuProfile == ImuProfile::Legacy) {
    // [0] diagnostic time, [8] accel read time, [16] gyro read time, [24] accel xyz (g), [36] gyro xyz (deg/s).
    push(load<std::uint64_t>(data + 16), vec(data + 24) * kStandardGravity, vec(data + 36) * (kPi / 180));
    return out;
  }
  // ACCEL32_GYRO32_NMEA: a 32-byte header and the NMEA field, then measurements of 36 bytes
  // (timestamp, counter, status, accel xyz in m/s^2, gyro xyz in rad/s), then a footer.
  for (int k = 0; k < m.imuMeasurementsPerPacket; ++k) {
    const std::uint8_t* p = data + 132 + 36 * static_cast<std::size_t>(k);
    if ((load<std::uint16_t>(p + 10) & 1u) == 0) continue;
    push(load<std::uint64_t>(p), vec(p + 12), vec(p + 24));
  }
  return out;
}

}  // namespace thermomap::drivers::ouster
