#include "drivers/rig_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "core/yaml_section.hpp"

namespace thermomap::drivers {
namespace {

void readCamera(Section& s, RigCamera& cam, const std::string& extrinsicKey) {
  s.read("image_topic", cam.imageTopic);
  s.read("info_topic", cam.infoTopic);
  s.read("frame_id", cam.frameId);
  s.read("device", cam.device);
  if (!cam.device.empty() && (cam.device.rfind("aravis:", 0) != 0 || cam.device.size() == 7))
    s.fail(s.field("device"), "expected aravis:ADDRESS_OR_SERIAL, got '" + cam.device + "'");
  std::string encoding = encodingName(cam.encoding);
  s.read("encoding", encoding);
  try {
    cam.encoding = pixelFormatFromEncoding(encoding);
  } catch (const InputError&) {
    s.fail(s.field("encoding"), "unknown encoding '" + encoding + "'");
  }
  s.read("rate_hz", cam.rateHz);
  s.read("time_offset_ns", cam.timeOffset);
  s.read("noise", cam.noise);
  s.read("blur_sigma_px", cam.blurSigmaPx);
  s.read("image_width", cam.model.width);
  s.read("image_height", cam.model.height);
  CameraModel& m = cam.model;
  const std::vector<double> K = s.readMatrix("camera_matrix", 3, 3, {m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1});
  m.fx = K[0];
  m.cx = K[2];
  m.fy = K[4];
  m.cy = K[5];
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    s.fail(s.field("camera_matrix"), "must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  const std::vector<double> D = s.readMatrix("distortion_coefficients", 1, 5, {m.k1, m.k2, m.p1, m.p2, m.k3});
  m.k1 = D[0];
  m.k2 = D[1];
  m.p1 = D[2];
  m.p2 = D[3];
  m.k3 = D[4];
  cam.T_cam_L = s.readTransform(extrinsicKey, cam.T_cam_L);
}

// lidar.ouster: the live sensor's metadata file, ports and address (checked when recording).
void readOuster(Section& s, RigOuster& o) {
  s.read("metadata", o.metadata);
  s.read("bind_address", o.bindAddress);
  s.read("lidar_port", o.lidarPort);
  s.read("imu_port", o.imuPort);
  if (o.metadata.empty()) s.fail(s.field("metadata"), "missing: the path of the sensor metadata JSON");
  for (const auto& [key, port] : {std::pair{"lidar_port", o.lidarPort}, std::pair{"imu_port", o.imuPort}})
    if (port < -1 || port > 65535)
      s.fail(s.field(key), "must be a UDP port 0..65535 (0: any free port; -1 or absent: the metadata's), got " +
                               std::to_string(port));
  if (o.lidarPort == o.imuPort && o.lidarPort > 0)
    s.fail(s.field("imu_port"), "must differ from lidar_port (" + std::to_string(o.lidarPort) + ")");
}

// thermal.effects: the simulated camera's flat-field corrections, drift and vignetting.
void readThermalEffects(Section& s, ThermalCameraEffects& e) {
  s.read("ffc_min_interval_s", e.ffcMinIntervalS);
  s.read("ffc_max_interval_s", e.ffcMaxIntervalS);
  s.read("ffc_duration_s", e.ffcDurationS);
  s.read("drift_k", e.driftK);
  s.read("vignetting_k", e.vignettingK);
}

// lidar.returns: the simulated sensor's detection threshold and mixed pixels.
void readLidarReturns(Section& s, LidarReturnSettings& r) {
  s.read("detection_range_m", r.detectionRangeM);
  s.read("beam_divergence_deg", r.beamDivergenceDeg);
  s.read("mixed_pixel_probability", r.mixedProbability);
  s.read("mixed_pixel_min_separation_m", r.mixedMinSeparationM);
}

}  // namespace

Rig parseRigYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root || root.IsNull()) throw InputError(source + ": empty rig file");
  Section top(root, "", source);
  std::string lidarModel = "avia";
  if (top.has("lidar") && root["lidar"].IsMap() && root["lidar"]["model"]) {
    lidarModel = root["lidar"]["model"].Scalar();
  }
  if (lidarModel != "avia" && lidarModel != "spinning32")
    top.fail("lidar.model", "unknown model '" + lidarModel + "' (expected avia or spinning32)");
  Rig rig = defaultRig(lidarModel == "avia" ? LidarModel::Avia : LidarModel::Spinning32);

