#include "estimator/lio/odometry.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "core/error.hpp"
#include "estimator/lio/downsample.hpp"
#include "estimator/lio/so3.hpp"

namespace thermomap::estimator {
namespace {

using Vector24 = Eigen::Matrix<double, kStateDim, 1>;
constexpr Nanoseconds kScanOverlapTolerance = 1'000'000;  // 1 ms: stamps of real drivers overlap slightly

double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// The propagated state at an IMU stamp and the motion of the step that starts there.
struct Knot {
  Nanoseconds stamp;
  Eigen::Matrix3d R;
  Eigen::Vector3d p, v, accelW, omega;
};

// LiDAR point covariance: range noise along the beam, bearing noise across it.
Eigen::Matrix3d pointCovariance(const Eigen::Vector3d& pL, double rangeSigma, double bearingSigma) {
  const double r = pL.norm();
  const Eigen::Vector3d b = pL / std::max(r, 1e-6);
  const Eigen::Matrix3d bb = b * b.transpose();
  const double across = r * bearingSigma;
  return rangeSigma * rangeSigma * bb + across * across * (Eigen::Matrix3d::Identity() - bb);
}

std::string fmt(const char* format, double a, double b, double c, double d, double e) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, format, a, b, c, d, e);
  return buffer;
}

void requireOption(bool ok, const std::string& what) {
  if (!ok) throw InputError("odometry options: " + what);
}

// The steps of Odometry::processScan, in its order.

using Mat12 = Eigen::Matrix<double, 12, 12>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Poses = std::deque<std::pair<Nanoseconds, Eigen::Isometry3d>>;

// The points of a scan the filter uses: finite, between the blind distance and the range limit.
struct ValidPoints {
  std::vector<int> index;  // into the scan
  Nanoseconds end = 0;     // the latest point time, at least the state time
  std::uint64_t nonFinite = 0;
};

ValidPoints selectValidPoints(const PointCloud& scan, double blindDistance, double maxRange, Nanoseconds stateStamp) {
  ValidPoints out;
  out.index.reserve(scan.size());
  out.end = stateStamp;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3f& q = scan.points[i];
    if (!q.allFinite()) {
      ++out.nonFinite;
      continue;
    }
    const double r = q.cast<double>().norm();
    if (r < blindDistance || r > maxRange) continue;
    out.index.push_back(static_cast<int>(i));
    out.end = std::max(out.end, scan.stamp + static_cast<Nanoseconds>(scan.timeOffset[i]));
  }
  return out;
}

Knot knotAt(const NavState& x) { return Knot{x.stamp, x.R, x.p, x.v, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}; }

// Across a gap the mid-point rule guesses the motion: widen the covariance by what an unknown
// acceleration and rate could do over dt seconds, so the next scan can correct the state.
void widenAcrossGap(StateCovariance& P, double dt, const OdometryOptions& o) {
  P.block<3, 3>(idx::vel, idx::vel).diagonal().array() += std::pow(o.gapAccelSigma * dt, 2);
  P.block<3, 3>(idx::pos, idx::pos).diagonal().array() += std::pow(0.5 * o.gapAccelSigma * dt * dt, 2);
  P.block<3, 3>(idx::rot, idx::rot).diagonal().array() += std::pow(o.gapGyroSigma * dt, 2);
}

// Propagates x and P through the buffered IMU samples up to tEnd (the last step ends on a
// sample interpolated at tEnd), consuming them. `last` is the reading at the state time, on
// return that at the new one. Returns the state at every IMU stamp with the motion of the step
// that starts there.
std::vector<Knot> propagateToScanEnd(NavState& x, StateCovariance& P, std::deque<ImuSample>& imu, ImuSample& last,
                                     Nanoseconds tEnd, const ImuNoise& noise, const OdometryOptions& o) {
  std::vector<Knot> knots{knotAt(x)};
  const auto step = [&](const ImuSample& a, const ImuSample& b) {
    const StepMotion m = propagate(x, &P, a, b, noise);
    if (b.stamp - a.stamp > o.imuMaxGap) widenAcrossGap(P, toSeconds(b.stamp - a.stamp), o);
    knots.back().accelW = m.accelW;
    knots.back().omega = m.omega;
    knots.push_back(knotAt(x));
  };
  ImuSample prev = last;
  while (!imu.empty() && imu.front().stamp <= tEnd) {
    step(prev, imu.front());
    prev = imu.front();
    imu.pop_front();
  }
  if (prev.stamp < tEnd && !imu.empty()) {
    const ImuSample e = interpolate(prev, imu.front(), tEnd);
    step(prev, e);
    prev = e;
  }
  last = prev;
  return knots;
}

