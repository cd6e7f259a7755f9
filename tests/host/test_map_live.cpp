// thermomap map --live: the real OS-0-128 capture replayed to local UDP ports at the sensor's pace
// (tests/support/ouster_replay.hpp) beside Aravis' fake GigE camera as the thermal camera, mapped
// as it arrives. The sensor stood still, so the odometry stays put; the map holds the capture's
// scene with temperatures from the camera; SIGTERM still writes every output; bad command lines
// are one clear line. The live streams' merge (drivers::SensorSync) is checked on its own in
// test_sensor_sync.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "drivers/ouster/metadata.hpp"
#include "drivers/test_aravis_fake_camera.hpp"
#include "support/ouster_replay.hpp"
#include "support/run_cli.hpp"
#include "support/scratch.hpp"
#include "support/shared_data.hpp"

namespace fs = std::filesystem;
using namespace thermomap;
using thermomap::test::kOusterCapture;
using thermomap::test::runThermomap;

namespace {

fs::path scratch(const std::string& name) { return thermomap::test::scratchFile("map_live", name); }

// The Ouster as the odometry needs it: points come in the sensor frame, the IMU samples in the
// sensor frame's axes at the IMU's place (the metadata's imu_to_sensor_transform: a translation),
// so T_I_L is that translation, negated. Its IMU's noise is the capture's (0.24 m/s^2 and 0.01 rad/s
// per sample at 100 Hz). The thermal camera (the fake camera's 512x512, as
// mono16 counts of 0.5 mK) looks along the sensor's x axis.
std::string liveRig(const fs::path& meta, int lidarPort, int imuPort, bool camera) {
  const drivers::ouster::Metadata m = drivers::ouster::loadMetadata(meta.string());
  const Eigen::Vector3d t = m.imuToSensor.block<3, 1>(0, 3) * 1e-3;
  std::ostringstream rig;
  rig << "imu:\n  topic: /os/imu\n  frame_id: os_imu\n  rate_hz: 100\n"
      << "  accelerometer_noise_density: 0.034\n  gyroscope_noise_density: 0.0014\n"
      << "lidar:\n  model: spinning32\n  topic: /os/points\n  frame_id: os_sensor\n  rate_hz: 10\n"
      << "  points_per_second: " << m.columnsPerFrame * m.pixelsPerColumn * 10 << "\n"
      << "  T_I_L: [1, 0, 0, " << -t.x() << ", 0, 1, 0, " << -t.y() << ", 0, 0, 1, " << -t.z() << ", 0, 0, 0, 1]\n"
      << "  ouster:\n    metadata: " << meta.string() << "\n    bind_address: 127.0.0.1\n    lidar_port: " << lidarPort
      << "\n    imu_port: " << imuPort << "\n";
  if (camera)
    rig << "thermal:\n  device: aravis:127.0.0.1\n  encoding: mono16\n  image_width: 512\n  image_height: 512\n"
        << "  rate_hz: 10\n  camera_matrix: [400, 0, 255.5, 0, 400, 255.5, 0, 0, 1]\n"
        << "  distortion_coefficients: [0, 0, 0, 0, 0]\n"
        << "  T_T_L: [0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1]\n"
        << "  radiometry:\n    gain: 0.0005\n    offset: 0\n";
  return rig.str();
}

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

// The largest distance of the TUM trajectory's positions from the first.
double maxTravel(const fs::path& tum, std::size_t* poses) {
  std::ifstream in(tum);
  std::string line;
  double t, x, y, z, qx, qy, qz, qw, x0 = 0, y0 = 0, z0 = 0, travel = 0;
  *poses = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream(line) >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    if ((*poses)++ == 0) x0 = x, y0 = y, z0 = z;
    travel = std::max(travel, std::sqrt((x - x0) * (x - x0) + (y - y0) * (y - y0) + (z - z0) * (z - z0)));
  }
  return travel;
}

