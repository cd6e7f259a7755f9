// The recorded sequence: the bag read back by an independent reader (Debian's python3-rosbag),
// the truth files, determinism, and bad input.
#include <gtest/gtest.h>

#include <cstring>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/recorder.hpp"
#include "drivers/sim/simulator.hpp"
#include "drivers/sim_fixture.hpp"
#include "drivers/thermal_status.hpp"
#include "support/run_command.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;
namespace fs = std::filesystem;

namespace {

std::string run(const std::string& command) { return test::runCommand(command); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Recording : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("thermomap_sim_test_" + std::to_string(::getpid()));
    SimOptions o;
    o.scene = "plaza";
    o.duration = 2.0;
    o.seed = 7;
    o.rig.lidar.timeOffset = 1'000'000;
    o.outages.push_back({Sensor::Thermal, 1.0, 1.25});
    sim_ = new Simulator(o);
    writeSequence(*sim_, dir_.string());
  }
  static void TearDownTestSuite() {
    delete sim_;
    fs::remove_all(dir_);
  }
  static fs::path dir_;
  static Simulator* sim_;
};
fs::path Recording::dir_;
Simulator* Recording::sim_ = nullptr;

}  // namespace

TEST_F(Recording, WritesExactlyTheSixFiles) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"anomalies_truth.json", "emissivity_zones.yaml", "groundtruth.tum", "rig.yaml",
                                             "scene.ply", "sequence.bag"}));
}

TEST_F(Recording, PythonRosbagReadsTopicsTypesCountsAndRates) {
  const std::string json = run("/usr/bin/python3 " THERMOMAP_BAG_SUMMARY " " + (dir_ / "sequence.bag").string());
  const nlohmann::json bag = nlohmann::json::parse(json);
  const Rig& rig = sim_->rig();
  struct Expect {
    std::string topic, type;
    std::size_t count;
    double rate;
  };
  const std::vector<Expect> expected = {
      {rig.imu.topic, "sensor_msgs/Imu", 401, 200},
      {rig.lidar.topic, "sensor_msgs/PointCloud2", 20, 10},
      {rig.rgb.imageTopic, "sensor_msgs/Image", 20, 10},
      {rig.rgb.infoTopic, "sensor_msgs/CameraInfo", 20, 10},
      {rig.thermal.imageTopic, "sensor_msgs/Image", 17, 10},  // 1.0-1.25 s outage: frames 10 11 12
      {rig.thermal.infoTopic, "sensor_msgs/CameraInfo", 17, 10},
      {drivers::thermalStatusTopic(rig.thermal.imageTopic), "std_msgs/String", 1, 0},  // idle: no correction in 2 s
  };
  ASSERT_EQ(bag.size(), expected.size()) << json;
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.topic);
    ASSERT_TRUE(bag.contains(e.topic));
    const nlohmann::json& t = bag[e.topic];
    EXPECT_EQ(t["type"], e.type);
    EXPECT_EQ(t["count"].get<std::size_t>(), e.count);
    EXPECT_TRUE(t["monotonic"].get<bool>());
    const double span = static_cast<double>(t["last_stamp"].get<std::int64_t>() - t["first_stamp"].get<std::int64_t>()) * 1e-9;
    if (e.topic.find("thermal") == std::string::npos) {  // the outage changes the count, not the span
      EXPECT_NEAR(static_cast<double>(e.count - 1) / span, e.rate, 1e-6);
    }
  }
  EXPECT_EQ(bag[rig.lidar.topic]["first_stamp"].get<std::int64_t>(), sim_->options().startStamp + 1'000'000);
  const nlohmann::json& cloud = bag[rig.lidar.topic]["first"];
  EXPECT_EQ(cloud["fields"], nlohmann::json::parse(R"([["x",0,7,1],["y",4,7,1],["z",8,7,1],["intensity",12,7,1],["t",16,6,1]])"));
  EXPECT_EQ(cloud["point_step"], 20);
  EXPECT_EQ(cloud["bytes"].get<int>(), 20 * cloud["width"].get<int>());
  EXPECT_GT(cloud["width"].get<int>(), 15000);
  EXPECT_EQ(bag[rig.rgb.imageTopic]["first"]["encoding"], "bayer_rggb8");
  EXPECT_EQ(bag[rig.rgb.imageTopic]["first"]["bytes"], 1280 * 1024);
  EXPECT_EQ(bag[rig.thermal.imageTopic]["first"]["encoding"], "mono16");
  EXPECT_EQ(bag[rig.thermal.imageTopic]["first"]["step"], 1280);
  EXPECT_EQ(bag[rig.thermal.infoTopic]["first"]["model"], "plumb_bob");
  const nlohmann::json status =
      nlohmann::json::parse(bag[drivers::thermalStatusTopic(rig.thermal.imageTopic)]["first"]["data"].get<std::string>());
  EXPECT_EQ(status, nlohmann::json::parse(R"({"ffc": "idle", "stamp_ns": )" +
                                          std::to_string(sim_->options().startStamp + rig.thermal.timeOffset) + "}"));
  EXPECT_DOUBLE_EQ(bag[rig.thermal.infoTopic]["first"]["K"][0].get<double>(), rig.thermal.model.fx);
  EXPECT_DOUBLE_EQ(bag[rig.thermal.infoTopic]["first"]["D"][0].get<double>(), rig.thermal.model.k1);
  // At rest-ish walking the accelerometer reads about one g.
  const nlohmann::json& accel = bag[rig.imu.topic]["first"]["accel"];
  const double g = std::sqrt(std::pow(accel[0].get<double>(), 2) + std::pow(accel[1].get<double>(), 2) +
                             std::pow(accel[2].get<double>(), 2));
  EXPECT_NEAR(g, 9.81, 1.5);
}