// Whether an IMU gap overlaps the window (start, end); gaps that end by `end` are forgotten.
bool overlapsImuGap(std::vector<std::pair<Nanoseconds, Nanoseconds>>& gaps, Nanoseconds start, Nanoseconds end) {
  bool inGap = false;
  for (const auto& [a, b] : gaps) inGap = inGap || (b > start && a < end);
  gaps.erase(std::remove_if(gaps.begin(), gaps.end(), [&](const auto& g) { return g.second <= end; }), gaps.end());
  return inGap;
}

// T_Iend_Ik of the propagation.
Eigen::Isometry3d relativePose(const Knot& end, const Knot& k) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = end.R.transpose() * k.R;
  T.translation() = end.R.transpose() * (k.p - end.p);
  return T;
}

// The poses at the knots after the first, given the pose T_W_Iend at the last one.
void appendKnotPoses(Poses& poses, const std::vector<Knot>& knots, const Eigen::Isometry3d& T_W_Iend) {
  const Knot& end = knots.back();
  for (std::size_t k = 1; k < knots.size(); ++k) poses.emplace_back(knots[k].stamp, T_W_Iend * relativePose(end, knots[k]));
}

// A propagation step's start state and acceleration in the scan-end frame.
struct StepInEnd {
  Eigen::Matrix3d R;  // R_end^T R_k
  Eigen::Vector3d p, v, a;
};

std::vector<StepInEnd> stepsInEndFrame(const std::vector<Knot>& knots) {
  const Knot& end = knots.back();
  std::vector<StepInEnd> steps(knots.size());
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const Knot& kn = knots[k];
    steps[k] = StepInEnd{end.R.transpose() * kn.R, end.R.transpose() * (kn.p - end.p), end.R.transpose() * kn.v,
                         end.R.transpose() * kn.accelW};
  }
  return steps;
}

// The index of the knot whose step contains t. Points come nearly in time order: the step of
// the previous point, `seg`, is tried first.
std::size_t stepContaining(const std::vector<Knot>& knots, Nanoseconds t, std::size_t seg) {
  if (knots[seg].stamp <= t && (seg + 1 == knots.size() || t < knots[seg + 1].stamp)) return seg;
  const auto it = std::upper_bound(knots.begin(), knots.end(), t, [](Nanoseconds v, const Knot& kn) { return v < kn.stamp; });
  return static_cast<std::size_t>(it - knots.begin()) - 1;
}

// Deskew: every valid point, in the IMU frame, to the scan end with the pose at its own time
// (without deskew: only into the IMU frame). Each step's motion is expressed in the end frame
// once, so a point costs a rotation and a few vector operations.
std::vector<Eigen::Vector3d> deskewToScanEnd(const PointCloud& scan, const std::vector<int>& valid,
                                             const std::vector<Knot>& knots, const Eigen::Matrix3d& R_IL,
                                             const Eigen::Vector3d& p_IL, bool deskew) {
  const Nanoseconds windowStart = knots.front().stamp;
  const std::vector<StepInEnd> steps = stepsInEndFrame(knots);
  std::vector<Eigen::Vector3d> pointsEnd(valid.size());
  std::size_t seg = 0;
  for (std::size_t j = 0; j < valid.size(); ++j) {
    const auto i = static_cast<std::size_t>(valid[j]);
    const Eigen::Vector3d pI = R_IL * scan.points[i].cast<double>() + p_IL;
    if (!deskew) {
      pointsEnd[j] = pI;
      continue;
    }
    const Nanoseconds t = std::max(scan.stamp + static_cast<Nanoseconds>(scan.timeOffset[i]), windowStart);
    seg = stepContaining(knots, t, seg);
    const double tau = toSeconds(t - knots[seg].stamp);
    const Eigen::Vector3d u = knots[seg].omega * tau;  // rotation within the step, exp to second order (tau <= 5 ms)
    const Eigen::Vector3d uxp = u.cross(pI);
    const Eigen::Vector3d rotated = pI + uxp + 0.5 * u.cross(uxp);
    const StepInEnd& m = steps[seg];
    pointsEnd[j] = m.R * rotated + m.p + m.v * tau + 0.5 * m.a * tau * tau;
  }
  return pointsEnd;
}

