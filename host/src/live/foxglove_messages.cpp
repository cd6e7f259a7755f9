#include "host/foxglove_messages.hpp"

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

namespace thermomap::host::live {
namespace {

using nlohmann::json;

json time(std::uint64_t ns) { return {{"sec", ns / 1000000000u}, {"nsec", ns % 1000000000u}}; }
json vec3(const Eigen::Vector3d& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json quat(const Eigen::Quaterniond& q) { return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}; }
json pose(const Eigen::Isometry3d& T) { return {{"position", vec3(T.translation())}, {"orientation", quat(Eigen::Quaterniond(T.rotation()))}}; }

// JSON Schemas of the messages, as far as thermomap fills them.
const char* kTime = R"({"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}})";
const char* kVec3 = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})";
const char* kQuat =
    R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}})";

std::string schema(const json& properties, const std::string& title) {
  return json{{"title", title}, {"type", "object"}, {"properties", properties}}.dump();
}

json poseSchema() { return {{"type", "object"}, {"properties", {{"position", json::parse(kVec3)}, {"orientation", json::parse(kQuat)}}}}; }
json colorSchema() {
  return {{"type", "object"},
          {"properties", {{"r", {{"type", "number"}}}, {"g", {{"type", "number"}}}, {"b", {{"type", "number"}}}, {"a", {{"type", "number"}}}}}};
}

json color(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

}  // namespace

std::string base64(const std::uint8_t* d, std::size_t n) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = std::uint32_t(d[i]) << 16 | (i + 1 < n ? std::uint32_t(d[i + 1]) << 8 : 0u) |
                            (i + 2 < n ? std::uint32_t(d[i + 2]) : 0u);
    out += abc[(v >> 18) & 63u];
    out += abc[(v >> 12) & 63u];
    out += i + 1 < n ? abc[(v >> 6) & 63u] : '=';
    out += i + 2 < n ? abc[v & 63u] : '=';
  }
  return out;
}

std::vector<LiveChannel> channels() {
  const json field = {{"type", "object"},
                      {"properties", {{"name", {{"type", "string"}}}, {"offset", {{"type", "integer"}}}, {"type", {{"type", "integer"}}}}}};
  const json stamped = json::parse(kTime);
  const std::string pointCloud = schema({{"timestamp", stamped}, {"frame_id", {{"type", "string"}}}, {"pose", poseSchema()},
                                         {"point_stride", {{"type", "integer"}}}, {"fields", {{"type", "array"}, {"items", field}}},
                                         {"data", {{"type", "string"}, {"contentEncoding", "base64"}}}},
                                        "foxglove.PointCloud");
  const json cube = {{"type", "object"}, {"properties", {{"pose", poseSchema()}, {"size", json::parse(kVec3)}, {"color", colorSchema()}}}};
  const json text = {{"type", "object"},
                     {"properties", {{"pose", poseSchema()}, {"billboard", {{"type", "boolean"}}}, {"font_size", {{"type", "number"}}},
                                     {"scale_invariant", {{"type", "boolean"}}}, {"color", colorSchema()}, {"text", {{"type", "string"}}}}}};
  const json entity = {{"type", "object"},
                       {"properties", {{"timestamp", stamped}, {"frame_id", {{"type", "string"}}}, {"id", {{"type", "string"}}},
                                       {"lifetime", stamped}, {"frame_locked", {{"type", "boolean"}}},
                                       {"metadata", {{"type", "array"}}}, {"cubes", {{"type", "array"}, {"items", cube}}},
                                       {"texts", {{"type", "array"}, {"items", text}}}}}};
  const std::string sceneUpdateSchema = schema({{"deletions", {{"type", "array"}}}, {"entities", {{"type", "array"}, {"items", entity}}}},
                                               "foxglove.SceneUpdate");
  const std::string poses = schema({{"timestamp", stamped}, {"frame_id", {{"type", "string"}}},
                                    {"poses", {{"type", "array"}, {"items", poseSchema()}}}},
                                   "foxglove.PosesInFrame");
  const std::string transform = schema({{"timestamp", stamped}, {"parent_frame_id", {{"type", "string"}}},
                                        {"child_frame_id", {{"type", "string"}}}, {"translation", json::parse(kVec3)},
                                        {"rotation", json::parse(kQuat)}},
                                       "foxglove.FrameTransform");
  const std::string image = schema({{"timestamp", stamped}, {"frame_id", {{"type", "string"}}},
                                    {"data", {{"type", "string"}, {"contentEncoding", "base64"}}}, {"format", {{"type", "string"}}}},
                                   "foxglove.CompressedImage");
  const std::string stats = schema({{"voxels", {{"type", "integer"}}}, {"anomalies", {{"type", "integer"}}},
                                    {"frames", {{"type", "integer"}}}, {"frames_per_second", {{"type", "number"}}},
                                    {"coverage", {{"type", "number"}}}, {"finished", {{"type", "boolean"}}}},
                                   "thermomap.Stats");
  return {{kMap, "/map", "foxglove.PointCloud", pointCloud},
          {kAnomalies, "/anomalies", "foxglove.SceneUpdate", sceneUpdateSchema},
          {kTrajectory, "/trajectory", "foxglove.PosesInFrame", poses},
          {kRig, "/tf", "foxglove.FrameTransform", transform},
          {kFusedImage, "/fused_image", "foxglove.CompressedImage", image},
          {kStats, "/stats", "thermomap.Stats", stats}};
}