TEST_F(Recording, TruthFilesMatchTheSimulator) {
  const Rig rig = drivers::readRigYaml((dir_ / "rig.yaml").string());
  EXPECT_LT((rig.rgb.T_cam_L.matrix() - sim_->rig().rgb.T_cam_L.matrix()).norm(), 1e-15);
  EXPECT_EQ(rig.lidar.timeOffset, 1'000'000);

  std::ifstream tum(dir_ / "groundtruth.tum");
  std::string line;
  std::getline(tum, line);
  EXPECT_EQ(line[0], '#');
  int rows = 0;
  double t = 0, x, y, z, qx, qy, qz, qw;
  while (tum >> t >> x >> y >> z >> qx >> qy >> qz >> qw) {
    if (rows == 200) {
      const Eigen::Isometry3d T = sim_->T_W_I(1.0);
      EXPECT_NEAR(t, 1'700'000'001.0, 1e-6);
      EXPECT_NEAR(x, T.translation().x(), 1e-8);
      EXPECT_NEAR(z, T.translation().z(), 1e-8);
      EXPECT_NEAR(std::abs(Eigen::Quaterniond(qw, qx, qy, qz).dot(Eigen::Quaterniond(T.linear()))), 1.0, 1e-8);
    }
    ++rows;
  }
  EXPECT_EQ(rows, 401);

  const nlohmann::json truth = nlohmann::json::parse(slurp(dir_ / "anomalies_truth.json"));
  ASSERT_EQ(truth["anomalies"].size(), sim_->setup().anomalies.size());
  const nlohmann::json& hot = truth["anomalies"][0];
  EXPECT_EQ(hot["kind"], "hot_spot");
  EXPECT_GT(hot["temperature_C"].get<double>(), sim_->environment().airTemperature + 10);
  const Eigen::Vector3d c = sim_->T_W_S() * sim_->setup().anomalies[0].centre;
  EXPECT_NEAR(hot["centre"][0].get<double>(), c.x(), 1e-9);
  bool cold = false;
  for (const auto& a : truth["anomalies"]) cold |= a["kind"] == "cold_damp" && a["delta_K"].get<double>() <= -2.0;
  EXPECT_TRUE(cold);
}

TEST_F(Recording, ScenePlyIsBinaryWithTemperatureAndColour) {
  const std::string ply = slurp(dir_ / "scene.ply");
  const std::size_t headerEnd = ply.find("end_header\n");
  ASSERT_NE(headerEnd, std::string::npos);
  const std::string header = ply.substr(0, headerEnd);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("property float temperature\nproperty uchar red\nproperty uchar green\nproperty uchar blue"),
            std::string::npos);
  EXPECT_NE(header.find("property list uchar int vertex_indices"), std::string::npos);
  std::size_t vertices = 0, allFaces = 0;
  for (const Surface& f : sim_->setup().scene.surfaces()) {
    vertices += f.vertices.size();
    allFaces += f.triangles.size();
  }
  EXPECT_NE(header.find("element vertex " + std::to_string(vertices) + "\n"), std::string::npos);
  EXPECT_NE(header.find("property uchar blue\nproperty float apparent_temperature\n"), std::string::npos);
  const std::size_t faceAt = header.find("element face ");
  ASSERT_NE(faceAt, std::string::npos);
  const std::size_t faces = std::stoul(header.substr(faceAt + 13));
  // Cells hidden inside another box (the far asphalt under the paving) are left out, the rest kept.
  EXPECT_LT(faces, allFaces);
  EXPECT_GT(faces, allFaces / 2);
  EXPECT_EQ(ply.size(), headerEnd + 11 + vertices * 26 + faces * 13);
  // Every face is a triangle of valid vertex indices, and (but for cells cut by a box's edge)
  // none lies inside a box.
  const auto vertex = [&](std::int32_t i) {
    float xyz[3];
    std::memcpy(xyz, ply.data() + headerEnd + 11 + std::size_t(i) * 26, sizeof xyz);
    return Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  };
  const Eigen::Isometry3d T_S_W = sim_->T_W_S().inverse();
  std::size_t badFaces = 0, buried = 0;
  for (std::size_t f = 0, at = headerEnd + 11 + vertices * 26; f < faces; ++f, at += 13) {
    std::int32_t idx[3];
    std::memcpy(idx, ply.data() + at + 1, sizeof idx);
    const bool bad = ply[at] != 3 || idx[0] < 0 || idx[1] < 0 || idx[2] < 0 || std::size_t(idx[0]) >= vertices ||
                     std::size_t(idx[1]) >= vertices || std::size_t(idx[2]) >= vertices;
    badFaces += bad;
    if (bad) continue;
    const Eigen::Vector3d c = T_S_W * ((vertex(idx[0]) + vertex(idx[1]) + vertex(idx[2])) / 3.0);
    for (const Primitive& p : sim_->setup().scene.primitives())
      if (inside(p, c, 1e-3)) {
        ++buried;
        break;
      }
  }
  EXPECT_EQ(badFaces, 0u);
  EXPECT_LT(buried, faces / 100);
  // Fine tessellation where the field varies: the walker's surroundings have 10 cm edges.
  const Surface& pavingTop = sim_->setup().scene.surfaces()[5];
  EXPECT_LE(pavingTop.edgeU.norm() / pavingTop.nu, 0.1 + 1e-12);
  EXPECT_LE(pavingTop.edgeV.norm() / pavingTop.nv, 0.1 + 1e-12);
}