struct Feature {
  Eigen::Vector3d pI, pL;
  Eigen::Matrix3d covI;
  const Plane* plane = nullptr;  // matched in the previous iteration
};

std::vector<Feature> downsampledFeatures(const std::vector<Eigen::Vector3d>& pointsEnd, const Eigen::Matrix3d& R_IL,
                                         const Eigen::Vector3d& p_IL, double voxel, double rangeNoise, double bearingSigma) {
  const std::vector<int> kept = voxelDownsample(pointsEnd, voxel);
  std::vector<Feature> features;
  features.reserve(kept.size());
  for (const int j : kept) {
    const Eigen::Vector3d pI = pointsEnd[static_cast<std::size_t>(j)];
    const Eigen::Vector3d pL = R_IL.transpose() * (pI - p_IL);
    features.push_back(Feature{pI, pL, R_IL * pointCovariance(pL, rangeNoise, bearingSigma) * R_IL.transpose(), nullptr});
  }
  return features;
}

// The features' mean range from the IMU, at least 1 m: the degeneracy test measures rotations
// as the displacement they cause there.
double meanFeatureRange(const std::vector<Feature>& features) {
  double sum = 0;
  for (const Feature& f : features) sum += f.pI.norm();
  return std::max(1.0, sum / std::max<double>(1.0, static_cast<double>(features.size())));
}

// The scan's point-to-plane normal equations in the update's 12 coordinates: rotation and
// position of the pose, then of the extrinsic (zero without it).
struct NormalEquations {
  Mat12 HtWH = Mat12::Zero();
  Vec12 HtWr = Vec12::Zero();
  int matched = 0;
};

// The plane for a feature at pW. After a small step (< 2 cm, 0.1 deg: `reuse`) the plane found
// before is kept while the point still passes the sigma test on it; otherwise it is searched again.
bool matchPlane(const Feature& f, const Eigen::Vector3d& pW, const Eigen::Matrix3d& covW, bool reuse, const VoxelMap& map,
                double outlierSigma, PlaneMatch& m) {
  bool found = false;
  if (f.plane && reuse) {
    const double r = f.plane->normal.dot(pW - f.plane->centre);
    const double var = f.plane->distanceVariance(pW) + f.plane->normal.dot(covW * f.plane->normal);
    found = var > 0 && r * r <= outlierSigma * outlierSigma * var;
    if (found) m = PlaneMatch{f.plane, r, var};
  }
  return found || map.match(pW, covW, outlierSigma, m);
}

// The residual's Jacobian for a body point pI on the plane of world normal nW (pL: the point in
// the LiDAR frame, for the extrinsic's part).
Vec12 planeJacobian(const Eigen::Vector3d& pI, const Eigen::Vector3d& pL, const NavState& xi, const Eigen::Vector3d& nW,
                    bool estimateExtrinsic) {
  const Eigen::Vector3d nI = xi.R.transpose() * nW;
  Vec12 h;
  h.segment<3>(0) = pI.cross(nI);
  h.segment<3>(3) = nW;
  if (estimateExtrinsic) {
    h.segment<3>(6) = pL.cross(xi.R_IL.transpose() * nI);
    h.segment<3>(9) = nI;
  } else {
    h.segment<6>(6).setZero();
  }
  return h;
}

