// thermomap record --rig with a live Ouster: a real OS-0-128 capture replayed to local UDP
// ports at the sensor's pace (looped, each loop shifted by one frame in frame id and time, as
// the sensor would go on), beside Aravis' fake GigE camera. The bag is read back by
// drivers::BagReader and independently by Debian's python3-rosbag: scans of the metadata's
// shape, IMU at the sensor's 100 Hz with |accel| ~ g, stamps on the host clock; bad input is
// one clear error naming the field.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/error.hpp"
#include "drivers/bag_reader.hpp"
#include "drivers/ouster/recorded.hpp"
#include "drivers/pcap_reader.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/test_aravis_fake_camera.hpp"
#include "support/ouster_replay.hpp"
#include "support/run_cli.hpp"
#include "support/scratch.hpp"
#include "support/shared_data.hpp"

namespace fs = std::filesystem;
using namespace thermomap;
using thermomap::test::freeUdpPort;
using thermomap::test::OusterReplay;
using thermomap::test::kOusterCapture;
using thermomap::test::runThermomap;

namespace {

fs::path scratch(const std::string& name) { return thermomap::test::scratchFile("record_rig", name); }

nlohmann::json readJson(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {};
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
  if (pclose(pipe) != 0) return {};
  return nlohmann::json::parse(text, nullptr, false);
}

Nanoseconds hostNow() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string ousterRig(const fs::path& meta, int lidarPort, int imuPort, const std::string& extra = "") {
  return "imu:\n  topic: /os/imu\n  frame_id: os_imu\n  rate_hz: 100\n"
         "lidar:\n  model: spinning32\n  topic: /os/points\n  frame_id: os_sensor\n"
         "  ouster:\n    metadata: " + meta.string() + "\n    bind_address: 127.0.0.1\n    lidar_port: " +
         std::to_string(lidarPort) + "\n    imu_port: " + std::to_string(imuPort) + "\n" + extra;
}

}  // namespace

