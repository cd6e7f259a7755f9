#include "core/trajectory.hpp"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/error.hpp"
#include "core/atomic_file.hpp"

namespace thermomap {

Trajectory::Trajectory(std::vector<StampedPose> poses) : poses_(std::move(poses)) {
  std::stable_sort(poses_.begin(), poses_.end(), [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  poses_.erase(std::unique(poses_.begin(), poses_.end(),
                           [](const StampedPose& a, const StampedPose& b) { return a.stamp == b.stamp; }),
               poses_.end());
}

Trajectory Trajectory::readTum(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open the trajectory");
  std::vector<StampedPose> poses;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string stampText;
    double v[7];
    fields >> stampText;
    for (double& x : v) fields >> x;
    std::string rest;
    if (!fields || (fields >> rest)) throw InputError(path.string() + ":" + std::to_string(number) + ": expected 8 numbers (stamp tx ty tz qx qy qz qw)");
    // Parse the stamp as seconds.nanoseconds without going through a double (exact for ROS stamps).
    Nanoseconds stamp = 0;
    try {
      const auto dot = stampText.find('.');
      const std::string whole = stampText.substr(0, dot);
      std::string frac = dot == std::string::npos ? "" : stampText.substr(dot + 1);
      if (whole.empty() || whole.find_first_not_of("0123456789-") != std::string::npos ||
          frac.find_first_not_of("0123456789") != std::string::npos)
        throw std::invalid_argument("stamp");
      frac = (frac + "000000000").substr(0, 9);
      stamp = std::stoll(whole) * kNanosecondsPerSecond + std::stoll(frac);
    } catch (const std::exception&) {
      throw InputError(path.string() + ":" + std::to_string(number) + ": bad stamp '" + stampText + "'");
    }
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (!(q.norm() > 1e-9)) throw InputError(path.string() + ":" + std::to_string(number) + ": zero quaternion");
    StampedPose p;
    p.stamp = stamp;
    p.T.linear() = q.normalized().toRotationMatrix();
    p.T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    poses.push_back(p);
  }
  if (poses.empty()) throw InputError(path.string() + ": the trajectory has no poses");
  return Trajectory(std::move(poses));
}

void Trajectory::writeTum(const std::filesystem::path& path) const {
  writeFileAtomically(path.string(), [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw (T_W_I, IMU frame in the world frame)\n" << std::fixed;
    for (const StampedPose& p : poses_) {
      const Eigen::Quaterniond q(p.T.linear());
      const Nanoseconds s = p.stamp;
      out << (s < 0 ? "-" : "") << std::llabs(s) / kNanosecondsPerSecond << "." << std::setw(9) << std::setfill('0')
          << std::llabs(s) % kNanosecondsPerSecond << std::setfill(' ') << std::setprecision(6) << " "
          << p.T.translation().x() << " " << p.T.translation().y() << " " << p.T.translation().z()
          << std::setprecision(9) << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
    }
  });
}

void Trajectory::append(Nanoseconds stamp, const Eigen::Isometry3d& T) {
  if (!poses_.empty() && stamp <= poses_.back().stamp) return;
  poses_.push_back({stamp, T});
}

Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  T.translation() = (1 - s) * a.translation() + s * b.translation();
  return T;
}

std::optional<Eigen::Isometry3d> Trajectory::at(Nanoseconds t) const {
  if (poses_.empty() || t < poses_.front().stamp || t > poses_.back().stamp) return std::nullopt;
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                                   [](const StampedPose& p, Nanoseconds x) { return p.stamp < x; });
  if (it->stamp == t) return it->T;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  return interpolatePose(a.T, b.T, double(t - a.stamp) / double(b.stamp - a.stamp));
}

double Trajectory::pathLength() const {
  double length = 0;
  for (std::size_t i = 1; i < poses_.size(); ++i)
    length += (poses_[i].T.translation() - poses_[i - 1].T.translation()).norm();
  return length;
}

}  // namespace thermomap
