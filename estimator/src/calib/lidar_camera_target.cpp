// Target-based LiDAR-camera extrinsics: chessboard corners in the image, the board's plane and
// outline in the cloud, PnP over the corner pairs of all views (see lidar_camera_target.hpp).
#include "estimator/calib/lidar_camera_target.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <iomanip>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "image_mat.hpp"

namespace thermomap::estimator {

namespace {

// Every board in the image: after each detection the board's area is painted over with its
// surroundings' mean grey and the search runs again.
std::vector<std::vector<cv::Point2f>> findBoards(const Image& image, bool thermal, const ChessboardTarget& t) {
  cv::Mat grey = greyForEdges(image, thermal);
  const cv::Size pattern(t.cols - 1, t.rows - 1);
  // FAST_CHECK: the last search of each image fails, and without it a failing search is slow.
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  std::vector<std::vector<cv::Point2f>> boards;
  for (int k = 0; k < t.maxBoardsPerImage; ++k) {
    std::vector<cv::Point2f> corners;
    cv::Mat used;
    // A heated pattern on a cold board is bright on dark: try the inverted image as well.
    for (int attempt = 0; attempt < (thermal ? 2 : 1) && used.empty(); ++attempt) {
      cv::Mat g = attempt ? cv::Mat(255 - grey) : grey;
      if (cv::findChessboardCorners(g, pattern, corners, flags)) used = g;
    }
    if (used.empty()) break;
    cv::cornerSubPix(used, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.01));
    boards.push_back(corners);
    std::vector<cv::Point2f> hull;
    cv::convexHull(corners, hull);
    cv::Point2f c(0, 0);
    for (const auto& p : hull) c += p;
    c *= 1.0f / float(hull.size());
    std::vector<cv::Point> grown;
    for (const auto& p : hull) grown.emplace_back(c + (p - c) * 2.2f);
    cv::fillConvexPoly(grey, grown, cv::Scalar(cv::mean(grey)[0]));
  }
  return boards;
}

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double offset = 0;
  std::vector<Eigen::Vector3d> inliers;
};

// The largest plane by RANSAC, refined by least squares on its inliers.
PlaneFit ransacPlane(const std::vector<Eigen::Vector3d>& pts, double threshold) {
  PlaneFit best;
  if (pts.size() < 10) return best;
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  int bestCount = 0;
  for (int it = 0; it < 300; ++it) {
    const Eigen::Vector3d &a = pts[pick(rng)], &b = pts[pick(rng)], &c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    const double d = -n.dot(a);
    int count = 0;
    for (const auto& p : pts) count += std::abs(n.dot(p) + d) < threshold;
    if (count > bestCount) {
      bestCount = count;
      best.normal = n;
      best.offset = d;
    }
  }
  for (int refine = 0; refine < 2; ++refine) {
    best.inliers.clear();
    for (const auto& p : pts)
      if (std::abs(best.normal.dot(p) + best.offset) < threshold) best.inliers.push_back(p);
    if (best.inliers.size() < 10) return best;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : best.inliers) mean += p;
    mean /= double(best.inliers.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : best.inliers) cov += (p - mean) * (p - mean).transpose();
    best.normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0).normalized();
    best.offset = -best.normal.dot(mean);
  }
  return best;
}