// Long on purpose: one live recording (the fake camera, the replayed Ouster, `thermomap record`)
// takes seconds to set up, so every property of the one bag it writes is checked here in turn.
TEST(RecordRig, OusterAndCameraIntoOneBag) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  const fs::path pcap = dir / (std::string(kOusterCapture) + ".pcap"), metaPath = dir / (std::string(kOusterCapture) + ".json");
  const drivers::ouster::Metadata meta = drivers::ouster::loadMetadata(metaPath.string());
  ASSERT_EQ(meta.lidarProfileName, "RNG15_RFL8_NIR8");  // the replay patches this profile's layout
  // The reference scan: the capture's one frame through the pcap reader.
  std::vector<PointCloud> reference;
  std::vector<ImuSample> referenceImu;
  drivers::ouster::readPcap(pcap.string(), meta, {}, [&](const drivers::SensorMessage& m) {
    if (const auto* c = std::get_if<PointCloud>(&m.data)) reference.push_back(*c);
    if (const auto* i = std::get_if<ImuSample>(&m.data)) referenceImu.push_back(*i);
    return true;
  });
  ASSERT_EQ(reference.size(), 1u);
  ASSERT_FALSE(referenceImu.empty());
  const std::uint16_t referenceMaxRing = *std::max_element(reference[0].ring.begin(), reference[0].ring.end());

  test::FakeGvCamera fake;
  const int lidarPort = freeUdpPort(), imuPort = freeUdpPort();
  ASSERT_NE(lidarPort, imuPort);
  const fs::path rig = scratch("ouster_rig.yaml"), bag = scratch("ouster.bag");
  std::ofstream(rig) << ousterRig(metaPath, lidarPort, imuPort,
                                  "thermal:\n  device: aravis:127.0.0.1\n  image_width: 512\n  image_height: 512\n"
                                  "  rate_hz: 20\n");
  const Nanoseconds before = hostNow();
  test::CliResult r;
  {
    OusterReplay replay(pcap, meta, lidarPort, imuPort);
    r = runThermomap("record --rig " + rig.string() + " --duration 2 --json --out " + bag.string());
  }
  const Nanoseconds after = hostNow();
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(bag.string() + ".active"));
  EXPECT_NE(r.output.find("\"scans_written\""), std::string::npos) << "--json printed no counters:\n" << r.output;

  // The independent reader.
  const nlohmann::json s = readJson("/usr/bin/python3 " THERMOMAP_RECORD_CHECK " " + bag.string());
  ASSERT_TRUE(s.contains("/os/points") && s.contains("/os/imu")) << s.dump() << "\n" << r.output;
  const nlohmann::json& points = s["/os/points"];
  EXPECT_EQ(points["type"], "sensor_msgs/PointCloud2");
  EXPECT_EQ(points["frame_id"], "os_sensor");
  EXPECT_EQ(points["fields"], nlohmann::json::parse(R"([["x",0,7],["y",4,7],["z",8,7],["intensity",12,7],
                                                        ["t",16,6],["ring",20,4]])"));
  const int scans = points["count"].get<int>();
  EXPECT_GE(scans, 16) << r.output;  // 2 s at 10 Hz
  EXPECT_LE(scans, 22) << r.output;  // ... plus the frame in progress at the start
  // Every scan but the first (recording may start mid-frame) is the whole frame: all 1024
  // columns (one time each) and the reference's points and rings.
  int whole = 0;
  for (std::size_t i = 1; i < points["scans"].size(); ++i) {
    const nlohmann::json& scan = points["scans"][i];
    SCOPED_TRACE("scan " + std::to_string(i) + ": " + scan.dump());
    EXPECT_EQ(scan["columns"].get<int>(), meta.columnsPerFrame);
    EXPECT_EQ(scan["points"].get<std::size_t>(), reference[0].size());
    EXPECT_EQ(scan["max_ring"].get<int>(), referenceMaxRing);
    EXPECT_LT(scan["max_t"].get<double>(), 1e9 / meta.framesPerSecond);
    whole += scan["columns"].get<int>() == meta.columnsPerFrame;
  }
  EXPECT_EQ(referenceMaxRing, meta.pixelsPerColumn - 1);
  EXPECT_GE(whole, 13);
  EXPECT_TRUE(points["increasing"].get<bool>());
  // On the host clock: inside the run, not at the sensor's time since boot.
  EXPECT_GT(points["first_stamp"].get<Nanoseconds>(), before);
  EXPECT_LT(points["last_stamp"].get<Nanoseconds>(), after);

  const nlohmann::json& imu = s["/os/imu"];
  EXPECT_EQ(imu["type"], "sensor_msgs/Imu");
  EXPECT_EQ(imu["frame_id"], "os_imu");
  const double span =
      1e-9 * static_cast<double>(imu["last_stamp"].get<Nanoseconds>() - imu["first_stamp"].get<Nanoseconds>());
  const double imuRate = (imu["count"].get<double>() - 1) / span;
  EXPECT_NEAR(imuRate, 100.0, 2.0);  // Ouster IMUs sample at 100 Hz
  EXPECT_GE(imu["count"].get<int>(), 140);
  EXPECT_NEAR(imu["mean_accel"].get<double>(), 9.81, 0.3);  // the sensor lay still
  EXPECT_LT(imu["mean_gyro"].get<double>(), 0.05);
  EXPECT_TRUE(imu["increasing"].get<bool>());

  ASSERT_TRUE(s.contains("/camera/thermal/image_raw")) << s.dump();
  // 2 s at 20 Hz; the fake camera (a process of its own) slows down on a loaded machine, and its
  // rate is checked in test_record_cli: here it shares the bag.
  EXPECT_GE(s["/camera/thermal/image_raw"]["count"].get<int>(), 15) << r.output;
  EXPECT_TRUE(s["/camera/thermal/image_raw"]["increasing"].get<bool>());

  // The counters in OUT.json agree with the bag.
  nlohmann::json counters;
  std::ifstream(bag.string() + ".json") >> counters;
  ASSERT_TRUE(counters.contains("lidar")) << counters.dump();
  EXPECT_EQ(counters["lidar"]["scans_written"], scans);
  EXPECT_EQ(counters["imu"]["samples_written"], imu["count"]);
  EXPECT_NEAR(counters["lidar"]["bad_packets"].get<double>(), scans, 2.0) << counters.dump(2);  // one a frame
  EXPECT_EQ(counters["lidar"]["skipped"].size(), 1u);
  EXPECT_NE(counters["lidar"]["skipped"].dump().find("packet of 100 bytes"), std::string::npos);
  EXPECT_EQ(counters["lidar"]["dropped_queue_full"], 0);
  EXPECT_EQ(counters["lidar"]["clock_steps"], 0);
  EXPECT_EQ(counters["cameras"][0]["frames_written"], s["/camera/thermal/image_raw"]["count"]);

  // thermomap's own reader: the mapper's input. The LiDAR and IMU share one clock mapping, so
  // each scan keeps its place among the IMU samples (10 ms apart): the phase of the IMU samples
  // after the scan start is the capture's (2.95 ms). Single scans may be off while the running
  // minimum of the latency still falls (the replay's send times jitter on a loaded machine).
  const double wantPhase = 1e-6 * static_cast<double>((referenceImu[0].stamp - reference[0].stamp) % 10'000'000);
  drivers::BagReader reader(bag.string());
  std::vector<Nanoseconds> scanStamps, imuStamps;
  reader.play({"/os/points", "/os/imu"}, [&](const drivers::SensorMessage& m) {
    if (const auto* c = std::get_if<PointCloud>(&m.data)) scanStamps.push_back(c->stamp);
    if (const auto* i = std::get_if<ImuSample>(&m.data)) imuStamps.push_back(i->stamp);
    return true;
  });
  EXPECT_TRUE(reader.skipped().empty());
  ASSERT_EQ(static_cast<int>(scanStamps.size()), scans);
  for (std::size_t i = 2; i < scanStamps.size(); ++i)
    EXPECT_NEAR(static_cast<double>(scanStamps[i] - scanStamps[i - 1]), 1e8, 1e6) << "scan " << i;
  ASSERT_FALSE(imuStamps.empty());
  std::vector<double> phase;  // ms
  for (std::size_t i = 1; i < scanStamps.size(); ++i) {
    const auto next = std::lower_bound(imuStamps.begin(), imuStamps.end(), scanStamps[i]);
    if (next != imuStamps.end()) phase.push_back(1e-6 * static_cast<double>((*next - scanStamps[i]) % 10'000'000));
  }
  ASSERT_GE(phase.size(), 10u);
  std::string phases;
  for (double p : phase) phases += std::to_string(p) + " ";
  int off = 0;
  for (double p : phase) off += std::abs(p - wantPhase) > 1.0;
  EXPECT_LE(off, 2) << "IMU phases after each scan start (ms): " << phases << "; the capture's: " << wantPhase;
  std::nth_element(phase.begin(), phase.begin() + static_cast<std::ptrdiff_t>(phase.size() / 2), phase.end());
  EXPECT_NEAR(phase[phase.size() / 2], wantPhase, 0.2) << "median of " << phases;
  const auto info = runThermomap("bag-info " + bag.string());
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("/os/points"), std::string::npos) << info.output;
  fs::remove_all(bag.parent_path());
}