void expectEveryOutput(const fs::path& out) {
  for (const char* f : {"map.ply", "map.pcd", "map.vtp", "trajectory.tum", "anomalies.json", "anomalies.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
}

}  // namespace

TEST(MapLive, OusterAndThermalCameraIntoOneMap) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  const fs::path pcap = dir / (std::string(kOusterCapture) + ".pcap"), meta = dir / (std::string(kOusterCapture) + ".json");
  test::FakeGvCamera fake;
  const int lidarPort = test::freeUdpPort(), imuPort = test::freeUdpPort();
  const fs::path rig = scratch("live_rig.yaml"), out = scratch("live_out");
  std::ofstream(rig) << liveRig(meta, lidarPort, imuPort, true);
  const double duration = 3;
  test::CliResult r;
  {
    test::OusterReplay replay(pcap, drivers::ouster::loadMetadata(meta.string()), lidarPort, imuPort);
    r = runThermomap("map --live --rig " + rig.string() + " --duration 3 --out " + out.string());
  }
  ASSERT_EQ(r.code, 0) << r.output;
  expectEveryOutput(out);
  for (const char* png : {"overview_rgb.png", "overview_temperature.png", "overview_fused.png", "overview_semantic.png",
                          "section_temperature.png"})
    EXPECT_TRUE(fs::exists(out / "snapshots" / png)) << png;
  EXPECT_NE(r.output.find("map: live "), std::string::npos) << "no progress line:\n" << r.output;

  const nlohmann::json s = readJson(out / "summary.json");
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s["input"]["live"], rig.string());
  ASSERT_EQ(s["input"]["sensors"].size(), 2u) << s["input"].dump();
  EXPECT_NE(s["input"]["sensors"][0]["source"].get<std::string>().find("Ouster"), std::string::npos);
  EXPECT_NE(s["input"]["sensors"][1]["source"].get<std::string>().find("Fake"), std::string::npos);
  EXPECT_FALSE(s["input"]["interrupted"].get<bool>());
  const nlohmann::json& c = s["counters"];
  SCOPED_TRACE(c.dump(1));
  // The sensor's 10 Hz over the run (the LiDAR stream starts 1 s into it, and what it had
  // received by the end is mapped too); the first second of scans initialises the IMU.
  const nlohmann::json& lidar = c["live"]["lidar"];
  EXPECT_GE(lidar["scans_delivered"].get<int>(), int(10 * duration) - 6);
  EXPECT_LE(lidar["scans_delivered"].get<int>(), int(10 * duration) + 3);
  EXPECT_EQ(c["scans"], lidar["scans_delivered"]);
  EXPECT_GE(c["scans_mapped"].get<int>(), int(10 * (duration - 1)) - 6);
  EXPECT_LE(c["scans_mapped"].get<int>(), int(10 * duration) + 3);
  EXPECT_NEAR(lidar["bad_packets"].get<double>(), lidar["scans_delivered"].get<double>(), 3.0);  // the replay's one a loop
  EXPECT_EQ(lidar["dropped_queue_full"], 0);
  EXPECT_GE(lidar["imu_delivered"].get<int>(), 10 * lidar["scans_delivered"].get<int>() - 20);  // 100 Hz
  // The merge (the pipeline's sync) saw nothing behind what it had released, and dropped nothing as late.
  EXPECT_EQ(c["live"]["merge"]["out_of_order"], 0);
  for (const auto& [reason, n] : c["skipped"].items()) EXPECT_EQ(reason.find("late"), std::string::npos) << reason;
  // The capture's room: many voxels, many of them seen by the thermal camera.
  EXPECT_GT(c["voxels"].get<int>(), 5000);
  const nlohmann::json& cam = c["live"]["cameras"][0];
  EXPECT_EQ(cam["topic"], "/camera/thermal/image_raw");
  EXPECT_GE(cam["frames_delivered"].get<int>(), int(10 * duration) / 2);
  // Into the pipeline: all but those after the last scan's pose (dropped as frames without pose).
  EXPECT_LE(c["thermal_frames"].get<int>(), cam["frames_delivered"].get<int>());
  EXPECT_GE(c["thermal_frames"].get<int>(), cam["frames_delivered"].get<int>() - 3);
  EXPECT_GE(c["thermal_only_frames"].get<int>(), 5);  // no RGB camera: thermal frames colour alone
  EXPECT_GT(c["voxels_with_temperature"].get<int>(), 500);
  EXPECT_EQ(c["rgb_frames"], 0);
  // The map's memory: nothing streamed out, so the GPU holds every exported voxel.
  const nlohmann::json& mem = s["map_memory"];
  // The exported map leaves out the stray voxels the GPU still holds.
  EXPECT_EQ(mem["gpu_voxels"].get<int>(), c["voxels"].get<int>() + c["isolated_voxels_removed"].get<int>()) << mem.dump();
  EXPECT_EQ(mem["host_store_voxels"], 0);
  EXPECT_GE(mem["bytes_per_slot"].get<double>(), 80.0);  // five 16-byte arrays, and more buffers
  EXPECT_GE(mem["bytes_per_gpu_voxel"].get<double>(), 80.0 / 0.75);
  EXPECT_LE(mem["gpu_voxels"].get<double>(), 0.75 * mem["slots"].get<double>());  // maxLoad
  // The sensor lay still.
  std::size_t poses = 0;
  EXPECT_LT(maxTravel(out / "trajectory.tum", &poses), 0.05);
  EXPECT_EQ(poses, c["scans_mapped"].get<std::size_t>());
  fs::remove_all(out.parent_path());
}

