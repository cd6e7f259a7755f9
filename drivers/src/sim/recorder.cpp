#include "drivers/sim/recorder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/ply.hpp"
#include "drivers/bag_output.hpp"
#include "drivers/bag_writer.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/playback.hpp"
#include "drivers/sim/scene_zones.hpp"

namespace thermomap::drivers::sim {
namespace {

std::string hhmm(double hour) {
  const int minutes = static_cast<int>(std::lround(hour * 60));
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02d:%02d", (minutes / 60) % 24, minutes % 60);
  return buf;
}

// scene.ply's header (docs/formats.md): the grid vertices with their truth, then the triangles.
ply::Header sceneHeader(const Simulator& sim, std::size_t vertices, std::size_t faces) {
  using ply::Type;
  ply::Element vertex{"vertex", vertices, {}};
  const auto add = [&](const char* name, Type type) { vertex.properties.push_back({name, type, std::nullopt}); };
  for (const char* name : {"x", "y", "z", "temperature"}) add(name, Type::Float32);
  for (const char* name : {"red", "green", "blue"}) add(name, Type::UInt8);
  add("apparent_temperature", Type::Float32);
  for (const char* name : {"seen_red", "seen_green", "seen_blue"}) add(name, Type::UInt8);
  const ply::Element face{"face", faces, {{"vertex_indices", Type::Int32, Type::UInt8}}};
  const std::string comment = "thermomap simulated scene '" + sim.setup().name + "' at " + hhmm(sim.options().hour) +
                              ", world frame W, temperature in degrees C (apparent_temperature: as a thermal camera "
                              "with emissivity 1 reads it; seen_*: the noise-free 8-bit levels the RGB camera records)";
  return {ply::Format::BinaryLittleEndian, {comment}, {vertex, face}};
}

// Every surface's vertices in W: position, true and apparent temperature, albedo and what the
// RGB camera sees there.
void putSceneVertices(const Simulator& sim, ply::RowWriter& w) {
  const Scene& scene = sim.setup().scene;
  const Eigen::Isometry3d& T_W_S = sim.T_W_S();
  const double reflected = sim.environment().reflectedTemperature;
  const auto level = [](double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0))); };
  for (const Surface& s : scene.surfaces()) {
    const double emissivity = scene.materials()[static_cast<std::size_t>(s.material)].emissivity;
    Hit hit;
    hit.primitive = s.primitive;
    hit.surface = static_cast<int>(&s - scene.surfaces().data());
    // The RGB shading interpolates sunlight on a triangle: a mesh vertex takes one of its own.
    std::vector<int> cornerOf(s.grid() ? 0 : s.vertices.size(), 0);
    for (std::size_t t = 0; !s.grid() && t < s.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c) cornerOf[static_cast<std::size_t>(s.triangles[t][static_cast<std::size_t>(c)])] = static_cast<int>(3 * t) + c;
    for (std::size_t k = 0; k < s.vertices.size(); ++k) {
      hit.point = s.vertices[k];
      hit.normal = s.normals[k];
      if (s.grid()) {
        s.locate(hit.point, hit.triangle, hit.weights);
      } else {
        hit.triangle = cornerOf[k] / 3;
        hit.weights = Eigen::Vector3d::Zero();
        hit.weights[cornerOf[k] % 3] = 1;
      }
      const Eigen::Vector3d world = T_W_S * hit.point;
      const float temperature = s.temperature[k];
      w.put(static_cast<float>(world.x())).put(static_cast<float>(world.y())).put(static_cast<float>(world.z()));
      w.put(temperature);
      const Eigen::Vector3d albedo = scene.albedoAt(hit);
      for (int c = 0; c < 3; ++c) w.put(level(255.0 * std::pow(std::clamp(albedo[c], 0.0, 1.0), 1.0 / 2.2)));
      w.put(static_cast<float>(apparentTemperature(temperature, emissivity, reflected)));
      const Eigen::Vector3d seen = sim.rgbLevels(hit);
      for (int c = 0; c < 3; ++c) w.put(level(seen[c]));
    }
  }
}