TEST(RecordRig, BadLiveLidarIsOneClearError) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const fs::path meta = dir / (std::string(kOusterCapture) + ".json"), out = scratch("never.bag");
  const int free1 = freeUdpPort(), free2 = freeUdpPort();
  // A port that is taken.
  const int taken = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(taken, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  socklen_t n = sizeof a;
  ::getsockname(taken, reinterpret_cast<sockaddr*>(&a), &n);
  const int takenPort = ntohs(a.sin_port);
  struct Case {
    std::string name, rig, message;
  };
  const Case cases[] = {
      {"missing metadata", ousterRig(dir / "no_such_sensor.json", free1, free2),
       "lidar.ouster.metadata: no sensor metadata file '" + (dir / "no_such_sensor.json").string() + "'"},
      {"metadata that is no metadata", ousterRig(dir / (std::string(kOusterCapture) + ".pcap"), free1, free2),
       "lidar.ouster.metadata: "},
      {"port in use", ousterRig(meta, takenPort, free2),
       "lidar.ouster: Ouster UDP: cannot bind 127.0.0.1:" + std::to_string(takenPort) + ": Address already in use"},
      {"port out of range", ousterRig(meta, 70000, free2), "lidar.ouster.lidar_port: must be a UDP port"},
      {"same ports", ousterRig(meta, free1, free1), "lidar.ouster.imu_port: must differ from lidar_port"},
      {"unknown key", ousterRig(meta, free1, free2) + "    port: 7502\n", "lidar.ouster.port: unknown key"},
      {"no metadata key", "lidar:\n  ouster:\n    lidar_port: 7502\n", "lidar.ouster.metadata: missing"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path rig = scratch("bad.yaml");
    std::ofstream(rig) << c.rig;
    const auto r = runThermomap("record --rig " + rig.string() + " --duration 1 --out " + out.string());
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find(rig.string() + ": " + c.message), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out.string() + ".active"));
  }
  ::close(taken);
  fs::remove_all(out.parent_path());
}

