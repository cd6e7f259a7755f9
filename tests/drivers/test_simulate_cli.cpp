// thermomap simulate from the command line: the five files, atomically written, deterministic
// per seed, progress on stderr, and bad input as one clear line with exit code 1.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string stderrText;
};

Result simulate(const std::string& args) {
  const fs::path err = fs::temp_directory_path() / ("thermomap_cli_err_" + std::to_string(::getpid()));
  const std::string command = std::string(THERMOMAP_EXE) + " simulate " + args + " 2>" + err.string();
  const int status = std::system(command.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.stderrText = ss.str();
  fs::remove(err);
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SimulateCli, WritesTheFilesDeterministicallyPerSeed) {
  const fs::path base = fs::temp_directory_path() / ("thermomap_cli_" + std::to_string(::getpid()));
  const std::string common = "--scene hall --time 18:34 --duration 0.3 --lidar spinning32 ";
  const Result a = simulate(common + "--seed 5 --out " + (base / "a").string());
  const Result b = simulate(common + "--seed 5 --out " + (base / "b").string());
  const Result c = simulate(common + "--seed 6 --out " + (base / "c").string());
  ASSERT_EQ(a.code, 0) << a.stderrText;
  ASSERT_EQ(b.code, 0) << b.stderrText;
  ASSERT_EQ(c.code, 0) << c.stderrText;
  EXPECT_NE(a.stderrText.find("100.0% sequence.bag"), std::string::npos) << a.stderrText;
  for (const char* name : {"sequence.bag", "rig.yaml", "groundtruth.tum", "scene.ply", "anomalies_truth.json"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::exists(base / "a" / name));
    EXPECT_FALSE(fs::exists(base / "a" / (std::string(name) + ".tmp")));
    EXPECT_EQ(slurp(base / "a" / name), slurp(base / "b" / name));  // same seed: same bytes
  }
  EXPECT_NE(slurp(base / "a" / "sequence.bag"), slurp(base / "c" / "sequence.bag"));  // other noise
  EXPECT_EQ(slurp(base / "a" / "groundtruth.tum"), slurp(base / "c" / "groundtruth.tum"));  // same truth
  // The spinning LiDAR's clouds carry a ring per point, read back by python3-rosbag.
  FILE* pipe = popen(("/usr/bin/python3 " THERMOMAP_BAG_SUMMARY " " + (base / "a" / "sequence.bag").string()).c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string json;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) json.append(buf, n);
  EXPECT_EQ(pclose(pipe), 0);
  const nlohmann::json bag = nlohmann::json::parse(json);
  EXPECT_EQ(bag["/points_raw"]["first"]["fields"].back(), nlohmann::json::parse(R"(["ring", 20, 4, 1])"));
  EXPECT_EQ(bag["/points_raw"]["first"]["point_step"], 24);
  EXPECT_EQ(bag["/points_raw"]["count"], 3);
  fs::remove_all(base);
}

TEST(SimulateCli, BadInputIsOneClearLine) {
  const std::string out = " --out " + (fs::temp_directory_path() / "thermomap_cli_never").string();
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"--scene moon", "thermomap: scene: unknown scene 'moon' (known: plaza, hall, plant, random:SEED, or a scene .yaml file)\n"},
           {"--time 7pm", "thermomap: --time: expected HH:MM between 00:00 and 23:59, got '7pm'\n"},
           {"--duration 0", "thermomap: simulate: duration must be in (0, 3600] seconds, got 0\n"},
           {"--lidar hdl64", "thermomap: --lidar: unknown model 'hdl64' (expected avia or spinning32)\n"},
           {"--motion run", "thermomap: --motion: unknown motion 'run' (expected walk or handheld)\n"},
           {"--outage radar:1:2",
            "thermomap: --outage: expected SENSOR:START:END with SENSOR imu|lidar|rgb|thermal, got 'radar:1:2'\n"},
       }) {
    const Result r = simulate(c.args + out);
    EXPECT_EQ(r.code, 1) << c.args;
    EXPECT_EQ(r.stderrText, c.message) << c.args;
  }
  EXPECT_FALSE(fs::exists(fs::temp_directory_path() / "thermomap_cli_never"));
  EXPECT_EQ(simulate("--scene plaza").code, 2);  // --out is required: a usage error
}
