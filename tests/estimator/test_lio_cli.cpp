// thermomap odometry and eval-trajectory as a user runs them: a simulated bag (IMU + LiDAR,
// written here from the simulator) in, trajectory / map / summary out, accuracy checked by the
// evaluation command; clear errors for a moving start and bad arguments.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "drivers/bag_writer.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/simulator.hpp"
#include "core/trajectory.hpp"
#include "support/run_cli.hpp"

namespace thermomap {
namespace {

namespace fs = std::filesystem;
using drivers::sim::Sensor;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// IMU and LiDAR streams of a simulated walk, as `thermomap simulate` records them, without
// the cameras (which take most of the simulation time).
void writeSequence(const drivers::sim::SimOptions& o, const fs::path& dir) {
  fs::create_directories(dir);
  const drivers::sim::Simulator sim(o);
  const Rig& rig = sim.rig();
  {
    drivers::BagWriter bag((dir / "sequence.bag").string());
    std::size_t next = 0;
    const std::vector<ImuSample>& imu = sim.imu();
    for (int k = 0; k < sim.frameCount(Sensor::Lidar); ++k) {
      const PointCloud scan = sim.lidarScan(k);
      for (; next < imu.size() && imu[next].stamp <= scan.endStamp(); ++next) bag.writeImu(rig.imu.topic, rig.imu.frameId, imu[next]);
      bag.writePointCloud(rig.lidar.topic, rig.lidar.frameId, scan);
    }
    for (; next < imu.size(); ++next) bag.writeImu(rig.imu.topic, rig.imu.frameId, imu[next]);
    bag.close();
  }
  drivers::writeRigYaml((dir / "rig.yaml").string(), rig);
  Trajectory truth;
  for (const ImuSample& s : sim.imu()) truth.append(s.stamp, sim.T_W_I(toSeconds(s.stamp - o.startStamp)));
  truth.writeTum(dir / "groundtruth.tum");
}

class OdometryCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("thermomap_lio_cli_" + std::to_string(::getpid())));
    drivers::sim::SimOptions o;
    o.duration = 6;
    o.rig.lidar.timeOffset = 2'000'000;  // the command must take the LiDAR clock offset out
    writeSequence(o, *dir_ / "walk");
    o.duration = 2;
    o.staticStart = 0;
    writeSequence(o, *dir_ / "moving");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* OdometryCli::dir_ = nullptr;

TEST_F(OdometryCli, WritesTrajectoryMapAndSummaryThatEvaluateWithinBounds) {
  const fs::path in = *dir_ / "walk", out = *dir_ / "out";
  const test::CliResult r = test::runThermomap("odometry --bag " + (in / "sequence.bag").string() + " --rig " +
                                               (in / "rig.yaml").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("odometry: 50 scans"), std::string::npos) << r.output;

  const nlohmann::json summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["scans"], 50);  // 6 s at 10 Hz less the 1 s initialisation window
  EXPECT_EQ(summary["skipped"]["scan_before_imu_init"], 10);
  EXPECT_EQ(summary["degenerate_scans"], 0);
  const double median = summary["scan_ms"]["median"], p95 = summary["scan_ms"]["p95"], max = summary["scan_ms"]["max"];
  EXPECT_GT(median, 0.0);
  EXPECT_LE(median, p95);
  EXPECT_LE(p95, max);

  const Trajectory t = Trajectory::readTum(out / "trajectory.tum");
  EXPECT_EQ(t.size(), 50u);
  const std::string pcd = slurp(out / "map.pcd");
  ASSERT_EQ(pcd.rfind("# .PCD v0.7", 0), 0u);
  const auto at = pcd.find("\nPOINTS ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GT(std::stoll(pcd.substr(at + 8)), 10000);

  const test::CliResult e = test::runThermomap("eval-trajectory --estimate " + (out / "trajectory.tum").string() + " --truth " +
                                               (in / "groundtruth.tum").string() + " --json " + (out / "eval.json").string());
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("ATE RMSE: "), std::string::npos) << e.output;
  const nlohmann::json eval = nlohmann::json::parse(slurp(out / "eval.json"));
  EXPECT_EQ(eval["matched"], 50);
  EXPECT_LT(eval["ate_rmse_m"].get<double>(), 0.05);
  EXPECT_GT(eval["path_length_m"].get<double>(), 3.0);
}

TEST_F(OdometryCli, MovingStartIsOneClearError) {
  const fs::path in = *dir_ / "moving";
  const test::CliResult r = test::runThermomap("odometry --bag " + (in / "sequence.bag").string() + " --rig " +
                                               (in / "rig.yaml").string() + " --out " + (*dir_ / "moving_out").string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("rig moved during IMU initialisation"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(*dir_ / "moving_out" / "trajectory.tum"));
}

TEST_F(OdometryCli, BadArgumentsAreUsageOrInputErrors) {
  const fs::path in = *dir_ / "walk";
  EXPECT_EQ(test::runThermomap("odometry --rig " + (in / "rig.yaml").string() + " --out /tmp/x").code, 2);
  const test::CliResult topic = test::runThermomap("odometry --bag " + (in / "sequence.bag").string() + " --rig " +
                                                   (in / "rig.yaml").string() + " --lidar-topic /nope --out " + (*dir_ / "x").string());
  EXPECT_EQ(topic.code, 1);
  EXPECT_NE(topic.output.find("/nope"), std::string::npos) << topic.output;
  const test::CliResult missing = test::runThermomap("eval-trajectory --estimate /nonexistent.tum --truth " + (in / "groundtruth.tum").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("/nonexistent.tum"), std::string::npos) << missing.output;
  // An estimate outside the truth's time span cannot be evaluated.
  {
    std::ofstream f(*dir_ / "far.tum");
    f << "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0 1\n3.0 0 0 0 0 0 0 1\n";
  }
  const test::CliResult far = test::runThermomap("eval-trajectory --estimate " + (*dir_ / "far.tum").string() + " --truth " +
                                                 (in / "groundtruth.tum").string());
  EXPECT_EQ(far.code, 1);
  EXPECT_NE(far.output.find("inside the truth's time span"), std::string::npos) << far.output;
}

}  // namespace
}  // namespace thermomap