TEST(RecordRig, LiveOusterSectionSurvivesTheRigRoundTrip) {
  const Rig rig = drivers::parseRigYaml(
      "lidar:\n  ouster:\n    metadata: os0.json\n    bind_address: 192.168.1.5\n    lidar_port: 7602\n"
      "    imu_port: 7603\n",
      "rig.yaml");
  EXPECT_EQ(rig.lidar.ouster.metadata, "os0.json");
  EXPECT_EQ(rig.lidar.ouster.bindAddress, "192.168.1.5");
  EXPECT_EQ(rig.lidar.ouster.lidarPort, 7602);
  EXPECT_EQ(rig.lidar.ouster.imuPort, 7603);
  const Rig back = drivers::parseRigYaml(drivers::rigToYaml(rig), "written");
  EXPECT_EQ(back.lidar.ouster.metadata, "os0.json");
  EXPECT_EQ(back.lidar.ouster.bindAddress, "192.168.1.5");
  EXPECT_EQ(back.lidar.ouster.lidarPort, 7602);
  EXPECT_EQ(back.lidar.ouster.imuPort, 7603);
  // Defaults: the metadata's ports on every address; a rig without the section writes none.
  const Rig plain = drivers::parseRigYaml("lidar:\n  ouster:\n    metadata: os0.json\n", "rig.yaml");
  EXPECT_EQ(plain.lidar.ouster.lidarPort, -1);
  EXPECT_EQ(plain.lidar.ouster.bindAddress, "0.0.0.0");
  EXPECT_EQ(drivers::rigToYaml(defaultRig()).find("ouster"), std::string::npos);
}