// Matches every feature at the state xi and sums the matched ones' weighted equations; each
// feature remembers its plane (none when unmatched).
NormalEquations accumulateMatches(std::vector<Feature>& features, const NavState& xi, bool reuse, const VoxelMap& map,
                                  const OdometryOptions& o) {
  NormalEquations eq;
  for (Feature& f : features) {
    // With the extrinsic in the state the body point moves with it (pL is the deskewed point
    // in the LiDAR frame).
    const Eigen::Vector3d pI = o.estimateExtrinsic ? Eigen::Vector3d(xi.R_IL * f.pL + xi.p_IL) : f.pI;
    const Eigen::Vector3d pW = xi.R * pI + xi.p;
    const Eigen::Matrix3d covW = xi.R * f.covI * xi.R.transpose();
    PlaneMatch m;
    if (!matchPlane(f, pW, covW, reuse, map, o.outlierSigma, m)) {
      f.plane = nullptr;
      continue;
    }
    f.plane = m.plane;
    const Vec12 h = planeJacobian(pI, f.pL, xi, m.plane->normal, o.estimateExtrinsic);
    const double w = 1.0 / m.variance;
    eq.HtWH.selfadjointView<Eigen::Upper>().rankUpdate(h, w);
    eq.HtWr += w * m.residual * h;
    ++eq.matched;
  }
  eq.HtWH = eq.HtWH.selfadjointView<Eigen::Upper>();
  return eq;
}

// Degeneracy: directions of the pose the scan barely constrains keep the IMU prediction.
// Rotations are measured as the displacement they cause at the features' mean range, so
// rotation and translation information compare in the same unit (1/m^2). Records the
// eigenvalues, the weakest direction and the degenerate count in `result`.
void removeDegenerateDirections(NormalEquations& eq, double meanRange, double threshold, ScanResult& result) {
  Eigen::Matrix<double, 6, 1> d;
  d << Eigen::Vector3d::Constant(meanRange), Eigen::Vector3d::Ones();
  const Eigen::Matrix<double, 6, 6> scaled = d.cwiseInverse().asDiagonal() * eq.HtWH.topLeftCorner<6, 6>() * d.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(scaled);
  result.informationEigenvalues = eig.eigenvalues();
  result.weakestDirection = d.cwiseInverse().asDiagonal() * eig.eigenvectors().col(0);
  result.weakestDirection.normalize();
  int weak = 0;
  Eigen::Matrix<double, 6, 6> keep = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < 6; ++k) {
    if (eig.eigenvalues()(k) < threshold) ++weak;
    else keep += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
  }
  result.degenerateDirections = weak;
  result.degenerate = weak > 0;
  if (weak > 0) {
    // Project the information onto the well-constrained subspace (orthogonal in the scaled
    // coordinates): G = D^-1 Q D, information G^T A G, gradient G^T b.
    Mat12 G = Mat12::Identity();
    G.topLeftCorner<6, 6>() = d.cwiseInverse().asDiagonal() * keep * d.asDiagonal();
    eq.HtWH = G.transpose() * eq.HtWH * G;
    eq.HtWr = G.transpose() * eq.HtWr;
  }
}

// Gauss-Newton step of  |x - prior|^2_P^-1 + sum w r^2  about xi, over the first n state
// coordinates; A receives the step's information matrix (the posterior's inverse covariance).
Eigen::VectorXd gaussNewtonStep(const NormalEquations& eq, const NavState& xi, const NavState& prior,
                                const Eigen::MatrixXd& Pinv, int n, bool estimateExtrinsic, Eigen::MatrixXd& A) {
  const Vector24 delta = xi.minus(prior);
  A = Pinv;
  Eigen::VectorXd rhs = -Pinv * delta.head(n);
  const int cols[4] = {idx::rot, idx::pos, idx::rotIL, idx::posIL};
  const int blocks = estimateExtrinsic ? 4 : 2;
  for (int a = 0; a < blocks; ++a) {
    rhs.segment<3>(cols[a]) -= eq.HtWr.segment<3>(3 * a);
    for (int b = 0; b < blocks; ++b) A.block<3, 3>(cols[a], cols[b]) += eq.HtWH.block<3, 3>(3 * a, 3 * b);
  }
  return A.ldlt().solve(rhs);
}