// SIGTERM (a service manager's stop; Ctrl-C takes the same path) in the middle of an open-ended
// run: it stops the sensors, maps what they had delivered and writes every output.
TEST(MapLive, SigtermMidRunWritesEveryOutput) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const fs::path pcap = dir / (std::string(kOusterCapture) + ".pcap"), meta = dir / (std::string(kOusterCapture) + ".json");
  const int lidarPort = test::freeUdpPort(), imuPort = test::freeUdpPort();
  const fs::path rig = scratch("lidar_rig.yaml"), out = scratch("sigterm_out"), log = scratch("sigterm.log");
  std::ofstream(rig) << liveRig(meta, lidarPort, imuPort, false);
  test::OusterReplay replay(pcap, drivers::ouster::loadMetadata(meta.string()), lidarPort, imuPort);
  const pid_t pid = test::startThermomap({"map", "--live", "--rig", rig.string(), "--out", out.string(), "--no-snapshots"}, log);
  // Until the sensors are open and the run maps, then 2.5 s (the LiDAR stream starts 1 s in).
  const auto mapping = [&] {
    std::ifstream in(log);
    return std::string(std::istreambuf_iterator<char>(in), {}).find("map: mapping live") != std::string::npos;
  };
  for (int i = 0; i < 300 && !mapping(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(mapping()) << "the live run did not start within 15 s";
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  EXPECT_FALSE(fs::exists(out / "summary.json")) << "finished before the signal";
  const int code = test::stopChild(pid, SIGTERM);
  std::ifstream in(log);
  const std::string output(std::istreambuf_iterator<char>(in), {});
  ASSERT_GE(code, 0) << "ended by a signal\n" << output;
  EXPECT_EQ(code, 0) << output;
  expectEveryOutput(out);
  const nlohmann::json s = readJson(out / "summary.json");
  ASSERT_TRUE(s.is_object()) << output;
  EXPECT_TRUE(s["input"]["interrupted"].get<bool>()) << s["input"].dump();
  EXPECT_EQ(s["input"]["sensors"].size(), 1u);
  EXPECT_GE(s["counters"]["live"]["lidar"]["scans_delivered"].get<int>(), 15) << s["counters"].dump();
  EXPECT_GE(s["counters"]["scans_mapped"].get<int>(), 5) << s["counters"].dump();
  EXPECT_GT(s["counters"]["voxels"].get<int>(), 5000);
  std::size_t poses = 0;
  EXPECT_LT(maxTravel(out / "trajectory.tum", &poses), 0.05);
  EXPECT_EQ(poses, s["counters"]["scans_mapped"].get<std::size_t>());
  fs::remove_all(out.parent_path());
}

TEST(MapLive, BadCommandLinesAreOneClearLine) {
  const fs::path noLive = scratch("no_live.yaml"), camerasOnly = scratch("cameras_only.yaml"), out = scratch("never");
  std::ofstream(noLive) << "thermal:\n  rate_hz: 20\n";
  std::ofstream(camerasOnly) << "thermal:\n  device: aravis:127.0.0.1\n";
  struct Case {
    std::string args, message;
    int code;
  };
  const Case cases[] = {
      {"--live --out " + out.string(), "map: --live needs --rig RIG.yaml", 2},
      {"--live --rig " + noLive.string() + " --bag x.bag --out " + out.string(), "map: --live and --bag exclude each other", 2},
      {"--live --rig " + noLive.string() + " --in-memory --out " + out.string(), "map: --live and --in-memory exclude each other", 2},
      {"--live --rig " + noLive.string() + " --duration 0 --out " + out.string(), "map: --duration must be positive", 2},
      {"--live --rig " + noLive.string() + " --out " + out.string(),
       noLive.string() + ": no live sensor: set lidar.ouster (metadata, ports), rgb.device or thermal.device", 1},
      {"--live --rig " + camerasOnly.string() + " --out " + out.string(),
       camerasOnly.string() + ": no live LiDAR: map --live needs lidar.ouster", 1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const auto r = runThermomap("map " + c.args);
    EXPECT_EQ(r.code, c.code) << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(out.parent_path());
}
