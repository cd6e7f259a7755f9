// The thermal camera's flat-field correction status (`<image topic>/status`, std_msgs/String
// with a JSON body): encode and decode, a clear error for every malformed body, which frames the
// recorded states flag, and the simulator's states written into ROS1 and ROS 2 bags and read back.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "drivers/bag_reader.hpp"
#include "drivers/bag_writer.hpp"
#include "drivers/recorded_thermal_status.hpp"
#include "drivers/sim/playback.hpp"
#include "drivers/sim/recorder.hpp"
#include "drivers/thermal_status.hpp"
#include "support/scratch.hpp"

using namespace thermomap;
using drivers::ThermalStatus;

namespace {

constexpr const char* kTopic = "/thermal/image_raw";

void expectError(const std::string& body, const std::string& message) {
  SCOPED_TRACE(body);
  try {
    drivers::decodeThermalStatus(body, 5, "bag.bag: /t/status message at 5 ns");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "bag.bag: /t/status message at 5 ns: " + message);
  }
}

}  // namespace

TEST(ThermalStatus, EncodesAndDecodesTheDocumentedObject) {
  EXPECT_EQ(drivers::thermalStatusTopic(kTopic), "/thermal/image_raw/status");
  const std::string text = drivers::encodeThermalStatus({1'700'000'000'123'456'789, true});
  EXPECT_EQ(text, R"({"ffc":"in_progress","stamp_ns":1700000000123456789})");
  const ThermalStatus back = drivers::decodeThermalStatus(text, 0, "w");
  EXPECT_TRUE(back.ffcInProgress);
  EXPECT_EQ(back.stamp, 1'700'000'000'123'456'789);
  // Lepton's other states do not freeze the image; without stamp_ns the bag time is taken.
  for (const char* state : {"idle", "imminent", "complete"}) {
    const ThermalStatus s = drivers::decodeThermalStatus(std::string(R"({"ffc": ")") + state + R"(", "note": 1})", 42, "w");
    EXPECT_FALSE(s.ffcInProgress) << state;
    EXPECT_EQ(s.stamp, 42);
  }
}

TEST(ThermalStatus, MalformedBodiesAreOneClearError) {
  expectError("FFC", "not a JSON object: 'FFC'");
  expectError("[1]", "not a JSON object: '[1]'");
  expectError(R"({"stamp_ns": 3})", "ffc: missing (expected idle, imminent, in_progress or complete)");
  expectError(R"({"ffc": true})", "ffc: unknown true (expected idle, imminent, in_progress or complete)");
  expectError(R"({"ffc": "busy"})", "ffc: unknown 'busy' (expected idle, imminent, in_progress or complete)");
  expectError(R"({"ffc": "idle", "stamp_ns": 1.5})", "stamp_ns: expected an integer (ns), got 1.5");
  expectError(R"({"ffc": "idle", "stamp_ns": "now"})", "stamp_ns: expected an integer (ns), got \"now\"");
}

TEST(RecordedThermalStatus, AStateHoldsFromItsStampToTheNext) {
  const drivers::RecordedThermalStatus none;
  EXPECT_FALSE(none.recorded());
  EXPECT_FALSE(none.ffcInProgress(100));
  // Given out of order: sorted by stamp.
  const drivers::RecordedThermalStatus s({{300, false}, {100, false}, {200, true}, {400, true}, {450, true}, {500, false}});
  EXPECT_TRUE(s.recorded());
  EXPECT_FALSE(s.ffcInProgress(99));  // before the first state
  EXPECT_FALSE(s.ffcInProgress(100));
  EXPECT_FALSE(s.ffcInProgress(199));
  EXPECT_TRUE(s.ffcInProgress(200));
  EXPECT_TRUE(s.ffcInProgress(299));
  EXPECT_FALSE(s.ffcInProgress(300));
  EXPECT_TRUE(s.ffcInProgress(470));
  EXPECT_FALSE(s.ffcInProgress(500));
  EXPECT_FALSE(s.ffcInProgress(10'000));
  EXPECT_EQ(s.corrections(), 2u);  // 400 and 450 are one correction reported twice
}

TEST(RecordedThermalStatus, ABadMessageNamesTheBagTopicAndTime) {
  const std::filesystem::path bag = test::scratchFile("thermal_status", "bad.bag");
  {
    drivers::BagWriter w(bag.string());
    w.writeString(drivers::thermalStatusTopic(kTopic), 5'000'000'000, R"({"ffc": "shutter"})");
    w.close();
  }
  drivers::BagReader reader(bag.string());
  try {
    drivers::RecordedThermalStatus(reader, kTopic);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), bag.string() + ": /thermal/image_raw/status message at 5000000000 ns: ffc: unknown "
                                                     "'shutter' (expected idle, imminent, in_progress or complete)");
  }
  drivers::BagReader again(bag.string());
  EXPECT_FALSE(drivers::RecordedThermalStatus(again, "/other/image_raw").recorded());  // no such topic
  std::filesystem::remove_all(bag.parent_path());
}

// The simulator's camera corrects at 0.5-0.6 s: its bag says so, in every format, for exactly the
// frozen frames.
TEST(RecordedThermalStatus, TheSimulatorsFlagsReadBackFromEveryBagFormat) {
  drivers::sim::SimOptions o;
  o.duration = 1.0;
  o.staticStart = 0.2;
  o.rig.thermalEffects.ffcMinIntervalS = 0.5;
  o.rig.thermalEffects.ffcMaxIntervalS = 0.6;
  o.rig.rgb.model.width = 320;  // the RGB images are not looked at: small ones write faster
  o.rig.rgb.model.height = 256;
  o.rig.rgb.model.cx = 159.5;
  o.rig.rgb.model.cy = 127.5;
  const drivers::sim::Simulator sim(o);
  const std::vector<ThermalStatus> changes = drivers::sim::thermalStatusChanges(sim);
  ASSERT_EQ(changes.size(), 3u);  // idle, in_progress, idle
  const std::vector<std::pair<drivers::BagFormat, std::string>> formats = {
      {drivers::BagFormat::ros1, "s.bag"}, {drivers::BagFormat::mcap, "s.mcap"}, {drivers::BagFormat::sqlite3, "s"}};
  for (const auto& [format, name] : formats) {
    SCOPED_TRACE(name);
    const std::filesystem::path bag = test::scratchFile("thermal_status", name);
    drivers::sim::writeBag(sim, bag.string(), format);
    drivers::BagReader reader(bag.string());
    const drivers::RecordedThermalStatus status(reader, sim.rig().thermal.imageTopic);
    ASSERT_TRUE(status.recorded());
    EXPECT_EQ(status.corrections(), 1u);
    int flagged = 0;
    for (int k = 0; k < sim.frameCount(drivers::sim::Sensor::Thermal); ++k) {
      const Nanoseconds stamp = sim.recordedStamp(drivers::sim::Sensor::Thermal, sim.frameTime(drivers::sim::Sensor::Thermal, k));
      EXPECT_EQ(status.ffcInProgress(stamp), sim.thermalFrozen(k)) << "frame " << k;
      flagged += status.ffcInProgress(stamp);
    }
    EXPECT_EQ(flagged, 3);
    for (const drivers::BagTopic& t : reader.topics()) {
      if (t.name == drivers::thermalStatusTopic(sim.rig().thermal.imageTopic)) {
        EXPECT_EQ(t.count, 3u);
      }
    }
  }
  std::filesystem::remove_all(test::scratchFile("thermal_status", "x").parent_path());
}
