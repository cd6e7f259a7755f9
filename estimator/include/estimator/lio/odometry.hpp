#pragma once
// LiDAR-inertial odometry (FAST-LIO2 filter, VoxelMap map): IMU static initialisation, IESKF
// propagation, backward-propagation deskew, iterated point-to-plane update against an
// adaptive voxel map, degeneracy detection. W is the first IMU pose levelled by the static
// start (origin there, yaw of its heading, z against the mean specific force, so tilted by the
// accelerometer bias over g); the filter estimates gravity in W, and levelling() turns W upright.
// Feed IMU samples and scans in time order; process() returns one result per scan once the IMU
// covers its end. Bad input is skipped and counted by reason (skipped()).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.hpp"
#include "core/sensor_data.hpp"
#include "estimator/lio/imu_propagation.hpp"
#include "estimator/lio/voxel_map.hpp"

namespace thermomap::estimator {

struct OdometryOptions {
  // IMU initialisation: the rig must rest for initDuration seconds at the start.
  double initDuration = 1.0;       // s
  double initMaxAccelStd = 0.15;   // m/s^2, per-axis std over the window; more means "moved"
  double initMaxGyroStd = 0.02;    // rad/s
  double imuNoiseScale = 1.0;      // multiplies the rig's noise densities
  Nanoseconds imuMaxGap = 50'000'000;  // a larger step between IMU samples is a gap
  double gapAccelSigma = 5.0;      // m/s^2, unknown acceleration assumed across a gap
  double gapGyroSigma = 1.0;       // rad/s, unknown rate assumed across a gap
  // Scan preprocessing.
  double blindDistance = 0.5;      // m, closer points (the rig, the operator) are dropped
  double maxRange = 100.0;         // m (and at most the rig's LiDAR max range)
  double downsampleVoxel = 0.3;    // m, voxel-grid filter of the points used by the update
  bool deskew = true;              // move each point to the scan end with its own pose
  double bearingSigma = 0.0015;    // rad, LiDAR beam direction noise (range noise from the rig)
  // Iterated update.
  int maxIterations = 4;
  double convergeRotation = 1e-4;  // rad: stop when an iteration moves less than this...
  double convergeTranslation = 1e-4;  // ...and this (m)
  double outlierSigma = 3.0;       // residuals beyond this many sigma are rejected
  // The share of a scan's point-to-plane information the update takes. The points' errors are
  // not independent (one plane fit serves many, the map's planes carry their own pose errors):
  // at full weight the filter believes the scan's pose to millimetres, and the accelerometer
  // bias and gravity soak up its centimetre-scale wander (a map tilted by 0.2 deg on `hall`).
  // Estimating the extrinsic needs the full information to converge within a walk: those runs
  // take all of it.
  double scanInformationShare = 0.1;
  int minMatches = 20;             // fewer matched points: the scan only extends the map
  // A direction of the pose is degenerate when the scan's information along it is below this
  // (1/m^2; rotations as the displacement at the features' mean range): 1000 = 3 cm from one scan.
  double degeneracyThreshold = 1000.0;
  bool estimateExtrinsic = false;  // also estimate T_I_L (starts at the rig's value)
  VoxelMapOptions map;             // adaptive voxel map
  double poseWindow = 5.0;         // s of IMU-rate poses kept for poseAt()
};

struct ScanResult {
  Nanoseconds stamp = 0;  // scan end time (the state time)
  Eigen::Isometry3d T_W_I = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> poseCovariance = Eigen::Matrix<double, 6, 6>::Zero();  // [rotation (body), position]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // in W
  std::vector<Eigen::Vector3f> pointsW;  // deskewed scan in W (all valid points)
  std::vector<float> intensity;          // one per pointsW entry
  bool degenerate = false;
  // Eigenvalues of the scan's 6x6 pose information (ascending, 1/m^2, rotation scaled by the
  // features' mean range) and the weakest direction [rotation (rad), position (m)], unit norm.
  Eigen::Matrix<double, 6, 1> informationEigenvalues = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> weakestDirection = Eigen::Matrix<double, 6, 1>::Zero();
  int degenerateDirections = 0;
  int iterations = 0;
  int downsampledPoints = 0;
  int matchedPoints = 0;
  double processMs = 0;  // CPU time of this scan
};

class Odometry {
 public:
  explicit Odometry(const Rig& rig, const OdometryOptions& options = {});
  ~Odometry();
  Odometry(const Odometry&) = delete;
  Odometry& operator=(const Odometry&) = delete;

  void addImu(const ImuSample& s);       // in time order; bad samples skipped and counted
  void addScan(const PointCloud& scan);  // LiDAR frame, stamps in the IMU clock
  // The next buffered scan, once IMU samples cover its end time; nullopt when none is ready.
  // Throws InputError when the rig moved during the IMU initialisation window.
  std::optional<ScanResult> process();
  // T_W_I at t inside the processed window (IMU rate); nullopt outside.
  std::optional<Eigen::Isometry3d> poseAt(Nanoseconds t) const;
  const std::map<std::string, std::uint64_t>& skipped() const { return skipped_; }

  bool initialised() const { return initialised_; }
  const NavState& state() const { return x_; }
  const StateCovariance& covariance() const { return P_; }
  const VoxelMap& map() const { return map_; }
  // R_G_W: the smallest rotation that turns the gravity estimate to -z (identity before the
  // initialisation). The estimate converges as the rig turns; one rotation of everything in W
  // by the last one gives a map whose z is up.
  Eigen::Matrix3d levelling() const;

 private:
  void skip(const std::string& reason, std::uint64_t n = 1) { skipped_[reason] += n; }
  void initialise();
  std::optional<ScanResult> processScan(const PointCloud& scan);

  Rig rig_;
  OdometryOptions options_;
  ImuNoise noise_;
  std::deque<ImuSample> imu_;
  std::deque<PointCloud> scans_;
  bool initialised_ = false;
  Nanoseconds initEnd_ = 0;
  NavState x_;
  StateCovariance P_ = StateCovariance::Zero();
  ImuSample lastImu_;  // the IMU reading at the state time
  VoxelMap map_;
  std::deque<std::pair<Nanoseconds, Eigen::Isometry3d>> poses_;
  std::map<std::string, std::uint64_t> skipped_;
  std::vector<std::pair<Nanoseconds, Nanoseconds>> imuGaps_;
  Nanoseconds lastImuStamp_ = 0;
  bool haveImu_ = false, haveScan_ = false;
  Nanoseconds lastScanStamp_ = 0;
  int scansProcessed_ = 0;
};

}  // namespace thermomap::estimator