  if (top.has("imu")) {
    Section s = top.child("imu");
    s.read("topic", rig.imu.topic);
    s.read("frame_id", rig.imu.frameId);
    s.read("rate_hz", rig.imu.rateHz);
    s.read("gyroscope_noise_density", rig.imu.gyroNoise);
    s.read("accelerometer_noise_density", rig.imu.accelNoise);
    s.read("gyroscope_random_walk", rig.imu.gyroBiasWalk);
    s.read("accelerometer_random_walk", rig.imu.accelBiasWalk);
    s.finish();
  }
  if (top.has("lidar")) {
    Section s = top.child("lidar");
    std::string model;
    s.read("model", model);
    s.read("topic", rig.lidar.topic);
    s.read("frame_id", rig.lidar.frameId);
    s.read("rate_hz", rig.lidar.rateHz);
    s.read("points_per_second", rig.lidar.pointsPerSecond);
    s.read("range_noise", rig.lidar.rangeNoise);
    s.read("max_range", rig.lidar.maxRange);
    s.read("time_offset_ns", rig.lidar.timeOffset);
    rig.lidar.T_I_L = s.readTransform("T_I_L", rig.lidar.T_I_L);
    if (s.has("ouster")) {
      Section o = s.child("ouster");
      readOuster(o, rig.lidar.ouster);
      o.finish();
    }
    if (s.has("returns")) {
      Section r = s.child("returns");
      readLidarReturns(r, rig.lidar.returns);
      r.finish();
    }
    s.finish();
  }
  if (top.has("rgb")) {
    Section s = top.child("rgb");
    readCamera(s, rig.rgb, "T_C_L");
    s.finish();
  }
  if (top.has("thermal")) {
    Section s = top.child("thermal");
    readCamera(s, rig.thermal, "T_T_L");
    if (s.has("radiometry")) {
      Section r = s.child("radiometry");
      r.read("gain", rig.radiometry.gain);
      r.read("offset", rig.radiometry.offset);
      r.finish();
    }
    if (s.has("effects")) {
      Section e = s.child("effects");
      readThermalEffects(e, rig.thermalEffects);
      e.finish();
    }
    s.finish();
  }
  top.finish();
  try {
    rig.validate();
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
  return rig;
}

Rig readRigYaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open rig file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseRigYaml(ss.str(), path);
}

namespace {

// The shortest text that reads back to the same double (0.00017, not 0.00017000000000000001).
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void emitMatrix(YAML::Emitter& out, const std::string& key, int rows, int cols, const std::vector<double>& d) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << rows << YAML::Key << "cols" << YAML::Value << cols;
  std::vector<std::string> text;
  for (double v : d) text.push_back(number(v));
  out << YAML::Key << "data" << YAML::Value << YAML::Flow << text << YAML::EndMap;
}

void emitTransform(YAML::Emitter& out, const std::string& key, const Eigen::Isometry3d& T) {
  std::vector<double> d;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) d.push_back(T.matrix()(r, c));
  emitMatrix(out, key, 4, 4, d);
}

void emitCamera(YAML::Emitter& out, const RigCamera& c, const std::string& extrinsicKey) {
  out << YAML::Key << "image_topic" << YAML::Value << c.imageTopic;
  out << YAML::Key << "info_topic" << YAML::Value << c.infoTopic;
  out << YAML::Key << "frame_id" << YAML::Value << c.frameId;
  if (!c.device.empty()) out << YAML::Key << "device" << YAML::Value << c.device;  // only rigs with live cameras
  out << YAML::Key << "encoding" << YAML::Value << encodingName(c.encoding);
  out << YAML::Key << "rate_hz" << YAML::Value << number(c.rateHz);
  out << YAML::Key << "time_offset_ns" << YAML::Value << c.timeOffset;
  out << YAML::Key << "noise" << YAML::Value << number(c.noise);
  out << YAML::Key << "blur_sigma_px" << YAML::Value << number(c.blurSigmaPx);
  out << YAML::Key << "image_width" << YAML::Value << c.model.width;
  out << YAML::Key << "image_height" << YAML::Value << c.model.height;
  const CameraModel& m = c.model;
  emitMatrix(out, "camera_matrix", 3, 3, {m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1});
  emitMatrix(out, "distortion_coefficients", 1, 5, {m.k1, m.k2, m.p1, m.p2, m.k3});
  emitTransform(out, extrinsicKey, c.T_cam_L);
}

}  // namespace