// Iterated update of x and P against the map, over the state up to gravity (and the extrinsic
// when it is estimated). Iterations stop at convergence, or before their step when too few
// features match; the state keeps the prediction when none took a step.
void iteratedUpdate(NavState& x, StateCovariance& P, std::vector<Feature>& features, const VoxelMap& map, double meanRange,
                    const OdometryOptions& o, ScanResult& result) {
  const int n = o.estimateExtrinsic ? kStateDim : idx::rotIL;
  const double share = o.estimateExtrinsic ? 1.0 : o.scanInformationShare;
  const NavState prior = x;
  const Eigen::MatrixXd Pinv = P.topLeftCorner(n, n).ldlt().solve(Eigen::MatrixXd::Identity(n, n));
  NavState xi = x;
  Eigen::MatrixXd A;
  bool updated = false;
  bool reuse = false;  // whether the last step was small enough to keep the planes
  for (int it = 0; it < o.maxIterations; ++it) {
    NormalEquations eq = accumulateMatches(features, xi, reuse, map, o);
    result.matchedPoints = eq.matched;
    if (eq.matched < o.minMatches) break;
    removeDegenerateDirections(eq, meanRange, o.degeneracyThreshold, result);
    eq.HtWH *= share;
    eq.HtWr *= share;
    const Eigen::VectorXd dx = gaussNewtonStep(eq, xi, prior, Pinv, n, o.estimateExtrinsic, A);
    Vector24 full = Vector24::Zero();
    full.head(n) = dx;
    xi = xi.plus(full);
    updated = true;
    result.iterations = it + 1;
    if (dx.segment<3>(idx::rot).norm() < o.convergeRotation && dx.segment<3>(idx::pos).norm() < o.convergeTranslation) break;
    reuse = dx.segment<3>(idx::rot).norm() < 2e-3 && dx.segment<3>(idx::pos).norm() < 0.02;
  }
  if (updated) {
    x = xi;
    const Eigen::MatrixXd Pn = A.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
    P.topLeftCorner(n, n) = 0.5 * (Pn + Pn.transpose());
  }
}

// The features in W with the corrected pose; the pose uncertainty widens each point.
std::vector<MapPoint> featuresInWorld(const std::vector<Feature>& features, const NavState& x, const StateCovariance& P,
                                      bool estimateExtrinsic) {
  std::vector<MapPoint> mapPoints;
  mapPoints.reserve(features.size());
  const Eigen::Matrix3d Prot = P.block<3, 3>(idx::rot, idx::rot), Ppos = P.block<3, 3>(idx::pos, idx::pos);
  for (const Feature& f : features) {
    const Eigen::Vector3d pI = estimateExtrinsic ? Eigen::Vector3d(x.R_IL * f.pL + x.p_IL) : f.pI;
    const Eigen::Matrix3d Jr = -x.R * so3::hat(pI);
    mapPoints.push_back(MapPoint{x.R * pI + x.p, x.R * f.covI * x.R.transpose() + Jr * Prot * Jr.transpose() + Ppos});
  }
  return mapPoints;
}

// The full deskewed scan in W with its intensities (zero where the scan has none).
void writeDeskewedScan(ScanResult& result, const Eigen::Isometry3d& T_W_I, const std::vector<Eigen::Vector3d>& pointsEnd,
                       const std::vector<int>& valid, const PointCloud& scan) {
  result.pointsW.reserve(valid.size());
  result.intensity.reserve(valid.size());
  for (std::size_t j = 0; j < valid.size(); ++j) {
    result.pointsW.push_back((T_W_I * pointsEnd[j]).cast<float>());
    const auto i = static_cast<std::size_t>(valid[j]);
    result.intensity.push_back(scan.intensity.empty() ? 0.0f : scan.intensity[i]);
  }
}

// The accelerometer bias a static start leaves open (m/s^2, per axis): the initialisation
// reads bias plus gravity and cannot split them.
constexpr double kAccelBiasSigma = 5e-2;

