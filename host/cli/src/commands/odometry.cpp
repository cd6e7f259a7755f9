// thermomap odometry: the LiDAR-inertial odometry over a bag (ROS1, MCAP, SQLite3 or a rosbag2
// directory). Writes the scan-end IMU poses (TUM), a downsampled map of the deskewed scans (PCD)
// and a summary with the input (salvaged or whole), per-scan timings, skipped-input counters and
// the degenerate-scan count. A bag that ends early is read up to its last whole message, with a
// warning.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "drivers/bag_reader.hpp"
#include "drivers/rig_yaml.hpp"
#include "estimator/lio/odometry.hpp"
#include "cli/commands.hpp"
#include "host/levelling.hpp"
#include "host/map_export.hpp"
#include "core/trajectory.hpp"

namespace thermomap::host {
namespace {

struct OdometryArgs {
  std::string bag, rig, out, imuTopic, lidarTopic;
  double mapVoxel = 0.1;
  bool noDeskew = false;
  estimator::OdometryOptions options;
};

// Voxel-grid accumulation of the deskewed scans: centroid and mean intensity per cell.
class MapGrid {
 public:
  explicit MapGrid(double voxel) : voxel_(voxel) {}
  void add(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& intensity) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f& p = points[i];
      const auto c = [&](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(double{v} / voxel_))) & 0x1FFFFF; };
      Cell& cell = cells_[c(p.x()) | (c(p.y()) << 21) | (c(p.z()) << 42)];
      cell.sum += p.cast<double>();
      cell.intensity += double{intensity[i]};
      ++cell.n;
    }
  }
  std::vector<MapPoint> points() const {
    std::vector<MapPoint> out;
    out.reserve(cells_.size());
    for (const auto& [key, cell] : cells_) {
      MapPoint m;
      const Eigen::Vector3d p = cell.sum / cell.n;
      m.position = glm::vec3(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      const auto level = static_cast<std::uint8_t>(std::clamp(cell.intensity / cell.n, 0.0, 255.0));
      m.rgb = glm::u8vec3(level, level, level);  // intensity as grey
      m.temperature = m.temperatureStd = m.temperatureMin = m.temperatureMax = std::nanf("");
      m.points = static_cast<std::uint32_t>(cell.n);
      out.push_back(m);
    }
    return out;
  }

 private:
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double intensity = 0;
    double n = 0;
  };
  double voxel_;
  std::unordered_map<std::uint64_t, Cell> cells_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1), std::ceil(q * static_cast<double>(v.size())) - 1))];
}

}  // namespace