TEST(SimDeterminism, SameSeedSameDataOtherSeedOtherNoise) {
  SimOptions o;
  o.duration = 0.5;
  o.seed = 3;
  const Simulator a(o), b(o);
  o.seed = 4;
  const Simulator c(o);
  EXPECT_EQ(a.thermalFrame(2).data, b.thermalFrame(2).data);
  EXPECT_EQ(a.lidarScan(1).points, b.lidarScan(1).points);
  EXPECT_EQ(a.imu().back().accel, b.imu().back().accel);
  EXPECT_NE(a.thermalFrame(2).data, c.thermalFrame(2).data);
  EXPECT_NE(a.imu().back().accel, c.imu().back().accel);
}

namespace {

std::string simError(const std::function<void(SimOptions&)>& change) {
  SimOptions o;
  o.duration = 0.2;
  change(o);
  try {
    Simulator sim(o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SimBadInput, OneClearErrorNamingTheField) {
  EXPECT_EQ(simError([](SimOptions& o) { o.scene = "moon"; }), "scene: unknown scene 'moon' (known: plaza, hall, plant, random:SEED, or a scene .yaml file)");
  EXPECT_NE(simError([](SimOptions& o) { o.rig.rgb.model.width = 0; }).find("rgb.image_width must be positive"),
            std::string::npos);
  EXPECT_NE(simError([](SimOptions& o) { o.rig.thermal.rateHz = -10; }).find("thermal.rate_hz must be positive"),
            std::string::npos);
  EXPECT_NE(simError([](SimOptions& o) { o.rig.lidar.rateHz = 0; }).find("lidar.rate_hz must be positive"),
            std::string::npos);
  EXPECT_NE(simError([](SimOptions& o) { o.duration = -1; }).find("duration must be in (0, 3600]"), std::string::npos);
  EXPECT_NE(simError([](SimOptions& o) { o.frameDropRate = 2; }).find("frame_drop_rate"), std::string::npos);
  EXPECT_THROW(parseTimeOfDay("25:00"), InputError);
  EXPECT_THROW(parseTimeOfDay("11h46"), InputError);
  EXPECT_NEAR(parseTimeOfDay("18:34"), 18 + 34 / 60.0, 1e-12);
}

TEST(SimDelivery, FrameDropsAndOutages) {
  SimOptions o;
  o.duration = 60;
  o.frameDropRate = 0.2;
  o.outages.push_back({Sensor::Lidar, 10.0, 15.0});
  const Simulator sim(o);
  auto delivered = [&](Sensor s) {
    int n = 0;
    for (int k = 0; k < sim.frameCount(s); ++k) n += sim.delivered(s, k) ? 1 : 0;
    return n;
  };
  EXPECT_EQ(sim.frameCount(Sensor::Rgb), 600);
  EXPECT_NEAR(delivered(Sensor::Rgb), 480, 40);  // binomial sigma ~10
  EXPECT_NEAR(delivered(Sensor::Thermal), 480, 40);
  EXPECT_EQ(delivered(Sensor::Imu), sim.frameCount(Sensor::Imu));
  EXPECT_EQ(delivered(Sensor::Lidar), 600 - 50);
}