// At rest the accelerometer reads R^T (-g) + b_a: a bias error db_a moves the gravity that fits
// the reading by R db_a. The prior of [b_a, g] says so (gravity's tilts dg = M db_a, fully
// correlated with the bias), plus the noise of the mean reading (meanSigma, m/s^2) on g alone.
// Once the rig turns, the bias turns with it while gravity stays: both become observable.
void setGravityPrior(const NavState& x, StateCovariance& P, double biasSigma, double meanSigma) {
  const Eigen::Matrix<double, 3, 2> T = gravityTangent(x.g);
  const Eigen::Matrix<double, 2, 3> M = (T.transpose() * T).ldlt().solve(T.transpose() * x.R);
  const Eigen::Matrix3d Pba = Eigen::Matrix3d::Identity() * biasSigma * biasSigma;
  const double tiltSigma = meanSigma / x.g.norm();
  P.block<3, 3>(idx::ba, idx::ba) = Pba;
  P.block<2, 3>(idx::grav, idx::ba) = M * Pba;
  P.block<3, 2>(idx::ba, idx::grav) = (M * Pba).transpose();
  P.block<2, 2>(idx::grav, idx::grav) = M * Pba * M.transpose() + Eigen::Matrix2d::Identity() * tiltSigma * tiltSigma;
}

}  // namespace

Odometry::Odometry(const Rig& rig, const OdometryOptions& options)
    : rig_(rig), options_(options), noise_(ImuNoise::fromRig(rig.imu, options.imuNoiseScale)), map_(options.map) {
  const OdometryOptions& o = options_;
  requireOption(o.initDuration > 0, "init_duration must be positive");
  requireOption(o.imuNoiseScale > 0, "imu_noise_scale must be positive");
  requireOption(o.imuMaxGap > 0, "imu_max_gap must be positive");
  requireOption(o.blindDistance >= 0 && o.maxRange > o.blindDistance, "max_range must exceed blind_distance >= 0");
  requireOption(o.downsampleVoxel > 0, "downsample_voxel must be positive");
  requireOption(o.maxIterations >= 1, "max_iterations must be at least 1");
  requireOption(o.outlierSigma > 0, "outlier_sigma must be positive");
  requireOption(o.scanInformationShare > 0 && o.scanInformationShare <= 1, "scan_information_share must be in (0, 1]");
  requireOption(o.map.voxelSize > 0 && o.map.maxDepth >= 0 && o.map.minPoints >= 3 && o.map.maxPointsPerVoxel >= o.map.minPoints,
                "map: voxel_size > 0, max_depth >= 0, min_points >= 3, max_points_per_voxel >= min_points");
  x_.R_IL = rig.lidar.T_I_L.linear();
  x_.p_IL = rig.lidar.T_I_L.translation();
}

Odometry::~Odometry() = default;

void Odometry::addImu(const ImuSample& s) {
  if (!finite(s.gyro) || !finite(s.accel)) return skip("imu_nonfinite");
  if (haveImu_) {
    if (s.stamp == lastImuStamp_) return skip("imu_duplicate_stamp");
    if (s.stamp < lastImuStamp_) return skip("imu_out_of_order");
    if (s.stamp - lastImuStamp_ > options_.imuMaxGap) {
      skip("imu_gap");
      imuGaps_.emplace_back(lastImuStamp_, s.stamp);
    }
  }
  haveImu_ = true;
  lastImuStamp_ = s.stamp;
  imu_.push_back(s);
}

void Odometry::addScan(const PointCloud& scan) {
  if (haveScan_) {
    if (scan.stamp == lastScanStamp_) return skip("scan_duplicate_stamp");
    if (scan.stamp < lastScanStamp_) return skip("scan_out_of_order");
  }
  haveScan_ = true;
  lastScanStamp_ = scan.stamp;
  scans_.push_back(scan);
}