Command addOdometryCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  auto args = std::make_shared<OdometryArgs>();
  estimator::OdometryOptions& o = args->options;
  Command c;
  c.app = app.add_subcommand("odometry", "LiDAR-inertial odometry over a bag: trajectory, map and timing summary");
  c.app->add_option("--bag", args->bag, "Bag with the IMU and LiDAR topics: ROS1 bag, MCAP file, SQLite3 file or rosbag2 directory")
      ->required();
  c.app->add_option("--rig", args->rig, "Rig YAML (topics, T_I_L, noise, LiDAR time offset)")->required();
  c.app->add_option("--out", args->out, "Output directory")->required();
  c.app->add_option("--imu-topic", args->imuTopic, "IMU topic (default: the rig's imu.topic)");
  c.app->add_option("--lidar-topic", args->lidarTopic, "LiDAR topic (default: the rig's lidar.topic)");
  c.app->add_option("--map-voxel", args->mapVoxel, "Voxel of the exported map (m)")->capture_default_str()->check(CLI::PositiveNumber);
  c.app->add_flag("--no-deskew", args->noDeskew, "Use every point as if measured at the scan end");
  c.app->add_option("--downsample", o.downsampleVoxel, "Voxel-grid filter of the scan for matching (m)")->capture_default_str()->check(CLI::PositiveNumber);
  c.app->add_option("--voxel-size", o.map.voxelSize, "Root voxel of the adaptive map (m)")->capture_default_str()->check(CLI::PositiveNumber);
  c.app->add_option("--max-iterations", o.maxIterations, "Iterations of the IESKF update")->capture_default_str()->check(CLI::PositiveNumber);
  c.app->add_option("--blind", o.blindDistance, "Points closer than this are dropped (m)")->capture_default_str()->check(CLI::NonNegativeNumber);
  c.app->add_option("--max-range", o.maxRange, "Points farther than this are dropped (m)")->capture_default_str()->check(CLI::PositiveNumber);
  c.app->add_flag("--estimate-extrinsic", o.estimateExtrinsic, "Also estimate the LiDAR-IMU extrinsic T_I_L");
  c.run = [args] {
    const Rig rig = drivers::readRigYaml(args->rig);
    const std::string imuTopic = args->imuTopic.empty() ? rig.imu.topic : args->imuTopic;
    const std::string lidarTopic = args->lidarTopic.empty() ? rig.lidar.topic : args->lidarTopic;
    estimator::OdometryOptions options = args->options;
    options.deskew = !args->noDeskew;
    drivers::BagReader bag(args->bag);
    const drivers::BagSalvage salvage = bag.salvage();
    if (salvage.salvaged) std::cerr << "odometry: warning: " << drivers::salvageWarning(salvage) << "\n";
    bag.requireTopic(imuTopic);
    bag.requireTopic(lidarTopic);
    std::filesystem::create_directories(args->out);

    estimator::Odometry lio(rig, options);
    Trajectory trajectory;
    MapGrid grid(args->mapVoxel);
    std::vector<double> ms;
    int degenerate = 0;
    const auto drain = [&] {
      while (auto r = lio.process()) {
        trajectory.append(r->stamp, r->T_W_I);
        ms.push_back(r->processMs);
        degenerate += r->degenerate ? 1 : 0;
        grid.add(r->pointsW, r->intensity);
      }
    };
    bag.play({imuTopic, lidarTopic}, [&](const drivers::SensorMessage& m) {
      if (const auto* imu = std::get_if<ImuSample>(&m.data)) {
        lio.addImu(*imu);
      } else if (const auto* scan = std::get_if<PointCloud>(&m.data)) {
        PointCloud s = *scan;
        s.stamp -= rig.lidar.timeOffset;  // into the IMU clock
        lio.addScan(s);
        drain();
      }
      return true;
    });
    drain();
    if (trajectory.empty()) throw InputError(args->bag + ": the odometry produced no pose (no scan after the IMU initialisation)");

    const std::filesystem::path out(args->out);
    // Both upright by the final gravity estimate (the odometry's frame leans by the accelerometer bias).
    const Eigen::Matrix3d R_G_W = lio.levelling();
    levelled(R_G_W, trajectory).writeTum(out / "trajectory.tum");
    std::vector<MapPoint> mapPoints = grid.points();
    levelPoints(R_G_W, mapPoints);
    writePcd(out / "map.pcd", mapPoints);
    nlohmann::json skipped = nlohmann::json::object();
    for (const auto& [reason, n] : lio.skipped()) skipped[reason] = n;
    for (const auto& [reason, n] : bag.skipped()) skipped["bag: " + reason] = n;
    double sum = 0;
    for (double v : ms) sum += v;
    const nlohmann::json summary = {
        {"input", {{"bag", args->bag}, {"format", drivers::bagFormatName(bag.format())}, {"salvaged", salvage.salvaged},
                   {"recovered_messages", salvage.recoveredMessages}, {"lost_bytes", salvage.lostBytes}}},
        {"scans", ms.size()},
        {"scan_ms", {{"median", percentile(ms, 0.5)}, {"p95", percentile(ms, 0.95)}, {"max", percentile(ms, 1.0)}, {"mean", sum / static_cast<double>(ms.size())}}},
        {"degenerate_scans", degenerate},
        {"skipped", skipped},
        {"path_length_m", trajectory.pathLength()},
        {"duration_s", toSeconds(trajectory.poses().back().stamp - trajectory.poses().front().stamp)},
        {"map_points", grid.points().size()},
        {"map_planes", lio.map().planes()}};
    writeFileAtomically((out / "summary.json").string(), [&](std::ostream& s) { s << summary.dump(2) << "\n"; });
    std::printf("odometry: %zu scans over %.1f s, %.1f m; median %.2f ms, p95 %.2f ms per scan; %d degenerate\n", ms.size(),
                summary["duration_s"].get<double>(), trajectory.pathLength(), percentile(ms, 0.5), percentile(ms, 0.95), degenerate);
    for (const auto& [reason, n] : lio.skipped()) std::printf("odometry: skipped %s: %llu\n", reason.c_str(), static_cast<unsigned long long>(n));
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
