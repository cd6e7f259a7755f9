#include <chrono>
#include <cmath>
#include <deque>

#include "host/pose_source.hpp"

namespace thermomap::host {
namespace {

class GivenPoses final : public PoseSource {
 public:
  GivenPoses(Trajectory T_W_I, const Rig& rig) : trajectory_(std::move(T_W_I)), T_I_L_(rig.lidar.T_I_L) {}

  void addImu(const ImuSample&) override {}
  void addScan(const PointCloud& scan) override {
    if (scan.size() == 0) {
      ++skipped_["scan with no points"];
      return;
    }
    pending_.push_back(scan);
  }

  std::optional<PosedScan> next() override {
    while (!pending_.empty()) {
      const auto start = std::chrono::steady_clock::now();
      PointCloud scan = std::move(pending_.front());
      pending_.pop_front();
      const Nanoseconds end = scan.endStamp();
      const auto T_end = trajectory_.at(end);
      if (!trajectory_.at(scan.stamp) || !T_end) {
        ++skipped_["scan outside the given trajectory"];
        continue;
      }
      PosedScan out;
      out.stamp = end;
      out.T_W_I = *T_end;
      out.pointsW.reserve(scan.size());
      // Points come in time order within a scan for every common LiDAR: reuse the pose while the
      // time stays the same, so the interpolation runs once per firing, not once per point.
      Nanoseconds lastT = -1;
      Eigen::Isometry3d T_W_L = Eigen::Isometry3d::Identity();
      for (std::size_t i = 0; i < scan.size(); ++i) {
        const Eigen::Vector3f& p = scan.points[i];
        if (!p.allFinite()) {
          ++skipped_["non-finite point"];
          continue;
        }
        const Nanoseconds t = scan.stamp + Nanoseconds(scan.timeOffset.empty() ? 0 : scan.timeOffset[i]);
        if (t != lastT) {
          T_W_L = *trajectory_.at(std::min(t, end)) * T_I_L_;
          lastT = t;
        }
        out.pointsW.push_back((T_W_L * p.cast<double>()).cast<float>());
      }
      covered_ = end;
      out.cpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      return out;
    }
    return std::nullopt;
  }

  std::optional<Eigen::Isometry3d> poseAt(Nanoseconds t) const override { return trajectory_.at(t); }
  Nanoseconds coveredUntil() const override { return covered_; }
  std::map<std::string, std::uint64_t> skipped() const override { return skipped_; }
  std::string name() const override { return "given trajectory"; }

 private:
  Trajectory trajectory_;
  Eigen::Isometry3d T_I_L_;
  std::deque<PointCloud> pending_;
  Nanoseconds covered_ = 0;
  std::map<std::string, std::uint64_t> skipped_;
};

}  // namespace

std::unique_ptr<PoseSource> makeGivenPoses(Trajectory T_W_I, const Rig& rig) {
  return std::make_unique<GivenPoses>(std::move(T_W_I), rig);
}

}  // namespace thermomap::host