void Odometry::initialise() {
  if (imu_.empty() || lastImuStamp_ - imu_.front().stamp < fromSeconds(options_.initDuration)) return;
  const Nanoseconds end = imu_.front().stamp + fromSeconds(options_.initDuration);
  Eigen::Vector3d sumA = Eigen::Vector3d::Zero(), sumW = Eigen::Vector3d::Zero();
  Eigen::Vector3d sumA2 = Eigen::Vector3d::Zero(), sumW2 = Eigen::Vector3d::Zero();
  double n = 0;
  ImuSample last = imu_.front();
  while (!imu_.empty() && imu_.front().stamp <= end) {
    last = imu_.front();
    imu_.pop_front();
    sumA += last.accel, sumW += last.gyro;
    sumA2 += last.accel.cwiseAbs2(), sumW2 += last.gyro.cwiseAbs2();
    n += 1;
  }
  const Eigen::Vector3d meanA = sumA / n, meanW = sumW / n;
  const double stdA = (sumA2 / n - meanA.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt().maxCoeff();
  const double stdW = (sumW2 / n - meanW.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt().maxCoeff();
  // A noisy IMU at rest (a LiDAR's built-in one: ~0.25 m/s^2 per sample at 100 Hz) scatters by
  // its own white noise, sigma = density * sqrt(rate / 2): the limits are at least twice that.
  const double whiteA = rig_.imu.accelNoise * std::sqrt(rig_.imu.rateHz / 2);
  const double whiteW = rig_.imu.gyroNoise * std::sqrt(rig_.imu.rateHz / 2);
  const double limitA = std::max(options_.initMaxAccelStd, 2 * whiteA);
  const double limitW = std::max(options_.initMaxGyroStd, 2 * whiteW);
  if (stdA > limitA || stdW > limitW || meanA.norm() < 5.0)
    throw InputError(fmt("rig moved during IMU initialisation: accelerometer std %.3f m/s^2 (limit %.3f), gyroscope std "
                         "%.4f rad/s (limit %.4f) over the first %.2f s; start the recording with the rig at rest",
                         stdA, limitA, stdW, limitW, options_.initDuration));
  // Roll and pitch from the mean specific force; yaw zero, so W takes the heading of the first
  // pose. W is this first pose's frame (the map is built in it): the pose is exact by definition,
  // and what the rest cannot tell apart, the accelerometer bias against a tilt of gravity, is in g.
  const Eigen::Matrix3d tilt = Eigen::Quaterniond::FromTwoVectors(meanA, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double yaw = std::atan2(tilt(1, 0), tilt(0, 0));
  x_.R = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
  x_.p.setZero();
  x_.v.setZero();
  x_.bg = meanW;
  x_.ba.setZero();
  x_.g = Eigen::Vector3d(0, 0, -meanA.norm());
  x_.stamp = last.stamp;
  P_.setZero();
  const auto set = [&](int i, double sigma) { P_.block<3, 3>(i, i).diagonal().setConstant(sigma * sigma); };
  // With the extrinsic estimated the map, built through it, is oriented only to the extrinsic's
  // uncertainty, and so is the first pose against it.
  set(idx::rot, options_.estimateExtrinsic ? 3e-3 : 1e-4);
  set(idx::pos, 1e-4);
  set(idx::vel, 1e-3);
  set(idx::bg, 1e-3);
  setGravityPrior(x_, P_, kAccelBiasSigma, rig_.imu.accelNoise / std::sqrt(options_.initDuration));
  if (options_.estimateExtrinsic) {
    set(idx::rotIL, 1e-2);
    set(idx::posIL, 2e-2);
  }
  lastImu_ = last;
  initEnd_ = last.stamp;
  initialised_ = true;
  poses_.emplace_back(x_.stamp, x_.pose());
}

Eigen::Matrix3d Odometry::levelling() const {
  if (!initialised_) return Eigen::Matrix3d::Identity();
  return Eigen::Quaterniond::FromTwoVectors(x_.g, -Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

std::optional<ScanResult> Odometry::process() {
  if (!initialised_) {
    initialise();
    if (!initialised_) {
      // Scans wait for the initialisation, but not without bound (a bag whose IMU starts late).
      while (scans_.size() > 50) {
        skip("scan_before_imu_init");
        scans_.pop_front();
      }
      return std::nullopt;
    }
  }
  while (!scans_.empty()) {
    const PointCloud& scan = scans_.front();
    if (scan.stamp < initEnd_) {
      skip("scan_before_imu_init");
      scans_.pop_front();
      continue;
    }
    if (scan.stamp < x_.stamp - kScanOverlapTolerance) {
      skip("scan_older_than_state");
      scans_.pop_front();
      continue;
    }
    if (scan.timeOffset.size() != scan.points.size() || (!scan.intensity.empty() && scan.intensity.size() != scan.points.size())) {
      skip("scan_malformed");
      scans_.pop_front();
      continue;
    }
    Nanoseconds end = scan.stamp;
    for (const std::uint32_t dt : scan.timeOffset) end = std::max(end, scan.stamp + static_cast<Nanoseconds>(dt));
    if (lastImuStamp_ < end) return std::nullopt;  // wait for the IMU to cover the scan
    const PointCloud current = std::move(scans_.front());
    scans_.pop_front();
    if (auto result = processScan(current)) return result;
  }
  return std::nullopt;
}

std::optional<ScanResult> Odometry::processScan(const PointCloud& scan) {
  const double cpuStart = cpuMs();
  const OdometryOptions& o = options_;

  // 1. Valid points.
  const ValidPoints valid = selectValidPoints(scan, o.blindDistance, std::min(o.maxRange, rig_.lidar.maxRange), x_.stamp);
  if (valid.nonFinite) skip("lidar_nonfinite_points", valid.nonFinite);
  if (valid.index.empty()) {
    skip("scan_no_valid_points");
    return std::nullopt;
  }
  if (valid.end <= x_.stamp) {
    skip("scan_older_than_state");
    return std::nullopt;
  }

  // 2. Propagation to the scan end, keeping the state at every IMU stamp for the deskew.
  const std::vector<Knot> knots = propagateToScanEnd(x_, P_, imu_, lastImu_, valid.end, noise_, o);
  if (overlapsImuGap(imuGaps_, knots.front().stamp, valid.end)) {
    // The state moved on the IMU alone across the gap; the scan is not trusted for an update.
    skip("scan_during_imu_gap");
    appendKnotPoses(poses_, knots, x_.pose());
    return std::nullopt;
  }

  // 3. Deskew, with the extrinsic as it was before the update (the features keep it too).
  const std::vector<Eigen::Vector3d> pointsEnd = deskewToScanEnd(scan, valid.index, knots, x_.R_IL, x_.p_IL, o.deskew);

  // 4. Downsampled features with their covariance in the IMU frame.
  std::vector<Feature> features =
      downsampledFeatures(pointsEnd, x_.R_IL, x_.p_IL, o.downsampleVoxel, rig_.lidar.rangeNoise, o.bearingSigma);

  // 5. Iterated update against the map.
  ScanResult result;
  result.downsampledPoints = static_cast<int>(features.size());
  if (!map_.empty()) iteratedUpdate(x_, P_, features, map_, meanFeatureRange(features), o, result);

  // 6. Map update with the corrected pose.
  map_.insert(featuresInWorld(features, x_, P_, o.estimateExtrinsic));
  if (++scansProcessed_ % 10 == 0) map_.dropFarVoxels(x_.p);

  // 7. Outputs: the full deskewed scan in W, IMU-rate poses for poseAt().
  const Eigen::Isometry3d T_W_I = x_.pose();
  result.stamp = x_.stamp;
  result.T_W_I = T_W_I;
  result.velocity = x_.v;
  result.poseCovariance = P_.topLeftCorner<6, 6>();
  writeDeskewedScan(result, T_W_I, pointsEnd, valid.index, scan);
  appendKnotPoses(poses_, knots, T_W_I);
  while (!poses_.empty() && poses_.front().first < x_.stamp - fromSeconds(o.poseWindow)) poses_.pop_front();
  result.processMs = cpuMs() - cpuStart;
  return result;
}

std::optional<Eigen::Isometry3d> Odometry::poseAt(Nanoseconds t) const {
  if (poses_.empty() || t < poses_.front().first || t > poses_.back().first) return std::nullopt;
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t, [](const auto& a, Nanoseconds v) { return a.first < v; });
  if (it->first == t || it == poses_.begin()) return it->second;
  const auto& [t0, T0] = *(it - 1);
  const auto& [t1, T1] = *it;
  const double f = static_cast<double>(t - t0) / static_cast<double>(t1 - t0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(T0.linear()).slerp(f, Eigen::Quaterniond(T1.linear())).toRotationMatrix();
  T.translation() = (1 - f) * T0.translation() + f * T1.translation();
  return T;
}

}  // namespace thermomap::estimator