// The board pose in the LiDAR frame from the points near the detected pattern; false (with why)
// when no plane of the board's size is found.
bool boardPose(const LidarCameraView& view, const CameraModel& camera, const Eigen::Isometry3d& T_init,
               const std::vector<cv::Point2f>& corners, const ChessboardTarget& t, Eigen::Isometry3d& T_L_B,
               TargetViewResult& out) {
  // The region: the pattern's hull grown to cover the board (its outline is about twice the
  // inner-corner span) plus the initial extrinsic's error.
  std::vector<cv::Point2f> hull;
  cv::convexHull(corners, hull);
  cv::Point2f centre(0, 0);
  for (const auto& p : hull) centre += p;
  centre *= 1.0f / float(hull.size());
  std::vector<cv::Point2f> region;
  for (const auto& p : hull) {
    const cv::Point2f d = p - centre;
    const float len = std::max(1.0f, std::hypot(d.x, d.y));
    region.push_back(centre + d * 2.6f + d * (150.0f / len));
  }
  std::vector<Eigen::Vector3d> pts;
  const double r2max = camera.maxNormalizedRadius2();
  for (const auto& pf : view.cloud) {
    if (!pf.allFinite()) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    const Eigen::Vector3d pc = T_init * p;
    if (pc.z() < 0.3 || (pc.x() * pc.x() + pc.y() * pc.y()) / (pc.z() * pc.z()) > r2max) continue;
    const Eigen::Vector2d uv = camera.project(pc);
    if (cv::pointPolygonTest(region, cv::Point2f(float(uv.x()), float(uv.y())), false) >= 0) pts.push_back(p);
  }
  // Planes from the largest down; each plane's inliers split into connected patches (5 cm grid in
  // the plane); the first patch of the board's size is the board (a wall behind it is larger).
  const double wantLong = std::max(t.width, t.height), wantShort = std::min(t.width, t.height);
  std::ostringstream sizes;
  sizes << std::setprecision(2);
  for (int attempt = 0; attempt < 4; ++attempt) {
    const PlaneFit plane = ransacPlane(pts, t.planeThreshold);
    if (plane.inliers.size() < 50) break;
    Eigen::Vector3d n = plane.normal, mean = Eigen::Vector3d::Zero();
    for (const auto& p : plane.inliers) mean += p;
    mean /= double(plane.inliers.size());
    if (n.dot(mean) > 0) n = -n;  // towards the LiDAR
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    std::vector<cv::Point2f> flat;
    float minx = 1e9f, miny = 1e9f, maxx = -1e9f, maxy = -1e9f;
    for (const auto& p : plane.inliers) {
      const Eigen::Vector3d d = p - mean;
      flat.emplace_back(float(d.dot(u)), float(d.dot(v)));
      minx = std::min(minx, flat.back().x), maxx = std::max(maxx, flat.back().x);
      miny = std::min(miny, flat.back().y), maxy = std::max(maxy, flat.back().y);
    }
    const float g = 0.05f;
    const int gw = int((maxx - minx) / g) + 1, gh = int((maxy - miny) / g) + 1;
    if (double(gw) * gh > 4e6) break;
    cv::Mat occ = cv::Mat::zeros(gh, gw, CV_8U);
    for (const auto& q : flat) occ.at<std::uint8_t>(int((q.y - miny) / g), int((q.x - minx) / g)) = 255;
    cv::Mat labels;
    const int nl = cv::connectedComponents(occ, labels, 8, CV_32S);
    for (int l = 1; l < nl; ++l) {
      std::vector<cv::Point2f> patch;
      for (const auto& q : flat)
        if (labels.at<int>(int((q.y - miny) / g), int((q.x - minx) / g)) == l) patch.push_back(q);
      if (patch.size() < 50) continue;
      const cv::RotatedRect rect = cv::minAreaRect(patch);
      cv::Point2f rc[4];
      rect.points(rc);
      // The long side is the board's long side.
      Eigen::Vector2d e1(rc[1].x - rc[0].x, rc[1].y - rc[0].y), e2(rc[2].x - rc[1].x, rc[2].y - rc[1].y);
      if (e2.norm() > e1.norm()) std::swap(e1, e2);
      if (std::abs(e1.norm() - wantLong) > t.sizeTolerance || std::abs(e2.norm() - wantShort) > t.sizeTolerance) {
        if (sizes.tellp() < 200) sizes << " " << e1.norm() << " x " << e2.norm();
        continue;
      }
      if (int(patch.size()) < t.minBoardPoints || int(patch.size()) <= out.planePoints) continue;  // keep the densest
      const Eigen::Vector2d xin = (t.width >= t.height ? e1 : e2).normalized();
      const Eigen::Vector3d x = (xin.x() * u + xin.y() * v).normalized();
      const Eigen::Vector3d c = mean + double(rect.center.x) * u + double(rect.center.y) * v;
      out.planePoints = int(patch.size());
      T_L_B = Eigen::Isometry3d::Identity();
      T_L_B.linear().col(0) = x;
      T_L_B.linear().col(1) = n.cross(x);
      T_L_B.linear().col(2) = n;
      T_L_B.translation() = c;
      out.boardCentre_L = c;
      out.boardNormal_L = n;
    }
    std::vector<Eigen::Vector3d> rest;
    for (const auto& p : pts)
      if (std::abs(plane.normal.dot(p) + plane.offset) >= t.planeThreshold) rest.push_back(p);
    pts = std::move(rest);
  }
  if (out.planePoints > 0) return true;
  out.why = "no plane patch of the board's size near the pattern (patches, m:" + sizes.str() + ")";
  return false;
}

double meanReprojection(const std::vector<Eigen::Vector3d>& p_L, const std::vector<cv::Point2f>& uv,
                        const CameraModel& camera, const Eigen::Isometry3d& T) {
  double sum = 0;
  for (std::size_t i = 0; i < p_L.size(); ++i) {
    const Eigen::Vector3d pc = T * p_L[i];
    if (pc.z() < 0.1) return 1e9;
    const Eigen::Vector2d q = camera.project(pc);
    sum += std::hypot(q.x() - double(uv[i].x), q.y() - double(uv[i].y));
  }
  return sum / double(p_L.size());
}

