// libFuzzer target: the Ouster packet decoders. The first byte picks a sensor (legacy 32-beam,
// RNG19 8-beam, RNG15 16-beam lidar; legacy or ACCEL32_GYRO32_NMEA IMU); the rest is cut into
// packets of that sensor's size (the remainder is one more, wrongly sized, packet) and decoded
// into scans through frame assembly.
#include <cstddef>
#include <cstdint>

#include "core/error.hpp"
#include "drivers/ouster/decoder.hpp"

using namespace thermomap;
using namespace thermomap::drivers::ouster;

namespace {

Metadata sensor(int kind) {
  Metadata m;
  m.columnsPerFrame = 128;
  m.columnsPerPacket = 16;
  m.pixelsPerColumn = kind == 0 ? 32 : kind == 1 ? 8 : 16;
  m.lidarProfile = kind == 0 ? LidarProfile::Legacy : kind == 1 ? LidarProfile::Rng19Rfl8Sig16Nir16 : LidarProfile::Rng15Rfl8Nir8;
  m.imuProfile = kind == 4 ? ImuProfile::Accel32Gyro32Nmea : ImuProfile::Legacy;
  m.imuMeasurementsPerPacket = kind == 4 ? 8 : 1;
  for (int b = 0; b < m.pixelsPerColumn; ++b) {
    m.beamAltitudeDeg.push_back(20.0 - 1.3 * b);
    m.beamAzimuthDeg.push_back(b % 2 ? 3.0 : -3.0);
  }
  m.lidarOriginToBeamOriginMm = 15.8;
  m.lidarToSensor(0, 0) = m.lidarToSensor(1, 1) = -1;
  m.lidarToSensor(2, 3) = 36.18;
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int kind = data[0] % 5;
  const Metadata m = sensor(kind);
  ++data;
  --size;
  if (kind >= 3) {
    const std::size_t n = m.imuPacketSize();
    for (std::size_t off = 0; off < size; off += n) {
      try {
        for (const ImuSample& s : decodeImuPacket(m, data + off, std::min(n, size - off)))
          if (!s.accel.allFinite() || !s.gyro.allFinite()) __builtin_trap();
      } catch (const InputError&) {
      }
    }
    return 0;
  }
  // One decoder per sensor, built once (its beam tables are the slow part); flush() below leaves
  // it as new for the next input.
  static LidarDecoder decoders[3] = {LidarDecoder(sensor(0)), LidarDecoder(sensor(1)), LidarDecoder(sensor(2))};
  LidarDecoder& decoder = decoders[kind];
  std::size_t points = 0;
  auto sink = [&](PointCloud&& c) {
    if (c.points.size() != c.timeOffset.size() || c.points.size() != c.ring.size()) __builtin_trap();
    points += c.size();
  };
  const std::size_t n = m.lidarPacketSize();
  for (std::size_t off = 0; off < size; off += n) decoder.addPacket(data + off, std::min(n, size - off), sink);
  decoder.flush(sink);
  return 0;
}
