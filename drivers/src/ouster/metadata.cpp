#include "drivers/ouster/metadata.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"

namespace thermomap::drivers::ouster {
namespace {

using nlohmann::json;

// A key at the top level (firmware 2.x) or inside one of the nested sections.
const json* find(const json& j, const char* key, std::initializer_list<const char*> sections) {
  if (j.contains(key)) return &j[key];
  for (const char* s : sections)
    if (j.contains(s) && j[s].is_object() && j[s].contains(key)) return &j[s][key];
  return nullptr;
}

struct Reader {
  const json& root;
  const std::string& source;

  const json& need(const char* key, std::initializer_list<const char*> sections) const {
    const json* v = find(root, key, sections);
    if (!v) throw InputError(source + ": Ouster metadata has no " + key);
    return *v;
  }
  int positiveInt(const char* key, std::initializer_list<const char*> sections) const {
    const json& v = need(key, sections);
    if (!v.is_number_integer() || v.get<long long>() <= 0 || v.get<long long>() > 65536)
      throw InputError(source + ": Ouster metadata " + key + " is not a positive integer");
    return v.get<int>();
  }
  std::vector<double> numbers(const json& v, const char* key, std::size_t n) const {
    if (!v.is_array() || (n && v.size() != n))
      throw InputError(source + ": Ouster metadata " + key + " is not an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (const json& e : v) {
      if (!e.is_number()) throw InputError(source + ": Ouster metadata " + key + " holds a non-number");
      out.push_back(e.get<double>());
    }
    return out;
  }
  Eigen::Matrix4d matrix(const char* key, std::initializer_list<const char*> sections) const {
    const json* v = find(root, key, sections);
    if (!v) return Eigen::Matrix4d::Identity();
    const std::vector<double> m = numbers(*v, key, 16);
    Eigen::Matrix4d out;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out(r, c) = m[static_cast<std::size_t>(4 * r + c)];
    return out;
  }
};

}  // namespace

const char* name(LidarProfile p) {
  switch (p) {
    case LidarProfile::Legacy: return "LEGACY";
    case LidarProfile::Rng19Rfl8Sig16Nir16: return "RNG19_RFL8_SIG16_NIR16";
    case LidarProfile::Rng15Rfl8Nir8: return "RNG15_RFL8_NIR8";
    case LidarProfile::Unsupported: return "unsupported";
  }
  return "unknown";
}

std::size_t Metadata::lidarPacketSize() const {
  const auto cols = static_cast<std::size_t>(columnsPerPacket), px = static_cast<std::size_t>(pixelsPerColumn);
  switch (lidarProfile) {
    case LidarProfile::Legacy: return cols * (16 + 12 * px + 4);
    case LidarProfile::Rng19Rfl8Sig16Nir16: return 32 + cols * (12 + 12 * px) + 32;
    case LidarProfile::Rng15Rfl8Nir8: return 32 + cols * (12 + 4 * px) + 32;
    case LidarProfile::Unsupported: return 0;
  }
  return 0;
}

std::size_t Metadata::imuPacketSize() const {
  return imuProfile == ImuProfile::Legacy ? 48 : 132 + 36 * static_cast<std::size_t>(imuMeasurementsPerPacket) + 32;
}

Metadata parseMetadata(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(source + ": not JSON: " + e.what());
  }
  if (!root.is_object()) throw InputError(source + ": Ouster metadata is not a JSON object");
  const Reader r{root, source};
  Metadata m;
  if (const json* p = find(root, "prod_line", {"sensor_info"}); p && p->is_string()) m.productLine = p->get<std::string>();
  const std::initializer_list<const char*> format = {"data_format", "lidar_data_format"};
  const json* df = nullptr;
  for (const char* s : format)
    if (root.contains(s) && root[s].is_object()) df = &root[s];
  if (!df) throw InputError(source + ": Ouster metadata has no data_format / lidar_data_format");
  const Reader f{*df, source};
  m.columnsPerFrame = f.positiveInt("columns_per_frame", {});
  m.columnsPerPacket = f.positiveInt("columns_per_packet", {});
  m.pixelsPerColumn = f.positiveInt("pixels_per_column", {});
  if (m.columnsPerPacket > m.columnsPerFrame) throw InputError(source + ": Ouster columns_per_packet > columns_per_frame");
  // Real sensors have at most 2048 columns and 128 beams; the bounds keep a corrupt file from
  // asking for gigabytes of beam tables.
  if (m.columnsPerFrame > 4096) throw InputError(source + ": Ouster columns_per_frame above 4096");
  if (m.pixelsPerColumn > 512) throw InputError(source + ": Ouster pixels_per_column above 512");
  const json* profile = find(*df, "udp_profile_lidar", {});
  if (!profile) profile = find(root, "udp_profile_lidar", {"config_params"});
  const std::string lidarProfile = profile && profile->is_string() ? profile->get<std::string>() : "LEGACY";
  if (lidarProfile == "LEGACY") m.lidarProfile = LidarProfile::Legacy;
  else if (lidarProfile == "RNG19_RFL8_SIG16_NIR16") m.lidarProfile = LidarProfile::Rng19Rfl8Sig16Nir16;
  else if (lidarProfile == "RNG15_RFL8_NIR8") m.lidarProfile = LidarProfile::Rng15Rfl8Nir8;
  else m.lidarProfile = LidarProfile::Unsupported;
  m.lidarProfileName = lidarProfile;
  const json* imuProfile = find(*df, "udp_profile_imu", {});
  if (!imuProfile) imuProfile = find(root, "udp_profile_imu", {"config_params"});
  const std::string imu = imuProfile && imuProfile->is_string() ? imuProfile->get<std::string>() : "LEGACY";
  if (imu == "LEGACY") m.imuProfile = ImuProfile::Legacy;
  else if (imu == "ACCEL32_GYRO32_NMEA") m.imuProfile = ImuProfile::Accel32Gyro32Nmea;
  else throw InputError(source + ": Ouster IMU profile " + imu + " is not supported (LEGACY, ACCEL32_GYRO32_NMEA)");
  if (const json* n = find(root, "imu_measurements_per_packet", {"imu_data_format"}); n && n->is_number_integer())
    m.imuMeasurementsPerPacket = std::max(1, std::min(n->get<int>(), 1024));
  else if (m.imuProfile == ImuProfile::Accel32Gyro32Nmea)
    m.imuMeasurementsPerPacket = 8;
  const auto beams = static_cast<std::size_t>(m.pixelsPerColumn);
  m.beamAltitudeDeg = r.numbers(r.need("beam_altitude_angles", {"beam_intrinsics"}), "beam_altitude_angles", beams);
  m.beamAzimuthDeg = r.numbers(r.need("beam_azimuth_angles", {"beam_intrinsics"}), "beam_azimuth_angles", beams);
  const json& n = r.need("lidar_origin_to_beam_origin_mm", {"beam_intrinsics"});
  if (!n.is_number()) throw InputError(source + ": Ouster metadata lidar_origin_to_beam_origin_mm is not a number");
  m.lidarOriginToBeamOriginMm = n.get<double>();
  m.beamOriginZMm = r.matrix("beam_to_lidar_transform", {"beam_intrinsics"})(2, 3);
  m.lidarToSensor = r.matrix("lidar_to_sensor_transform", {"lidar_intrinsics"});
  m.imuToSensor = r.matrix("imu_to_sensor_transform", {"imu_intrinsics"});
  const json* mode = find(root, "lidar_mode", {"config_params"});
  if (mode && mode->is_string()) {
    const std::string s = mode->get<std::string>();
    const auto x = s.find('x');
    if (x != std::string::npos) m.framesPerSecond = std::atof(s.c_str() + x + 1);
  }
  if (const json* fps = find(*df, "fps", {}); fps && fps->is_number()) m.framesPerSecond = fps->get<double>();
  if (!(m.framesPerSecond > 0 && m.framesPerSecond <= 100)) m.framesPerSecond = 10;
  if (const json* p = find(root, "udp_port_lidar", {"config_params"}); p && p->is_number_integer() && p->get<int>() > 0)
    m.udpPortLidar = p->get<int>();
  if (const json* p = find(root, "udp_port_imu", {"config_params"}); p && p->is_number_integer() && p->get<int>() > 0)
    m.udpPortImu = p->get<int>();
  return m;
}

Metadata loadMetadata(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open Ouster metadata");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseMetadata(ss.str(), path);
}

}  // namespace thermomap::drivers::ouster