// The triangles a camera can see (Surface::visible), as vertex indices into putSceneVertices's order.
std::vector<std::array<std::int32_t, 3>> visibleTriangles(const Scene& scene) {
  std::vector<std::array<std::int32_t, 3>> out;
  std::int32_t base = 0;
  for (const Surface& s : scene.surfaces()) {
    for (std::size_t k = 0; k < s.triangles.size(); ++k)
      if (s.visible[k]) out.push_back({base + s.triangles[k][0], base + s.triangles[k][1], base + s.triangles[k][2]});
    base += static_cast<std::int32_t>(s.vertices.size());
  }
  return out;
}

// The thermal camera's flat-field correction states (<thermal topic>/status), each written
// before the first thermal image it holds for, 1 ns ahead of it so that every reader meets it
// first; the states of frames after the last image delivered, at their own stamps.
class ThermalStatusWriter {
 public:
  ThermalStatusWriter(const Simulator& sim, BagWriter& bag)
      : bag_(bag), topic_(thermalStatusTopic(sim.rig().thermal.imageTopic)), states_(thermalStatusChanges(sim)) {}
  void before(const Image& image) {
    while (next_ < states_.size() && states_[next_].stamp <= image.stamp) write(image.stamp - 1);
  }
  void finish() {
    while (next_ < states_.size()) write(states_[next_].stamp);
  }

 private:
  void write(Nanoseconds bagTime) { bag_.writeString(topic_, bagTime, encodeThermalStatus(states_[next_++])); }
  BagWriter& bag_;
  std::string topic_;
  std::vector<ThermalStatus> states_;
  std::size_t next_ = 0;
};

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void writeBag(const Simulator& sim, const std::string& path, BagFormat format, const Progress& progress) {
  const std::string name = std::filesystem::path(path).filename().string();
  writeBagAtomically(path, format, [&](const std::string& tmp) {
    BagWriter bag(tmp, format);
    const std::map<std::string, std::string> frameIds = {
        {sim.rig().imu.topic, sim.rig().imu.frameId},         {sim.rig().lidar.topic, sim.rig().lidar.frameId},
        {sim.rig().rgb.imageTopic, sim.rig().rgb.frameId},    {sim.rig().rgb.infoTopic, sim.rig().rgb.frameId},
        {sim.rig().thermal.imageTopic, sim.rig().thermal.frameId}, {sim.rig().thermal.infoTopic, sim.rig().thermal.frameId}};
    ThermalStatusWriter status(sim, bag);
    playSequence(
        sim,
        [&](const SensorMessage& m) {
          const std::string& frame = frameIds.at(m.topic);
          if (const auto* imu = std::get_if<ImuSample>(&m.data)) bag.writeImu(m.topic, frame, *imu);
          else if (const auto* scan = std::get_if<PointCloud>(&m.data)) bag.writePointCloud(m.topic, frame, *scan);
          else if (const auto* image = std::get_if<Image>(&m.data)) {
            if (m.topic == sim.rig().thermal.imageTopic) status.before(*image);
            bag.writeImage(m.topic, frame, *image);
          }
          else if (const auto* info = std::get_if<CameraInfo>(&m.data)) bag.writeCameraInfo(m.topic, frame, info->stamp, info->model);
          return true;
        },
        [&](double fraction) {
          if (progress && fraction < 1.0) progress(fraction, name);
        });
    status.finish();
    bag.close();
  });
  if (progress) progress(1.0, name);
}

std::string sequenceBagName(BagFormat format) {
  switch (format) {
    case BagFormat::ros1: return "sequence.bag";
    case BagFormat::mcap: return "sequence.mcap";
    case BagFormat::sqlite3: return "sequence";
  }
  return "sequence.bag";
}