// A LiDAR-only rig until SIGTERM (a service manager's stop; Ctrl-C takes the same path): the
// bag is closed and renamed, and OUT.json says it was interrupted.
TEST(RecordRig, LidarOnlyUntilSigterm) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const fs::path pcap = dir / (std::string(kOusterCapture) + ".pcap"), metaPath = dir / (std::string(kOusterCapture) + ".json");
  const drivers::ouster::Metadata meta = drivers::ouster::loadMetadata(metaPath.string());
  const int lidarPort = freeUdpPort(), imuPort = freeUdpPort();
  const fs::path rig = scratch("lidar_rig.yaml"), bag = scratch("lidar.bag");
  // The metadata path relative to the rig file's folder.
  std::ofstream(rig) << ousterRig(fs::relative(metaPath, rig.parent_path()), lidarPort, imuPort);
  OusterReplay replay(pcap, meta, lidarPort, imuPort);
  const pid_t pid = thermomap::test::startRecord(rig, bag);
  EXPECT_TRUE(fs::exists(bag.string() + ".active")) << "record did not start the bag";
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const int code = thermomap::test::stopChild(pid, SIGTERM);
  ASSERT_GE(code, 0) << "ended by a signal";
  EXPECT_EQ(code, 0);
  EXPECT_FALSE(fs::exists(bag.string() + ".active"));
  nlohmann::json counters;
  std::ifstream(bag.string() + ".json") >> counters;
  EXPECT_TRUE(counters["interrupted"].get<bool>()) << counters.dump();
  EXPECT_TRUE(counters["cameras"].empty());
  EXPECT_GE(counters["lidar"]["scans_written"].get<int>(), 10) << counters.dump();
  drivers::BagReader reader(bag.string());
  std::uint64_t scans = 0;
  for (const drivers::BagTopic& t : reader.topics())
    if (t.name == "/os/points") scans = t.count;
  EXPECT_EQ(counters["lidar"]["scans_written"].get<std::uint64_t>(), scans);
  fs::remove_all(bag.parent_path());
}

// The first packets of a run arrive 40 ms late, the rest on time: the clock mapping waits for
// the estimate to settle before it stamps, so the scans stay 100 ms apart from the first whole
// one on, and the IMU samples 10 ms apart, with no step where the late packets end.
TEST(RecordRig, LateFirstPacketsLeaveNoStepInTheStamps) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const fs::path pcap = dir / (std::string(kOusterCapture) + ".pcap"), metaPath = dir / (std::string(kOusterCapture) + ".json");
  const drivers::ouster::Metadata meta = drivers::ouster::loadMetadata(metaPath.string());
  const int lidarPort = freeUdpPort(), imuPort = freeUdpPort();
  const fs::path rig = scratch("late_rig.yaml"), bag = scratch("late.bag");
  std::ofstream(rig) << ousterRig(metaPath, lidarPort, imuPort);
  const pid_t pid = thermomap::test::startRecord(rig, bag);  // bound and writing from here on
  ASSERT_TRUE(fs::exists(bag.string() + ".active")) << "record did not start the bag";
  {
    OusterReplay replay(pcap, meta, lidarPort, imuPort, std::chrono::milliseconds(40));
    std::this_thread::sleep_for(std::chrono::milliseconds(2000));
    ASSERT_EQ(thermomap::test::stopChild(pid, SIGTERM), 0);
  }
  drivers::BagReader reader(bag.string());
  std::vector<Nanoseconds> scans, imu;
  reader.play({"/os/points", "/os/imu"}, [&](const drivers::SensorMessage& m) {
    if (const auto* c = std::get_if<PointCloud>(&m.data)) scans.push_back(c->stamp);
    if (const auto* i = std::get_if<ImuSample>(&m.data)) imu.push_back(i->stamp);
    return true;
  });
  ASSERT_GE(scans.size(), 10u);
  ASSERT_GE(imu.size(), 100u);
  for (std::size_t i = 2; i < scans.size(); ++i)
    EXPECT_NEAR(static_cast<double>(scans[i] - scans[i - 1]), 1e8, 1e6) << "scan " << i;
  int off = 0;
  for (std::size_t i = 1; i < imu.size(); ++i) off += std::abs(static_cast<double>(imu[i] - imu[i - 1]) - 1e7) > 1e6;
  EXPECT_EQ(off, 0) << "IMU intervals off 10 ms by more than 1 ms, of " << imu.size();
  fs::remove_all(bag.parent_path());
}
