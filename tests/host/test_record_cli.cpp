// thermomap record against Aravis' fake GigE Vision camera: the bag, read back by Debian's
// python3-rosbag (an independent reader), holds the frames at the camera's rate with the
// right encoding, size and increasing stamps; Ctrl-C closes it cleanly; bad input is one line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "drivers/test_aravis_fake_camera.hpp"
#include "support/run_cli.hpp"
#include "support/scratch.hpp"

namespace fs = std::filesystem;
using thermomap::test::runThermomap;

namespace {

fs::path scratch(const std::string& name) { return thermomap::test::scratchFile("record", name); }

nlohmann::json bagSummary(const fs::path& bag) {
  FILE* pipe = popen(("/usr/bin/python3 " THERMOMAP_BAG_SUMMARY " " + bag.string()).c_str(), "r");
  if (!pipe) return {};
  std::string json;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) json.append(buf, n);
  if (pclose(pipe) != 0) return {};
  return nlohmann::json::parse(json);
}

}  // namespace

TEST(RecordCli, RecordsTheCameraAtItsRate) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  thermomap::test::FakeGvCamera fake;
  const fs::path bag = scratch("camera.bag");
  const auto r = runThermomap("record --camera aravis:127.0.0.1 --duration 2 --out " + bag.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("received"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(bag.string() + ".active"));
  const nlohmann::json s = bagSummary(bag);
  ASSERT_TRUE(s.contains("/camera0/image_raw")) << s.dump();
  const nlohmann::json& t = s["/camera0/image_raw"];
  EXPECT_EQ(t["type"], "sensor_msgs/Image");
  EXPECT_GE(t["count"].get<int>(), 40);  // 2 s at the fake camera's 25 Hz
  EXPECT_LE(t["count"].get<int>(), 56);
  EXPECT_EQ(t["first"]["encoding"], "mono8");
  EXPECT_EQ(t["first"]["width"], 512);
  EXPECT_EQ(t["first"]["height"], 512);
  EXPECT_EQ(t["first"]["bytes"], 512 * 512);
  EXPECT_TRUE(t["monotonic"].get<bool>());
  const double span = 1e-9 * static_cast<double>(t["last_stamp"].get<std::int64_t>() - t["first_stamp"].get<std::int64_t>());
  EXPECT_NEAR(span / (t["count"].get<double>() - 1), 0.04, 0.004);  // stamps 40 ms apart on average
  fs::remove_all(bag.parent_path());
}

TEST(RecordCli, RigCamerasUntilCtrlC) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  thermomap::test::FakeGvCamera fake;
  const fs::path rig = scratch("rig.yaml"), bag = scratch("rig.bag");
  std::ofstream(rig) << "thermal:\n  device: aravis:127.0.0.1\n  image_width: 512\n  image_height: 512\n"
                        "  rate_hz: 20\n";
  const pid_t pid = thermomap::test::startRecord(rig, bag);
  EXPECT_TRUE(fs::exists(bag.string() + ".active")) << "record did not start the bag";
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_FALSE(fs::exists(bag)) << "the final name appeared before the bag was closed";
  const int code = thermomap::test::stopChild(pid, SIGINT);
  ASSERT_GE(code, 0) << "ended by a signal";
  EXPECT_EQ(code, 0);
  EXPECT_FALSE(fs::exists(bag.string() + ".active"));
  const nlohmann::json s = bagSummary(bag);
  ASSERT_TRUE(s.contains("/camera/thermal/image_raw")) << s.dump();
  const nlohmann::json& image = s["/camera/thermal/image_raw"];
  EXPECT_EQ(image["first"]["encoding"], "mono16");  // the rig's encoding was set on the camera
  EXPECT_EQ(image["first"]["step"], 1024);
  EXPECT_GE(image["count"].get<int>(), 20);  // ~1.5 s at the rig's 20 Hz
  EXPECT_LE(image["count"].get<int>(), 45);
  EXPECT_TRUE(image["monotonic"].get<bool>());
  const nlohmann::json& info = s["/camera/thermal/camera_info"];
  EXPECT_EQ(info["count"], image["count"]);
  EXPECT_EQ(info["first"]["width"], 512);
  EXPECT_EQ(info["first_stamp"], image["first_stamp"]);
  EXPECT_FALSE(s.contains("/camera/rgb/image_raw"));  // no device: not recorded
  fs::remove_all(bag.parent_path());
}

TEST(RecordCli, BadInputIsOneClearLine) {
  const fs::path rig = scratch("nodevice.yaml"), out = scratch("never.bag");
  std::ofstream(rig) << "thermal:\n  rate_hz: 20\n";
  struct Case {
    std::string args, message;
    int code;
  };
  const Case cases[] = {
      {"--camera gige:10.0.0.1 --out " + out.string(), "--camera: expected aravis:ADDRESS_OR_SERIAL, got 'gige:10.0.0.1'", 1},
      {"--out " + out.string(), "give --rig RIG.yaml or one or more --camera", 2},
      {"--rig " + rig.string() + " --out " + out.string(), "no live sensor: set lidar.ouster (metadata, ports), rgb.device or thermal.device", 1},
      {"--camera aravis:127.0.0.1 --pixel-format yuv422 --out " + out.string(), "yuv422", 1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const auto r = runThermomap("record " + c.args);
    EXPECT_EQ(r.code, c.code) << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(rig.parent_path());
}