std::string rigToYaml(const Rig& rig) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "topic" << YAML::Value << rig.imu.topic;
  out << YAML::Key << "frame_id" << YAML::Value << rig.imu.frameId;
  out << YAML::Key << "rate_hz" << YAML::Value << number(rig.imu.rateHz);
  out << YAML::Key << "gyroscope_noise_density" << YAML::Value << number(rig.imu.gyroNoise);
  out << YAML::Key << "accelerometer_noise_density" << YAML::Value << number(rig.imu.accelNoise);
  out << YAML::Key << "gyroscope_random_walk" << YAML::Value << number(rig.imu.gyroBiasWalk);
  out << YAML::Key << "accelerometer_random_walk" << YAML::Value << number(rig.imu.accelBiasWalk);
  out << YAML::EndMap;
  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << lidarModelName(rig.lidar.model);
  out << YAML::Key << "topic" << YAML::Value << rig.lidar.topic;
  out << YAML::Key << "frame_id" << YAML::Value << rig.lidar.frameId;
  out << YAML::Key << "rate_hz" << YAML::Value << number(rig.lidar.rateHz);
  out << YAML::Key << "points_per_second" << YAML::Value << number(rig.lidar.pointsPerSecond);
  out << YAML::Key << "range_noise" << YAML::Value << number(rig.lidar.rangeNoise);
  out << YAML::Key << "max_range" << YAML::Value << number(rig.lidar.maxRange);
  out << YAML::Key << "time_offset_ns" << YAML::Value << rig.lidar.timeOffset;
  emitTransform(out, "T_I_L", rig.lidar.T_I_L);
  const LidarReturnSettings& lr = rig.lidar.returns;
  out << YAML::Key << "returns" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "detection_range_m" << YAML::Value << number(lr.detectionRangeM);
  out << YAML::Key << "beam_divergence_deg" << YAML::Value << number(lr.beamDivergenceDeg);
  out << YAML::Key << "mixed_pixel_probability" << YAML::Value << number(lr.mixedProbability);
  out << YAML::Key << "mixed_pixel_min_separation_m" << YAML::Value << number(lr.mixedMinSeparationM);
  out << YAML::EndMap;
  if (!rig.lidar.ouster.metadata.empty()) {  // only rigs with a live Ouster
    const RigOuster& o = rig.lidar.ouster;
    out << YAML::Key << "ouster" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "metadata" << YAML::Value << o.metadata;
    out << YAML::Key << "bind_address" << YAML::Value << o.bindAddress;
    out << YAML::Key << "lidar_port" << YAML::Value << o.lidarPort;
    out << YAML::Key << "imu_port" << YAML::Value << o.imuPort;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "rgb" << YAML::Value << YAML::BeginMap;
  emitCamera(out, rig.rgb, "T_C_L");
  out << YAML::EndMap;
  out << YAML::Key << "thermal" << YAML::Value << YAML::BeginMap;
  emitCamera(out, rig.thermal, "T_T_L");
  out << YAML::Key << "radiometry" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "gain" << YAML::Value << number(rig.radiometry.gain);
  out << YAML::Key << "offset" << YAML::Value << number(rig.radiometry.offset);
  out << YAML::EndMap;
  const ThermalCameraEffects& e = rig.thermalEffects;
  out << YAML::Key << "effects" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "ffc_min_interval_s" << YAML::Value << number(e.ffcMinIntervalS);
  out << YAML::Key << "ffc_max_interval_s" << YAML::Value << number(e.ffcMaxIntervalS);
  out << YAML::Key << "ffc_duration_s" << YAML::Value << number(e.ffcDurationS);
  out << YAML::Key << "drift_k" << YAML::Value << number(e.driftK);
  out << YAML::Key << "vignetting_k" << YAML::Value << number(e.vignettingK);
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::EndMap;
  return std::string("# thermomap rig: T_A_B maps frame B to A; degC = gain * count + offset\n") + out.c_str() + "\n";
}

void writeRigYaml(const std::string& path, const Rig& rig) {
  const std::string text = rigToYaml(rig);
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace thermomap::drivers
