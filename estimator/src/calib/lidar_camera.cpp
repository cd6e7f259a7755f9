// Targetless LiDAR-camera extrinsics: association of projected LiDAR edge points with local
// image edge lines (k nearest sub-pixel edge points, nanoflann), weighted point-to-line residuals
// solved by Ceres Levenberg-Marquardt on SE(3) (Eigen quaternion manifold + translation),
// coarse-to-fine association radii with re-association, from two start hypotheses (the initial
// guess and a coarse rotation grid's best, each through a compass search), observability from
// the information matrix.
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iomanip>
#include <memory>
#include <nanoflann.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.hpp"
#include "estimator/calib/lidar_camera.hpp"
#include "image_mat.hpp"

namespace thermomap::estimator {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

struct PixelCloud {
  std::vector<Eigen::Vector2d> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][int(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PixelCloud>, PixelCloud, 2>;

struct PreparedView {
  std::vector<EdgePoint> edges;
  PixelCloud pixels;
  std::unique_ptr<KdTree> tree;
  cv::Mat distance;  // px to the nearest image edge (rotation search)
};

struct Match {
  int view = 0;
  Eigen::Vector3d p;        // LiDAR frame
  Eigen::Vector2d q, n;     // point on the image line, its unit normal
  double weight = 1;        // 1 / sigma (px)
};

template <class T>
bool projectT(const CameraModel& c, const Eigen::Matrix<T, 3, 1>& pc, T* uv) {
  const T x = pc[0] / pc[2], y = pc[1] / pc[2];
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (T(c.k1) + r2 * (T(c.k2) + r2 * T(c.k3)));
  const T xd = x * radial + T(2 * c.p1) * x * y + T(c.p2) * (r2 + T(2) * x * x);
  const T yd = y * radial + T(c.p1) * (r2 + T(2) * y * y) + T(2 * c.p2) * x * y;
  uv[0] = T(c.fx) * xd + T(c.cx);
  uv[1] = T(c.fy) * yd + T(c.cy);
  return true;
}

// Visible pixel of a camera-frame point, or false (behind, outside the valid distortion radius or the image).
bool projectVisible(const CameraModel& c, const Eigen::Vector3d& pc, double r2max, Eigen::Vector2d& uv) {
  if (pc.z() < 0.3) return false;
  const double x = pc.x() / pc.z(), y = pc.y() / pc.z();
  if (x * x + y * y > r2max) return false;
  projectT(c, pc, uv.data());
  return uv.x() >= 0 && uv.y() >= 0 && uv.x() <= c.width - 1 && uv.y() <= c.height - 1;
}

struct EdgeCost {
  EdgeCost(const Match& m, const CameraModel& c) : m_(m), c_(c) {}
  template <class T>
  bool operator()(const T* qv, const T* tv, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(qv);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(tv);
    const Eigen::Matrix<T, 3, 1> pc = q * m_.p.cast<T>() + t;
    T uv[2];
    projectT(c_, pc, uv);
    r[0] = T(m_.weight) * (T(m_.n.x()) * (uv[0] - T(m_.q.x())) + T(m_.n.y()) * (uv[1] - T(m_.q.y())));
    return true;
  }
  Match m_;
  CameraModel c_;
};

// Projection Jacobian d(uv)/d(p_C), by central differences (distortion included).
Eigen::Matrix<double, 2, 3> projectionJacobian(const CameraModel& c, const Eigen::Vector3d& pc) {
  Eigen::Matrix<double, 2, 3> J;
  const double h = 1e-6 * std::max(1.0, pc.norm());
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d a = pc, b = pc;
    a[k] += h;
    b[k] -= h;
    Eigen::Vector2d ua, ub;
    projectT(c, a, ua.data());
    projectT(c, b, ub.data());
    J.col(k) = (ua - ub) / (2 * h);
  }
  return J;
}

// Noise model: p = (d + xi_d) * r * exp([B xi_r]x), range noise along the ray and bearing noise
// in its tangent plane, i.e. covariance sd^2 r r^T + d^2 sr^2 (I - r r^T), rotated into the camera
// and propagated through the projection onto the image line's normal.
double pixelSigma(const CameraModel& c, const Eigen::Isometry3d& T, const Eigen::Vector3d& p_L, const Eigen::Vector2d& n,
                  const LidarCameraOptions& o) {
  const double d = p_L.norm();
  const Eigen::Vector3d r = p_L / d;
  const double sr = o.bearingNoiseDeg * M_PI / 180;
  const Eigen::Matrix3d cov = o.rangeNoise * o.rangeNoise * r * r.transpose() +
                              d * d * sr * sr * (Eigen::Matrix3d::Identity() - r * r.transpose());
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Matrix<double, 1, 3> Jn = n.transpose() * projectionJacobian(c, T * p_L);
  const double var = (Jn * R * cov * R.transpose() * Jn.transpose())(0, 0) + o.pixelNoise * o.pixelNoise;
  return std::sqrt(var);
}

std::vector<Match> associate(const std::vector<PreparedView>& views, const CameraModel& c, const Eigen::Isometry3d& T,
                             double radius, const LidarCameraOptions& o) {
  std::vector<Match> matches;
  const double r2max = c.maxNormalizedRadius2();
  const double cosLine = std::cos(o.maxLineAngleDeg * M_PI / 180);
  const std::size_t k = std::size_t(std::max(3, o.neighbours));
  std::vector<unsigned> idx(k);
  std::vector<double> dist2(k);
  for (std::size_t v = 0; v < views.size(); ++v) {
    const PreparedView& pv = views[v];
    if (pv.pixels.pts.size() < k) continue;
    for (const EdgePoint& e : pv.edges) {
      const Eigen::Vector3d pc = T * e.point;
      Eigen::Vector2d uv, uv2;
      if (!projectVisible(c, pc, r2max, uv)) continue;
      Eigen::Vector2d ldir = Eigen::Vector2d::Zero();
      const bool directed = e.direction.squaredNorm() > 0;
      if (directed) {
        const Eigen::Vector3d pc2 = pc + T.linear() * e.direction * (0.02 * pc.z());
        if (pc2.z() < 0.3) continue;
        projectT(c, pc2, uv2.data());
        ldir = uv2 - uv;
        if (ldir.norm() < 1e-9) continue;  // edge along the ray: no direction in the image
        ldir.normalize();
      }
      const std::size_t found = pv.tree->knnSearch(uv.data(), k, idx.data(), dist2.data());
      // The nearest edge pixel within the radius; the k form a local line (on a 1-px chain the
      // k-th lies about k/2 px further).
      const double reach = radius + 0.5 * double(k);
      if (found < k || dist2[0] > radius * radius || dist2[k - 1] > reach * reach) continue;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < k; ++i) mean += pv.pixels.pts[idx[i]];
      mean /= double(k);
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      for (std::size_t i = 0; i < k; ++i) {
        const Eigen::Vector2d dlt = pv.pixels.pts[idx[i]] - mean;
        cov += dlt * dlt.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
      if (es.eigenvalues()(0) > 0.1 * es.eigenvalues()(1)) continue;  // no clear line through the pixels
      const Eigen::Vector2d dir = es.eigenvectors().col(1);
      if (directed && std::abs(dir.dot(ldir)) < cosLine) continue;
      if (std::abs(es.eigenvectors().col(0).dot(uv - mean)) > radius) continue;
      Match m;
      m.view = int(v);
      m.p = e.point;
      m.q = mean;
      m.n = es.eigenvectors().col(0);
      m.weight = 1.0 / pixelSigma(c, T, e.point, m.n, o);
      matches.push_back(m);
    }
  }
  return matches;
}

Eigen::Isometry3d solve(const std::vector<Match>& matches, const CameraModel& c, const Eigen::Isometry3d& T0,
                        bool fixTranslation) {
  Eigen::Quaterniond q(T0.linear());
  Eigen::Vector3d t = T0.translation();
  ceres::Problem problem;
  for (const Match& m : matches)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<EdgeCost, 1, 4, 3>(new EdgeCost(m, c)),
                             new ceres::HuberLoss(2.0), q.coeffs().data(), t.data());
  problem.SetManifold(q.coeffs().data(), new ceres::EigenQuaternionManifold);
  if (fixTranslation) problem.SetParameterBlockConstant(t.data());
  ceres::Solver::Options opt;
  opt.minimizer_type = ceres::TRUST_REGION;
  opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = 30;
  opt.num_threads = 2;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

// Mean edge score of the LiDAR edges under T: a Gaussian of the distance to the nearest image
// edge (from the distance transform), smooth at the scale sigma (px).
double edgeScore(const std::vector<PreparedView>& views, const CameraModel& c, const Eigen::Isometry3d& T, double sigma) {
  const double r2max = c.maxNormalizedRadius2();
  double score = 0;
  for (const auto& v : views) {
    const std::size_t stride = std::max<std::size_t>(1, v.edges.size() / 4000);
    for (std::size_t i = 0; i < v.edges.size(); i += stride) {
      Eigen::Vector2d uv;
      if (!projectVisible(c, T * v.edges[i].point, r2max, uv)) continue;
      const double d = double(v.distance.at<float>(int(std::lround(uv.y())), int(std::lround(uv.x()))));
      score += std::exp(-d * d / (2 * sigma * sigma));
    }
  }
  return score;
}

Eigen::Isometry3d leftPerturb(const Eigen::Vector3d& w, const Eigen::Vector3d& t, const Eigen::Isometry3d& T) {
  Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
  if (w.norm() > 0) P.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  P.translation() = t;
  return P * T;
}

// Coarse rotation grid (poor initial guesses), scored at the grid's own scale in pixels.
Eigen::Isometry3d rotationSearch(const std::vector<PreparedView>& views, const CameraModel& c, Eigen::Isometry3d T,
                                 const LidarCameraOptions& o) {
  const double f = std::max(c.fx, c.fy);
  double range = o.searchRangeDeg, step = std::max(o.searchStepDeg, 0.1) * 2;
  for (int level = 0; level < 3; ++level, range = step, step /= 2) {
    const int n = int(std::round(range / step));
    const double sigma = std::max(2.0, 0.5 * step * M_PI / 180 * f);
    Eigen::Isometry3d best = T;
    double bestScore = edgeScore(views, c, T, sigma);
    const Eigen::Isometry3d base = T;
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        for (int k = -n; k <= n; ++k) {
          const Eigen::Isometry3d cand = leftPerturb(Eigen::Vector3d(i, j, k) * step * M_PI / 180, Eigen::Vector3d::Zero(), base);
          const double s = edgeScore(views, c, cand, sigma);
          if (s > bestScore) {
            bestScore = s;
            best = cand;
          }
        }
    T = best;
  }
  return T;
}

// Compass (pattern) search over all six pose parameters on the smoothed edge score: steps along
// each axis, both signs; the best improvement is taken, the steps halve when none improves. The
// score's smoothing follows the rotation step in pixels, so early steps see far edges and late
// ones align finely: it reaches the basin LM needs from several degrees and centimetres away.
Eigen::Isometry3d compassSearch(const std::vector<PreparedView>& views, const CameraModel& c, Eigen::Isometry3d T,
                                const LidarCameraOptions& o) {
  const double f = std::max(c.fx, c.fy);
  double rot = o.searchStartRotationDeg * M_PI / 180, tr = o.searchStartTranslation;
  while (rot > o.searchEndRotationDeg * M_PI / 180) {
    const double sigma = std::max(1.5, 0.7 * rot * f);
    double best = edgeScore(views, c, T, sigma);
    for (int it = 0; it < 30; ++it) {
      Eigen::Isometry3d bestT = T;
      double bestS = best;
      for (int axis = 0; axis < 6; ++axis)
        for (int sign : {-1, 1}) {
          Eigen::Vector3d w = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
          if (axis < 3) w[axis] = sign * rot;
          else if (o.searchTranslation) t[axis - 3] = sign * tr;
          else continue;
          const Eigen::Isometry3d cand = leftPerturb(w, t, T);
          const double sc = edgeScore(views, c, cand, sigma);
          if (sc > bestS * (1 + 1e-9)) {
            bestS = sc;
            bestT = cand;
          }
        }
      if (bestS <= best) break;
      best = bestS;
      T = bestT;
    }
    rot /= 2;
    tr /= 2;
  }
  return T;
}

std::string vec3(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

// Information in the camera frame for a left perturbation [dtheta, dt]: p_C' = exp(dtheta) p_C + dt.
void finish(const std::vector<Match>& matches, const CameraModel& c, const Eigen::Isometry3d& T,
            const LidarCameraOptions& o, LidarCameraResult& r) {
  Mat6 H = Mat6::Zero();
  double chi2 = 0, absSum = 0;
  for (const Match& m : matches) {
    const Eigen::Vector3d pc = T * m.p;
    Eigen::Vector2d uv;
    projectT(c, pc, uv.data());
    const double e = m.n.dot(uv - m.q);
    absSum += std::abs(e);
    chi2 += (m.weight * e) * (m.weight * e);
    Eigen::Matrix<double, 3, 6> dp;
    dp.leftCols<3>() << 0, pc.z(), -pc.y(), -pc.z(), 0, pc.x(), pc.y(), -pc.x(), 0;  // -[pc]x
    dp.rightCols<3>().setIdentity();
    const Eigen::Matrix<double, 1, 6> J = m.weight * m.n.transpose() * projectionJacobian(c, pc) * dp;
    H += J.transpose() * J;
  }
  r.matches = int(matches.size());
  r.meanResidualPx = matches.empty() ? 0 : absSum / double(matches.size());
  const double s2 = matches.size() > 6 ? std::max(chi2 / double(matches.size() - 6), 1e-12) : 1.0;
  Vec6 scale;
  scale << Eigen::Vector3d::Constant(o.maxStdRotationDeg * M_PI / 180), Eigen::Vector3d::Constant(o.maxStdTranslation);
  const Mat6 Hn = scale.asDiagonal() * H * scale.asDiagonal() / s2;  // info in units of the allowed std
  Eigen::SelfAdjointEigenSolver<Mat6> es(Hn);
  r.informationEigenvalues = es.eigenvalues();
  r.covariance = Mat6::Zero();
  if (es.eigenvalues()(0) > 1e-12)
    r.covariance = scale.asDiagonal() * es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() *
                   es.eigenvectors().transpose() * scale.asDiagonal();
  r.weakDirections.clear();
  for (int i = 0; i < 6; ++i) {
    if (es.eigenvalues()(i) >= 1) continue;
    const Vec6 v = es.eigenvectors().col(i);
    const Eigen::Vector3d rot = v.head<3>(), tr = v.tail<3>();
    std::string what = rot.norm() >= tr.norm() ? "rotation about " + vec3(rot.normalized())
                                               : "translation along " + vec3(tr.normalized());
    std::ostringstream s;
    s << what << " (camera frame), std " << std::setprecision(3) << 1 / std::sqrt(std::max(es.eigenvalues()(i), 1e-12))
      << "x the allowed";
    r.weakDirections.push_back(s.str());
  }
  r.observable = r.matches >= o.minMatches && r.weakDirections.empty();
  if (r.matches < o.minMatches && r.weakDirections.empty())
    r.weakDirections.push_back("only " + std::to_string(r.matches) + " edge matches (at least " +
                               std::to_string(o.minMatches) + " needed)");
}

}  // namespace

LidarCameraResult calibrateLidarCamera(const std::vector<LidarCameraView>& views, const CameraModel& camera,
                                       const Eigen::Isometry3d& T_init, const LidarCameraOptions& o) {
  camera.validate();
  if (views.empty()) throw InputError("lidar-camera calibration: no cloud/image pairs");
  if (o.thresholdsPx.empty()) throw InputError("lidar-camera calibration: no association thresholds");
  LidarCameraResult result;
  std::vector<PreparedView> prepared(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    const LidarCameraView& v = views[i];
    const std::string name = "view " + std::to_string(i + 1);
    if (v.cloud.empty()) throw InputError(name + ": the cloud is empty");
    if (v.image.width != camera.width || v.image.height != camera.height)
      throw InputError(name + ": the image is " + std::to_string(v.image.width) + "x" + std::to_string(v.image.height) +
                       ", the camera model is " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
    PreparedView& p = prepared[i];
    if (!v.intensity.empty() && v.intensity.size() != v.cloud.size())
      throw InputError(name + ": " + std::to_string(v.intensity.size()) + " intensities for " +
                       std::to_string(v.cloud.size()) + " points");
    p.edges = extractLidarEdges(v.cloud, v.intensity, o.lidar);
    Image mask;
    p.pixels.pts = extractImageEdgePoints(v.image, o.thermal, o.image, &mask);
    p.tree = std::make_unique<KdTree>(2, p.pixels, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    p.tree->buildIndex();
    cv::Mat inverted = 255 - asMat(mask);
    cv::distanceTransform(inverted, p.distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    result.lidarEdgePoints += int(p.edges.size());
    result.imageEdgePixels += int(p.pixels.pts.size());
  }
  // Hypotheses: the initial guess, and (with rotationSearch) the best of a coarse rotation grid
  // around it. Repeated structure (a facade's windows) gives the grid false optima several
  // degrees off and the compass search alone can stall in one, so both are refined and the one
  // that explains the most LiDAR edges at the finest radius wins.
  std::vector<Eigen::Isometry3d> hypotheses{T_init};
  if (o.rotationSearch) hypotheses.push_back(rotationSearch(prepared, camera, T_init, o));
  if (o.coarseSearch)
    for (Eigen::Isometry3d& h : hypotheses) h = compassSearch(prepared, camera, h, o);
  // Coarse-to-fine LM from a start; far edges leave long shallow valleys along the translation,
  // so a few starts offset in translation are refined too and the one that explains the most
  // LiDAR edges at the finest radius wins.
  auto refine = [&](Eigen::Isometry3d T) {
    for (double radius : o.thresholdsPx) {
      for (int rep = 0; rep < 3; ++rep) {
        const std::vector<Match> m = associate(prepared, camera, T, radius, o);
        if (int(m.size()) < 6) break;
        const Eigen::Isometry3d next = solve(m, camera, T, radius > o.fixTranslationAbovePx);
        const Eigen::Isometry3d d = next * T.inverse();
        T = next;
        if (Eigen::AngleAxisd(d.linear()).angle() < 1e-5 && d.translation().norm() < 1e-5) break;
      }
    }
    return T;
  };
  std::vector<Eigen::Isometry3d> starts;
  for (const Eigen::Isometry3d& T0 : hypotheses) {
    starts.push_back(T0);
    if (o.multiStartTranslation > 0)
      for (int axis = 0; axis < 3; ++axis)
        for (int sign : {-1, 1}) {
          Eigen::Vector3d t = Eigen::Vector3d::Zero();
          t[axis] = sign * o.multiStartTranslation;
          starts.push_back(leftPerturb(Eigen::Vector3d::Zero(), t, T0));
        }
  }
  Eigen::Isometry3d T = T_init;
  std::vector<Match> matches;
  std::vector<std::pair<Eigen::Isometry3d, std::size_t>> solutions;  // every start's, with its matches
  for (const Eigen::Isometry3d& start : starts) {
    const Eigen::Isometry3d cand = refine(start);
    std::vector<Match> m = associate(prepared, camera, cand, o.thresholdsPx.back(), o);
    solutions.emplace_back(cand, m.size());
    if (m.size() > matches.size() || solutions.size() == 1) {
      T = cand;
      matches = std::move(m);
    }
  }
  result.T_camera_lidar = T;
  finish(matches, camera, T, o, result);
  // The information matrix only sees the basin the winner lies in. A second solution far outside
  // it that explains nearly as many edges means the scene does not decide between them (a sparse
  // scene fits either well, with small residuals and an overconfident covariance).
  for (const auto& [other, count] : solutions) {
    const double rotDeg = Eigen::AngleAxisd(other.linear() * T.linear().transpose()).angle() * 180 / M_PI;
    const double shift = (other.inverse().translation() - T.inverse().translation()).norm();
    if (double(count) < o.ambiguousMatchRatio * double(matches.size()) ||
        (rotDeg <= 3 * o.maxStdRotationDeg && shift <= 3 * o.maxStdTranslation))
      continue;
    std::ostringstream w;
    w << std::fixed << std::setprecision(2) << "ambiguous: another start converged " << rotDeg << " deg and " << shift
      << " m away with " << count << " edge matches (this solution: " << matches.size() << ")";
    result.weakDirections.push_back(w.str());
    result.observable = false;
  }
  return result;
}

Image renderEdgeOverlay(const LidarCameraView& view, const CameraModel& camera, const Eigen::Isometry3d& T,
                        const LidarCameraOptions& o) {
  cv::Mat grey = greyForEdges(view.image, o.thermal);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  const Image mask = extractImageEdges(view.image, o.thermal, o.image);
  const cv::Mat m = asMat(mask);
  bgr.setTo(cv::Scalar(255, 160, 0), m);  // image edges: blue
  const double r2max = camera.maxNormalizedRadius2();
  // Every cloud point faintly (green), so a person sees where the scan covers the photo.
  for (const auto& pf : view.cloud) {
    Eigen::Vector2d uv;
    if (!projectVisible(camera, T * pf.cast<double>(), r2max, uv)) continue;
    cv::Vec3b& px = bgr.at<cv::Vec3b>(int(std::lround(uv.y())), int(std::lround(uv.x())));
    px = cv::Vec3b(px[0] / 2, std::uint8_t(128 + px[1] / 2), px[2] / 2);
  }
  const std::vector<EdgePoint> edges = extractLidarEdges(view.cloud, view.intensity, o.lidar);
  for (const EdgePoint& e : edges) {
    const Eigen::Vector3d pc = T * e.point;
    Eigen::Vector2d uv;
    if (!projectVisible(camera, pc, r2max, uv)) continue;
    const double f = std::clamp((pc.z() - 2.0) / 30.0, 0.0, 1.0);  // near red, far yellow
    cv::circle(bgr, cv::Point(int(std::lround(uv.x())), int(std::lround(uv.y()))), 1,
               cv::Scalar(0, 255 * f, 255), cv::FILLED);
  }
  Image out(bgr.cols, bgr.rows, PixelFormat::Bgr8, view.image.stamp);
  for (int y = 0; y < bgr.rows; ++y) std::memcpy(out.row<std::uint8_t>(y), bgr.ptr(y), out.stride);
  return out;
}

}  // namespace thermomap::estimator