// The LiDAR-derived board corners paired with the image corners, view after view.
struct CornerPairs {
  std::vector<Eigen::Vector3d> P;  // in the LiDAR frame
  std::vector<cv::Point2f> uv;
};

// The board's model corners in the LiDAR frame, in the order of the image corners. The pattern
// is symmetric: of its four flips, the order that agrees best with the initial extrinsic.
std::vector<Eigen::Vector3d> orderedBoardCorners(const std::vector<Eigen::Vector3d>& model, const Eigen::Isometry3d& T_L_B,
                                                 const std::vector<cv::Point2f>& corners, const CameraModel& camera,
                                                 const Eigen::Isometry3d& T_init, const ChessboardTarget& t) {
  const int nc = t.cols - 1, nr = t.rows - 1;
  std::vector<Eigen::Vector3d> best;
  double bestErr = 1e18;
  for (int flip = 0; flip < 4; ++flip) {
    std::vector<Eigen::Vector3d> p(model.size());
    for (int j = 0; j < nr; ++j)
      for (int i = 0; i < nc; ++i) {
        const int si = (flip & 1) ? nc - 1 - i : i, sj = (flip & 2) ? nr - 1 - j : j;
        p[std::size_t(j * nc + i)] = T_L_B * model[std::size_t(sj * nc + si)];
      }
    const double err = meanReprojection(p, corners, camera, T_init);
    if (err < bestErr) {
      bestErr = err;
      best = p;
    }
  }
  return best;
}

// Every board in the views' images, with its plane in the cloud where one is found (result.views);
// the corner pairs of the boards found in both go to `pairs`, counted in result.usedViews.
void collectBoards(const std::vector<LidarCameraView>& views, const CameraModel& camera, const Eigen::Isometry3d& T_init,
                   const ChessboardTarget& t, bool thermal, const std::vector<Eigen::Vector3d>& model,
                   TargetCalibrationResult& result, CornerPairs& pairs) {
  for (std::size_t k = 0; k < views.size(); ++k) {
    const LidarCameraView& v = views[k];
    if (v.image.width != camera.width || v.image.height != camera.height)
      throw InputError("view " + std::to_string(k + 1) + ": the image size differs from the camera model's");
    const auto boards = findBoards(v.image, thermal, t);
    if (boards.empty()) {
      TargetViewResult vr;
      vr.view = int(k);
      vr.why = "no chessboard in the image";
      result.views.push_back(vr);
    }
    for (const auto& corners : boards) {
      TargetViewResult vr;
      vr.view = int(k);
      vr.imageFound = true;
      Eigen::Isometry3d T_L_B;
      if ((vr.lidarFound = boardPose(v, camera, T_init, corners, t, T_L_B, vr))) {
        const std::vector<Eigen::Vector3d> best = orderedBoardCorners(model, T_L_B, corners, camera, T_init, t);
        pairs.P.insert(pairs.P.end(), best.begin(), best.end());
        pairs.uv.insert(pairs.uv.end(), corners.begin(), corners.end());
        ++result.usedViews;
      }
      result.views.push_back(vr);
    }
  }
}

// Iterative PnP from T_init over the pairs of the kept views (perView pairs each).
Eigen::Isometry3d solvePnPOverKept(const CornerPairs& pairs, const std::vector<char>& keep, std::size_t perView,
                                   const CameraModel& camera, const Eigen::Isometry3d& T_init) {
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::vector<double> D{camera.k1, camera.k2, camera.p1, camera.p2, camera.k3};
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (std::size_t i = 0; i < pairs.P.size(); ++i)
    if (keep[i / perView]) {
      obj.emplace_back(pairs.P[i].x(), pairs.P[i].y(), pairs.P[i].z());
      img.emplace_back(pairs.uv[i].x, pairs.uv[i].y);
    }
  cv::Mat R0(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F), R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R0.at<double>(r, c) = T_init.linear()(r, c);
  cv::Rodrigues(R0, rvec);
  for (int r = 0; r < 3; ++r) tvec.at<double>(r) = T_init.translation()(r);
  cv::solvePnP(obj, img, K, D, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d T = T_init;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R.at<double>(r, c);
    T.translation()(r) = tvec.at<double>(r);
  }
  return T;
}

