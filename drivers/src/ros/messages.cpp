#include "ros/messages.hpp"

#include <cmath>

#include "core/error.hpp"
#include "ros/wire.hpp"

namespace thermomap::drivers::ros {
namespace {

Eigen::Vector3d vector3(WireReader& r) {
  const double x = r.pod<double>(), y = r.pod<double>(), z = r.pod<double>();
  return {x, y, z};
}

void skipDoubles(WireReader& r, std::size_t n) { r.fixed(8 * n); }

}  // namespace

ImuSample decodeImu(const std::uint8_t* data, std::size_t size) {
  WireReader r(data, size, "sensor_msgs/Imu");
  ImuSample s;
  s.stamp = readHeader(r).stamp;
  skipDoubles(r, 4 + 9);  // orientation, its covariance
  s.gyro = vector3(r);
  skipDoubles(r, 9);
  s.accel = vector3(r);
  skipDoubles(r, 9);
  if (!s.gyro.allFinite() || !s.accel.allFinite()) throw InputError("Imu with non-finite values");
  return s;
}

DecodedCloud decodePointCloud2Message(const std::uint8_t* data, std::size_t size, const PointCloud2Options& options) {
  WireReader r(data, size, "sensor_msgs/PointCloud2");
  PointCloud2Layout layout;
  layout.stamp = readHeader(r).stamp;
  layout.height = r.pod<std::uint32_t>();
  layout.width = r.pod<std::uint32_t>();
  const std::uint32_t nFields = r.arrayLength();
  // Each field takes at least 13 bytes: a bound on the count before reserving for it.
  if (nFields > r.remaining() / 13) throw InputError("truncated sensor_msgs/PointCloud2");
  layout.fields.resize(nFields);
  for (PointField& f : layout.fields) {
    f.name = r.string();
    f.offset = r.pod<std::uint32_t>();
    f.datatype = r.pod<std::uint8_t>();
    f.count = r.pod<std::uint32_t>();
  }
  layout.isBigEndian = r.pod<std::uint8_t>() != 0;
  layout.pointStep = r.pod<std::uint32_t>();
  layout.rowStep = r.pod<std::uint32_t>();
  const Bytes bytes = r.bytes(1);
  return decodePointCloud2(layout, bytes.data, bytes.size, options);
}

PointCloud decodeLivoxCustom(const std::uint8_t* data, std::size_t size) {
  WireReader r(data, size, "livox_ros_driver/CustomMsg");
  PointCloud c;
  c.stamp = readHeader(r).stamp;
  r.pod<std::uint64_t>();  // timebase: the header stamp is the same instant on the ROS clock
  r.pod<std::uint32_t>();  // point_num, repeated by the array length below
  r.pod<std::uint8_t>();   // lidar_id
  r.fixed(3);              // rsvd
  constexpr std::size_t kPointSize = 4 + 12 + 3;
  const Bytes points = r.bytes(kPointSize);
  const std::size_t n = points.size / kPointSize;
  c.points.reserve(n);
  c.intensity.reserve(n);
  c.timeOffset.reserve(n);
  c.ring.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    WireReader p(points.data + i * kPointSize, kPointSize, "livox_ros_driver/CustomPoint");
    const std::uint32_t offset = p.pod<std::uint32_t>();
    const float x = p.pod<float>(), y = p.pod<float>(), z = p.pod<float>();
    const std::uint8_t reflectivity = p.pod<std::uint8_t>();
    p.pod<std::uint8_t>();  // tag
    const std::uint8_t line = p.pod<std::uint8_t>();
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || (x == 0 && y == 0 && z == 0)) continue;
    c.points.emplace_back(x, y, z);
    c.intensity.push_back(reflectivity);
    c.timeOffset.push_back(offset);
    c.ring.push_back(line);
  }
  return c;
}

CameraInfo decodeCameraInfo(const std::uint8_t* data, std::size_t size) {
  WireReader r(data, size, "sensor_msgs/CameraInfo");
  CameraInfo info;
  info.stamp = readHeader(r).stamp;
  const std::uint32_t height = r.pod<std::uint32_t>(), width = r.pod<std::uint32_t>();
  const std::string model = r.string();
  const Bytes dBytes = r.bytes(8);
  double K[9];
  for (double& k : K) k = r.pod<double>();
  skipDoubles(r, 9 + 12);  // R, P
  if (model != "plumb_bob" && !(model.empty() && dBytes.size == 0))
    throw InputError("CameraInfo distortion model '" + model + "' is not plumb_bob");
  const std::size_t nD = dBytes.size / 8;
  if (nD != 0 && nD != 4 && nD != 5) throw InputError("CameraInfo plumb_bob with a D of neither 4 nor 5 values");
  double D[5] = {0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < nD; ++i) std::memcpy(&D[i], dBytes.data + 8 * i, 8);
  if (width == 0 || height == 0 || width > 1u << 20 || height > 1u << 20)
    throw InputError("CameraInfo with zero or absurd image size");
  CameraModel& c = info.model;
  c.width = static_cast<int>(width);
  c.height = static_cast<int>(height);
  c.fx = K[0];
  c.cx = K[2];
  c.fy = K[4];
  c.cy = K[5];
  c.k1 = D[0];
  c.k2 = D[1];
  c.p1 = D[2];
  c.p2 = D[3];
  c.k3 = D[4];
  try {
    c.validate();
  } catch (const InputError&) {
    throw InputError("CameraInfo with an unusable camera matrix");
  }
  return info;
}

std::string decodeString(const std::uint8_t* data, std::size_t size) {
  WireReader r(data, size, "std_msgs/String");
  return r.string();
}

std::vector<std::uint8_t> decodePacket(const std::uint8_t* data, std::size_t size) {
  WireReader r(data, size, "ouster_ros/PacketMsg");
  const Bytes b = r.bytes(1);
  return std::vector<std::uint8_t>(b.data, b.data + b.size);
}

bool isSensorType(const std::string& type) {
  return type == "sensor_msgs/Imu" || type == "sensor_msgs/PointCloud2" || type == "livox_ros_driver/CustomMsg" ||
         type == "livox_ros_driver2/CustomMsg" || type == "sensor_msgs/Image" ||
         type == "sensor_msgs/CompressedImage" || type == "sensor_msgs/CameraInfo";
}

SensorMessage decodeSensorMessage(const std::string& topic, const std::string& type, const std::uint8_t* data,
                                  std::size_t size, const PointCloud2Options& options, DecodeNotes& notes) {
  SensorMessage m;
  m.topic = topic;
  if (type == "sensor_msgs/Imu") {
    m.data = decodeImu(data, size);
  } else if (type == "sensor_msgs/PointCloud2") {
    DecodedCloud d = decodePointCloud2Message(data, size, options);
    if (d.timeSource == PointTimeSource::Azimuth)
      notes.warning = "PointCloud2 without a time field: per-point time from the azimuth (clockwise, " +
                      std::to_string(options.azimuthScanPeriod) + " s per turn)";
    m.data = std::move(d.cloud);
  } else if (type == "livox_ros_driver/CustomMsg" || type == "livox_ros_driver2/CustomMsg") {
    m.data = decodeLivoxCustom(data, size);
  } else if (type == "sensor_msgs/Image") {
    m.data = decodeImage(data, size);
  } else if (type == "sensor_msgs/CompressedImage") {
    m.data = decodeCompressedImage(data, size);
  } else if (type == "sensor_msgs/CameraInfo") {
    m.data = decodeCameraInfo(data, size);
  } else {
    throw InputError("unsupported message type " + type);
  }
  return m;
}

}  // namespace thermomap::drivers::ros