std::vector<std::string> pointClouds(const std::vector<MapPoint>& points, std::uint64_t stampNs, std::size_t maxPoints) {
  const json fields = json::array({{{"name", "x"}, {"offset", 0}, {"type", 7}},
                                   {{"name", "y"}, {"offset", 4}, {"type", 7}},
                                   {{"name", "z"}, {"offset", 8}, {"type", 7}},
                                   {{"name", "temperature"}, {"offset", 12}, {"type", 7}},
                                   {{"name", "hot_probability"}, {"offset", 16}, {"type", 7}},
                                   {{"name", "red"}, {"offset", 20}, {"type", 1}},
                                   {{"name", "green"}, {"offset", 21}, {"type", 1}},
                                   {{"name", "blue"}, {"offset", 22}, {"type", 1}}});
  std::vector<std::string> out;
  for (std::size_t first = 0; first < points.size() || (points.empty() && out.empty()); first += maxPoints) {
    const std::size_t n = std::min(maxPoints, points.size() - first);
    std::vector<std::uint8_t> data(n * kPointStride, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const MapPoint& p = points[first + i];
      const float v[5] = {p.position.x, p.position.y, p.position.z, std::isfinite(p.temperature) ? p.temperature : std::nanf(""),
                          p.hotProbability};
      std::uint8_t* row = data.data() + i * kPointStride;
      std::memcpy(row, v, sizeof v);
      row[20] = p.rgb.x, row[21] = p.rgb.y, row[22] = p.rgb.z;
    }
    out.push_back(json{{"timestamp", time(stampNs)}, {"frame_id", "map"}, {"pose", pose(Eigen::Isometry3d::Identity())},
                       {"point_stride", kPointStride}, {"fields", fields}, {"data", base64(data.data(), data.size())}}
                      .dump());
    if (points.empty()) break;
  }
  return out;
}

std::string sceneUpdate(const std::vector<Anomaly>& anomalies, std::uint64_t stampNs) {
  json entities = json::array();
  for (const Anomaly& a : anomalies) {
    const bool hot = a.kind == "hot";
    Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
    centre.translation() = 0.5 * (a.boxMin + a.boxMax);
    Eigen::Isometry3d label = centre;
    label.translation().z() = a.boxMax.z() + 0.3;
    char text[96];
    std::snprintf(text, sizeof text, "%d %s %.1f C", a.id, a.kind.c_str(), a.maxC);
    const Eigen::Vector3d size = (a.boxMax - a.boxMin).cwiseMax(Eigen::Vector3d::Constant(0.05));
    entities.push_back(
        {{"timestamp", time(stampNs)},
         {"frame_id", "map"},
         {"id", "anomaly-" + std::to_string(a.id)},
         {"lifetime", time(0)},
         {"frame_locked", false},
         {"metadata", json::array({{{"key", "kind"}, {"value", a.kind}},
                                   {{"key", "shape"}, {"value", a.shape}},
                                   {{"key", "max_temperature_C"}, {"value", std::isfinite(a.maxC) ? std::to_string(a.maxC) : "null"}},
                                   {{"key", "area_m2"}, {"value", std::to_string(a.areaM2)}}})},
         {"cubes", json::array({{{"pose", pose(centre)}, {"size", vec3(size)},
                                 {"color", hot ? color(1, 0.25, 0.2, 0.45) : color(0.25, 0.55, 1, 0.45)}}})},
         {"texts", json::array({{{"pose", pose(label)}, {"billboard", true}, {"font_size", 14}, {"scale_invariant", true},
                                 {"color", color(1, 1, 1, 1)}, {"text", text}}})}});
  }
  return json{{"deletions", json::array({{{"timestamp", time(stampNs)}, {"type", 1}, {"id", ""}}})}, {"entities", entities}}.dump();
}

std::string posesInFrame(const Trajectory& trajectory, std::uint64_t stampNs) {
  json poses = json::array();
  for (const StampedPose& p : trajectory.poses()) poses.push_back(pose(p.T));
  return json{{"timestamp", time(stampNs)}, {"frame_id", "map"}, {"poses", poses}}.dump();
}

std::string frameTransform(const Eigen::Isometry3d& T, std::uint64_t stampNs) {
  return json{{"timestamp", time(stampNs)}, {"parent_frame_id", "map"}, {"child_frame_id", "rig"},
              {"translation", vec3(T.translation())}, {"rotation", quat(Eigen::Quaterniond(T.rotation()))}}
      .dump();
}

std::string compressedImage(const std::vector<std::uint8_t>& jpeg, std::uint64_t stampNs) {
  return json{{"timestamp", time(stampNs)}, {"frame_id", "thermal"}, {"data", base64(jpeg.data(), jpeg.size())}, {"format", "jpeg"}}
      .dump();
}

}  // namespace thermomap::host::live
