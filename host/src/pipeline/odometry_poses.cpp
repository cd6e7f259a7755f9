#include <chrono>

#include "drivers/bag_reader.hpp"
#include "estimator/lio/odometry.hpp"
#include "pose_sources.hpp"

namespace thermomap::host {
namespace {

class OdometryPoses final : public PoseSource {
 public:
  explicit OdometryPoses(const Rig& rig) : odometry_(rig) {}

  void addImu(const ImuSample& s) override { odometry_.addImu(s); }
  void addScan(const PointCloud& scan) override { odometry_.addScan(scan); }
  std::optional<PosedScan> next() override {
    std::optional<estimator::ScanResult> r = odometry_.process();
    if (!r) return std::nullopt;
    covered_ = r->stamp;
    PosedScan s;
    s.stamp = r->stamp;
    s.T_W_I = r->T_W_I;
    s.pointsW = std::move(r->pointsW);
    s.degenerate = r->degenerate;
    s.cpuMs = r->processMs;
    return s;
  }
  std::optional<Eigen::Isometry3d> poseAt(Nanoseconds t) const override { return odometry_.poseAt(t); }
  Nanoseconds coveredUntil() const override { return covered_; }
  std::map<std::string, std::uint64_t> skipped() const override { return odometry_.skipped(); }
  std::string name() const override { return "odometry"; }
  Eigen::Matrix3d levelling() const override { return odometry_.levelling(); }

 private:
  estimator::Odometry odometry_;
  Nanoseconds covered_ = 0;
};

}  // namespace

std::unique_ptr<PoseSource> makeOdometryPoses(const Rig& rig) { return std::make_unique<OdometryPoses>(rig); }

std::unique_ptr<PoseSource> makeDefaultPoses(const Rig& rig, const drivers::sim::Simulator*) {
  return makeOdometryPoses(rig);
}

void playBag(drivers::BagReader& reader, const Rig& rig, const std::function<bool(const drivers::SensorMessage&)>& sink,
             const std::function<void(double)>& progress,
             const std::function<void(const drivers::BagSalvage&)>& opened) {
  if (opened) opened(reader.salvage());
  reader.requireTopic(rig.imu.topic);
  reader.requireTopic(rig.lidar.topic);
  std::vector<std::string> topics = {rig.imu.topic, rig.lidar.topic};
  std::uint64_t total = 0;
  for (const drivers::BagTopic& t : reader.topics()) {
    if (t.name == rig.rgb.imageTopic || t.name == rig.thermal.imageTopic) topics.push_back(t.name);
    if (std::find(topics.begin(), topics.end(), t.name) != topics.end()) total += t.count;
  }
  std::uint64_t done = 0, next = 0;
  reader.play(topics, [&](const drivers::SensorMessage& m) {
    if (progress && ++done >= next) {
      progress(total ? double(done) / double(total) : 0.0);
      next = done + total / 100 + 1;
    }
    return sink(m);
  });
  if (progress) progress(1.0);
}

}  // namespace thermomap::host