// The mean reprojection error under T of each view's pairs (kept or not).
std::vector<double> viewErrors(const CornerPairs& pairs, std::size_t views, std::size_t perView, const CameraModel& camera,
                               const Eigen::Isometry3d& T) {
  std::vector<double> err(views, 0);
  for (std::size_t v = 0; v < views; ++v)
    err[v] = meanReprojection({pairs.P.begin() + std::ptrdiff_t(v * perView), pairs.P.begin() + std::ptrdiff_t((v + 1) * perView)},
                              {pairs.uv.begin() + std::ptrdiff_t(v * perView), pairs.uv.begin() + std::ptrdiff_t((v + 1) * perView)},
                              camera, T);
  return err;
}

// Drops the kept views whose error exceeds three times the kept ones' median (and 3 px), while
// more than one view is kept; false when none is dropped.
bool dropDisagreeingViews(std::vector<char>& keep, const std::vector<double>& err) {
  std::vector<double> kept;
  for (std::size_t v = 0; v < keep.size(); ++v)
    if (keep[v]) kept.push_back(err[v]);
  std::nth_element(kept.begin(), kept.begin() + std::ptrdiff_t(kept.size() / 2), kept.end());
  const double limit = std::max(3.0, 3 * kept[kept.size() / 2]);
  bool dropped = false;
  for (std::size_t v = 0; v < keep.size(); ++v)
    if (keep[v] && err[v] > limit && std::count(keep.begin(), keep.end(), 1) > 1) {
      keep[v] = 0;
      dropped = true;
    }
  return dropped;
}

// PnP over all kept views; a view whose corners then disagree by far more than the rest (a
// wrong plane patch, a wrong corner order) is dropped and the rest solved again.
Eigen::Isometry3d robustPnP(const CornerPairs& pairs, std::size_t perView, const CameraModel& camera,
                            const Eigen::Isometry3d& T_init, std::vector<char>& keep) {
  Eigen::Isometry3d T = T_init;
  for (int round = 0; round < 3; ++round) {
    T = solvePnPOverKept(pairs, keep, perView, camera, T_init);
    if (!dropDisagreeingViews(keep, viewErrors(pairs, keep.size(), perView, camera, T))) break;
  }
  return T;
}

// The corner count and RMS reprojection over the kept views, under the solved extrinsic.
void measureReprojection(const CornerPairs& pairs, const std::vector<char>& keep, std::size_t perView,
                         const CameraModel& camera, TargetCalibrationResult& result) {
  const Eigen::Isometry3d& T = result.T_camera_lidar;
  double ss = 0;
  int n = 0;
  for (std::size_t i = 0; i < pairs.P.size(); ++i) {
    if (!keep[i / perView]) continue;
    const Eigen::Vector2d q = camera.project(T * pairs.P[i]);
    ss += std::pow(q.x() - double(pairs.uv[i].x), 2) + std::pow(q.y() - double(pairs.uv[i].y), 2);
    ++n;
  }
  result.corners = n;
  result.rmsPx = std::sqrt(ss / double(std::max(n, 1)));
}

}  // namespace

std::vector<Eigen::Vector3d> chessboardCorners(const ChessboardTarget& t) {
  std::vector<Eigen::Vector3d> out;
  // Row-major like cv::findChessboardCorners: cols-1 corners per row.
  for (int j = 0; j < t.rows - 1; ++j)
    for (int i = 0; i < t.cols - 1; ++i)
      out.emplace_back((i - (t.cols - 2) / 2.0) * t.square, (j - (t.rows - 2) / 2.0) * t.square, 0.0);
  return out;
}

TargetCalibrationResult calibrateLidarCameraTarget(const std::vector<LidarCameraView>& views, const CameraModel& camera,
                                                   const Eigen::Isometry3d& T_init, const ChessboardTarget& t,
                                                   bool thermal) {
  camera.validate();
  if (views.empty()) throw InputError("target calibration: no cloud/image pairs");
  if (t.cols < 3 || t.rows < 3 || t.square <= 0) throw InputError("target calibration: bad chessboard size");
  TargetCalibrationResult result;
  const std::vector<Eigen::Vector3d> model = chessboardCorners(t);
  CornerPairs pairs;
  collectBoards(views, camera, T_init, t, thermal, model, result, pairs);
  if (result.usedViews == 0) throw InputError("target calibration: no board was found in both an image and its cloud");
  const std::size_t perView = model.size();
  std::vector<char> keep(pairs.P.size() / perView, 1);
  result.T_camera_lidar = robustPnP(pairs, perView, camera, T_init, keep);
  result.usedViews = int(std::count(keep.begin(), keep.end(), 1));
  measureReprojection(pairs, keep, perView, camera, result);
  return result;
}

}  // namespace thermomap::estimator