std::string findSequenceBag(const std::string& directory) {
  for (BagFormat f : {BagFormat::ros1, BagFormat::mcap, BagFormat::sqlite3}) {
    const std::filesystem::path bag = std::filesystem::path(directory) / sequenceBagName(f);
    std::error_code ec;
    if (f == BagFormat::sqlite3 ? std::filesystem::is_directory(bag, ec) : std::filesystem::is_regular_file(bag, ec))
      return bag.string();
  }
  return "";
}

void writeGroundTruthTum(const Simulator& sim, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw (T_W_I, IMU frame in the world frame)\n" << std::setprecision(9) << std::fixed;
    for (int k = 0; k < sim.frameCount(Sensor::Imu); ++k) {
      const double t = sim.frameTime(Sensor::Imu, k);
      const Eigen::Isometry3d T = sim.T_W_I(t);
      const Eigen::Quaterniond q(T.linear());
      const Nanoseconds stamp = sim.recordedStamp(Sensor::Imu, t);
      out << stamp / kNanosecondsPerSecond << "." << std::setw(9) << std::setfill('0') << stamp % kNanosecondsPerSecond
          << std::setfill(' ') << " " << T.translation().x() << " " << T.translation().y() << " " << T.translation().z()
          << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
    }
  });
}

void writeScenePly(const Simulator& sim, const std::string& path) {
  std::size_t vertices = 0;
  for (const Surface& f : sim.setup().scene.surfaces()) vertices += f.vertices.size();
  const std::vector<std::array<std::int32_t, 3>> triangles = visibleTriangles(sim.setup().scene);
  ply::write(path, sceneHeader(sim, vertices, triangles.size()), [&](ply::RowWriter& w) {
    putSceneVertices(sim, w);
    for (const std::array<std::int32_t, 3>& t : triangles) w.putList({double(t[0]), double(t[1]), double(t[2])});
  });
}

void writeAnomaliesJson(const Simulator& sim, const std::string& path) {
  const Eigen::Isometry3d& T_W_S = sim.T_W_S();
  nlohmann::json list = nlohmann::json::array();
  for (const Anomaly& a : sim.setup().anomalies) {
    nlohmann::json j;
    j["id"] = a.id;
    j["kind"] = anomalyKindName(a.kind);
    j["label"] = a.label;
    j["centre"] = vec(T_W_S * a.centre);
    j["extent"] = vec(a.extent);  // sizes along "axes"
    const Eigen::Matrix3d R = T_W_S.linear();
    const Eigen::Matrix3d axes = R * a.axes;
    j["axes"] = {vec(axes.col(0)), vec(axes.col(1)), vec(axes.col(2))};
    if (a.normal.squaredNorm() > 0) j["normal"] = vec(R * a.normal);
    if (a.kind == AnomalyKind::Crack || a.kind == AnomalyKind::HotPipe) {
      j["a"] = vec(T_W_S * a.a);
      j["b"] = vec(T_W_S * a.b);
    }
    j["delta_K"] = a.delta;
    j["temperature_C"] = a.temperature;
    list.push_back(j);
  }
  nlohmann::json doc;
  doc["scene"] = sim.setup().name;
  doc["time_of_day"] = hhmm(sim.options().hour);
  doc["frame"] = "W (origin and heading of the first IMU pose, z up)";
  doc["anomalies"] = list;
  const std::string text = doc.dump(2) + "\n";
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

void writeSequence(const Simulator& sim, const std::string& directory, const Progress& progress, BagFormat format) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw InputError(directory + ": cannot create output directory: " + ec.message());
  const std::filesystem::path dir(directory);
  writeRigYaml((dir / "rig.yaml").string(), sim.rig());
  writeGroundTruthTum(sim, (dir / "groundtruth.tum").string());
  writeScenePly(sim, (dir / "scene.ply").string());
  writeAnomaliesJson(sim, (dir / "anomalies_truth.json").string());
  writeEmissivityZones(dir / "emissivity_zones.yaml", sceneEmissivityZones(sim));
  if (progress) progress(0.0, "truth written");
  writeBag(sim, (dir / sequenceBagName(format)).string(), format, progress);
}

}  // namespace thermomap::drivers::sim
