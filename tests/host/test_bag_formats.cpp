// Every command speaks every format: `thermomap simulate --format ros1|mcap|sqlite3` writes one
// sequence three ways, `map` on each gives the same map byte for byte and the same figures,
// `bag-info --messages` lists the same messages, and a cut recording is mapped with the salvage
// warning and repaired by `bag-repair` into a whole bag with every recovered message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "core/rig.hpp"
#include "drivers/rig_yaml.hpp"
#include "support/run_cli.hpp"
#include "support/small_rig.hpp"
#include "support/run_command.hpp"
#include "support/scratch.hpp"

namespace fs = std::filesystem;
using thermomap::test::runThermomap;

namespace {

const char* const kFormats[] = {"ros1", "mcap", "sqlite3"};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The default spinning rig with small cameras and a sparse LiDAR: 2.5 s simulate and map in
// about a second each on lavapipe. The rig rests 1.2 s, so the odometry initialises.
void writeSmallRig(const fs::path& path) {
  thermomap::test::writeSmallRig(path, thermomap::LidarModel::Spinning32, 4, 4, 10);
}

// The stdout of `thermomap bag-info ARGS` (the salvage warning goes to stderr).
std::string bagInfo(const std::string& args) {
  return thermomap::test::runCommand(std::string(THERMOMAP_EXE) + " bag-info " + args + " 2>/dev/null");
}

// bag-info --messages: one JSON object per line.
std::vector<nlohmann::json> messagesOf(const fs::path& bag, const std::string& flags = "") {
  std::vector<nlohmann::json> out;
  std::istringstream lines(bagInfo(bag.string() + " --messages " + flags));
  for (std::string line; std::getline(lines, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

nlohmann::json bagInfoJson(const fs::path& bag) { return nlohmann::json::parse(bagInfo(bag.string() + " --json")); }

// "sensor_msgs/msg/Imu" and "sensor_msgs/Imu" name one type.
std::string ros1Name(std::string type) {
  const auto at = type.find("/msg/");
  return at == std::string::npos ? type : type.erase(at, 4);
}

// (topic, type, log time) of every message, sorted: messages of one stamp may come in any order.
std::vector<std::tuple<std::string, std::string, std::int64_t>> identities(const std::vector<nlohmann::json>& messages) {
  std::vector<std::tuple<std::string, std::string, std::int64_t>> out;
  for (const nlohmann::json& m : messages)
    out.emplace_back(m["topic"], ros1Name(m["type"]), m["log_time_ns"].get<std::int64_t>());
  std::sort(out.begin(), out.end());
  return out;
}

// Every message line as text, sorted (bytes, times and sequence numbers included).
std::multiset<std::string> lines(const std::vector<nlohmann::json>& messages) {
  std::multiset<std::string> out;
  for (const nlohmann::json& m : messages) out.insert(m.dump());
  return out;
}

// The first `bytes` of a file, as a recorder killed mid-write leaves it.
fs::path cutCopy(const fs::path& from, const fs::path& to, std::size_t bytes) {
  const std::string all = slurp(from);
  std::ofstream(to, std::ios::binary).write(all.data(), static_cast<std::streamsize>(std::min(bytes, all.size())));
  return to;
}

class BagFormats : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(thermomap::test::scratchFile("bag_formats", "run"));
    fs::create_directories(*root_);
    writeSmallRig(*root_ / "small_rig.yaml");
    for (const char* format : kFormats) {
      const fs::path out = *root_ / format;
      const thermomap::test::CliResult r =
          runThermomap(std::string("simulate --scene hall --duration 2.5 --static-start 1.2 --lidar spinning32 --rig ") +
                       (*root_ / "small_rig.yaml").string() + " --format " + format + " --out " + out.string());
      ASSERT_EQ(r.code, 0) << r.output;
      fs::remove(out / "scene.ply");  // no truth: the accuracy evaluation is not what these tests check
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(root_->parent_path());
    delete root_;
  }
  static fs::path dir(const char* format) { return *root_ / format; }
  static fs::path bag(const char* format) {
    const std::string f = format;
    return dir(format) / (f == "ros1" ? "sequence.bag" : f == "mcap" ? "sequence.mcap" : "sequence");
  }
  static fs::path* root_;
};
fs::path* BagFormats::root_ = nullptr;

TEST_F(BagFormats, SimulateWritesEachFormatWhole) {
  EXPECT_TRUE(fs::is_regular_file(bag("ros1")));
  EXPECT_TRUE(fs::is_regular_file(bag("mcap")));
  EXPECT_TRUE(fs::is_regular_file(bag("sqlite3") / "metadata.yaml"));
  EXPECT_TRUE(fs::is_regular_file(bag("sqlite3") / "sequence_0.db3"));
  for (const char* format : kFormats) {
    SCOPED_TRACE(format);
    EXPECT_FALSE(fs::exists(bag(format).string() + ".tmp"));
    const nlohmann::json info = bagInfoJson(bag(format));
    EXPECT_EQ(info["format"], format);
    EXPECT_EQ(info["salvaged"], false);
    EXPECT_EQ(info["lost_bytes"], 0);
    EXPECT_EQ(info["recovered_messages"], 0);
    EXPECT_EQ(info["messages"], 627);  // 501 IMU samples at 200 Hz, 25 of each of the other five topics, one thermal status
  }
  const thermomap::test::CliResult bad = runThermomap("simulate --format bag --out " + (*root_ / "never").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_FALSE(fs::exists(*root_ / "never"));
}

TEST_F(BagFormats, MapsAreBitIdenticalAcrossFormats) {
  std::vector<nlohmann::json> summaries;
  for (const char* format : kFormats) {
    SCOPED_TRACE(format);
    // The simulate folder itself: map finds its bag and rig.yaml there.
    const thermomap::test::CliResult r =
        runThermomap("map --bag " + dir(format).string() + " --no-snapshots --out " + (*root_ / "map" / format).string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    summaries.push_back(nlohmann::json::parse(slurp(*root_ / "map" / format / "summary.json")));
    EXPECT_EQ(summaries.back()["input"]["bag"], bag(format).string());
    EXPECT_EQ(summaries.back()["input"]["salvaged"], false);
    EXPECT_EQ(summaries.back()["input"]["recovered_messages"], 0);
    EXPECT_EQ(summaries.back()["input"]["lost_bytes"], 0);
  }
  ASSERT_GT(summaries[0]["counters"]["voxels_with_temperature"].get<int>(), 1000);
  ASSERT_GT(summaries[0]["frames"].get<int>(), 10);
  for (const char* name : {"map.ply", "map.pcd", "map.vtp", "trajectory.tum", "anomalies.json"}) {
    SCOPED_TRACE(name);
    const std::string ros1 = slurp(*root_ / "map" / "ros1" / name);
    ASSERT_FALSE(ros1.empty());
    EXPECT_TRUE(slurp(*root_ / "map" / "mcap" / name) == ros1);
    EXPECT_TRUE(slurp(*root_ / "map" / "sqlite3" / name) == ros1);
  }
  for (std::size_t i = 1; i < summaries.size(); ++i) {
    EXPECT_EQ(summaries[i]["frames"], summaries[0]["frames"]);
    EXPECT_EQ(summaries[i]["counters"], summaries[0]["counters"]);
    EXPECT_EQ(summaries[i]["data_seconds"], summaries[0]["data_seconds"]);
  }
}

TEST_F(BagFormats, BagInfoListsTheSameMessagesInEveryFormat) {
  const std::vector<nlohmann::json> ros1 = messagesOf(bag("ros1"));
  ASSERT_EQ(ros1.size(), 627u);
  for (const nlohmann::json& m : ros1)
    for (const char* key : {"topic", "type", "log_time_ns", "publish_time_ns", "sequence", "size"})
      ASSERT_TRUE(m.contains(key)) << key << " missing in " << m.dump();
  for (const char* format : {"mcap", "sqlite3"}) {
    SCOPED_TRACE(format);
    const std::vector<nlohmann::json> other = messagesOf(bag(format));
    EXPECT_EQ(identities(other), identities(ros1));
    // Log-time order, as the pipeline reads them.
    for (std::size_t i = 1; i < other.size(); ++i)
      ASSERT_LE(other[i - 1]["log_time_ns"].get<std::int64_t>(), other[i]["log_time_ns"].get<std::int64_t>());
  }
  // --data: the bytes in hex, as long as the size says.
  const std::vector<nlohmann::json> withData = messagesOf(bag("mcap"), "--data");
  ASSERT_EQ(withData.size(), 627u);
  for (const nlohmann::json& m : withData)
    ASSERT_EQ(m["data_hex"].get<std::string>().size(), 2 * m["size"].get<std::size_t>());
  // CDR: the encapsulation header of little-endian CDR first.
  EXPECT_EQ(withData[0]["data_hex"].get<std::string>().substr(0, 8), "00010000");
}

TEST_F(BagFormats, CutRecordingsAreMappedWithTheWarningAndRepairedWhole) {
  for (const char* format : {"ros1", "mcap"}) {
    SCOPED_TRACE(format);
    // In the MCAP file this falls inside the first of its two zstd chunks: what is recovered
    // comes from that cut chunk.
    const fs::path cut = cutCopy(bag(format), *root_ / (std::string("cut.") + format),
                                 fs::file_size(bag(format)) * 2 / 3);
    const nlohmann::json info = bagInfoJson(cut);
    ASSERT_EQ(info["salvaged"], true) << info.dump(2);
    const std::uint64_t recovered = info["recovered_messages"];
    EXPECT_GT(recovered, 300u);
    EXPECT_LT(recovered, 627u);
    EXPECT_EQ(info["messages"], recovered);
    EXPECT_EQ(info["data_end"].get<std::uint64_t>() + info["lost_bytes"].get<std::uint64_t>(), fs::file_size(cut));

    // map: one warning line naming the file, where the data ends and what was recovered.
    const fs::path mapOut = *root_ / (std::string("cut_map_") + format);
    const thermomap::test::CliResult map = runThermomap("map --bag " + cut.string() + " --rig " +
                                                        (dir(format) / "rig.yaml").string() + " --no-snapshots --out " +
                                                        mapOut.string());
    ASSERT_EQ(map.code, 0) << map.output;
    const std::string warning = "map: warning: " + cut.string() + ": the recording ends early: data ends at byte " +
                                std::to_string(info["data_end"].get<std::uint64_t>()) + " (" +
                                std::to_string(info["lost_bytes"].get<std::uint64_t>()) + " bytes lost); recovered " +
                                std::to_string(recovered) + " whole messages\n";
    EXPECT_NE(map.output.find(warning), std::string::npos) << map.output;
    const nlohmann::json summary = nlohmann::json::parse(slurp(mapOut / "summary.json"));
    EXPECT_EQ(summary["input"]["salvaged"], true);
    EXPECT_EQ(summary["input"]["recovered_messages"], recovered);
    EXPECT_EQ(summary["input"]["lost_bytes"], info["lost_bytes"]);
    EXPECT_GT(summary["frames"].get<int>(), 0);

    // bag-repair: a whole bag of the same format with every recovered message, bytes and all.
    const fs::path repaired = *root_ / (std::string("repaired.") + format);
    const thermomap::test::CliResult repair = runThermomap("bag-repair " + cut.string() + " " + repaired.string());
    ASSERT_EQ(repair.code, 0) << repair.output;
    const nlohmann::json whole = bagInfoJson(repaired);
    EXPECT_EQ(whole["format"], format);
    EXPECT_EQ(whole["salvaged"], false);
    EXPECT_EQ(whole["messages"], recovered);
    EXPECT_EQ(lines(messagesOf(repaired, "--data")), lines(messagesOf(cut, "--data")));
  }
}

TEST_F(BagFormats, RepairConvertsBetweenRos2ContainersAndRefusesToReserialize) {
  const fs::path sqlite = *root_ / "from_mcap";
  const thermomap::test::CliResult r =
      runThermomap("bag-repair " + bag("mcap").string() + " " + sqlite.string() + " --format sqlite3");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(bagInfoJson(sqlite)["format"], "sqlite3");
  // SQLite3 keeps no publish time or sequence: those compare equal only as (topic, type, time).
  EXPECT_EQ(identities(messagesOf(sqlite, "--data")), identities(messagesOf(bag("mcap"))));
  std::multiset<std::string> mcapBytes, sqliteBytes;
  for (const nlohmann::json& m : messagesOf(bag("mcap"), "--data")) mcapBytes.insert(m["data_hex"].get<std::string>());
  for (const nlohmann::json& m : messagesOf(sqlite, "--data")) sqliteBytes.insert(m["data_hex"].get<std::string>());
  EXPECT_EQ(sqliteBytes, mcapBytes);

  const fs::path never = *root_ / "never.mcap";
  const thermomap::test::CliResult ros1ToMcap =
      runThermomap("bag-repair " + bag("ros1").string() + " " + never.string() + " --format mcap");
  EXPECT_EQ(ros1ToMcap.code, 1);
  EXPECT_NE(ros1ToMcap.output.find(bag("ros1").string() + ": holds ROS1-serialized messages"), std::string::npos)
      << ros1ToMcap.output;
  EXPECT_FALSE(fs::exists(never));
  EXPECT_FALSE(fs::exists(never.string() + ".tmp"));
}

TEST_F(BagFormats, OdometryReadsEveryFormatAndRecordsTheInput) {
  std::string trajectory;
  for (const char* format : kFormats) {
    SCOPED_TRACE(format);
    const fs::path out = *root_ / (std::string("odometry_") + format);
    const thermomap::test::CliResult r = runThermomap("odometry --bag " + bag(format).string() + " --rig " +
                                                      (dir(format) / "rig.yaml").string() + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json summary = nlohmann::json::parse(slurp(out / "summary.json"));
    EXPECT_EQ(summary["input"]["format"], format);
    EXPECT_EQ(summary["input"]["salvaged"], false);
    EXPECT_EQ(summary["input"]["recovered_messages"], 0);
    EXPECT_EQ(summary["input"]["lost_bytes"], 0);
    if (trajectory.empty()) trajectory = slurp(out / "trajectory.tum");
    else EXPECT_TRUE(slurp(out / "trajectory.tum") == trajectory);
  }
  EXPECT_FALSE(trajectory.empty());
}

}  // namespace
