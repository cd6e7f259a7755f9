#include "estimator/calib/thermal_visible.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "pattern.hpp"

namespace thermomap::estimator {

namespace {

cv::Mat cameraMatrix(const CameraModel& c) { return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1); }
cv::Mat distortion(const CameraModel& c) { return (cv::Mat_<double>(1, 5) << c.k1, c.k2, c.p1, c.p2, c.k3); }

cv::Mat load(const std::filesystem::path& path, const CameraModel& camera) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such file");
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(path.string() + ": not an image OpenCV can read");
  if (m.cols != camera.width || m.rows != camera.height)
    throw InputError(path.string() + ": the image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                     ", its camera model is " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  return m;
}

}  // namespace

Eigen::Isometry3d thermalFromVisible(const Eigen::Isometry3d& T_T_L, const Eigen::Isometry3d& T_C_L) {
  return T_T_L * T_C_L.inverse();
}

StereoResult calibrateThermalVisibleStereo(const std::vector<std::filesystem::path>& thermalImages,
                                           const std::vector<std::filesystem::path>& visibleImages,
                                           const CameraModel& thermal, const CameraModel& visible,
                                           const IntrinsicsOptions& target) {
  thermal.validate();
  visible.validate();
  if (thermalImages.size() != visibleImages.size())
    throw InputError("thermal-visible stereo: " + std::to_string(thermalImages.size()) + " thermal and " +
                     std::to_string(visibleImages.size()) + " visible images; they must pair up");
  StereoResult result;
  std::vector<std::vector<cv::Point2f>> ptsT, ptsV;
  for (std::size_t i = 0; i < thermalImages.size(); ++i) {
    std::vector<cv::Point2f> a, b;
    // Heated squares or circles are bright where the visible target is dark: invert the
    // normalised thermal image so both cameras detect the same polarity (and corner order).
    const cv::Mat thermalGrey = 255 - toDetectable(load(thermalImages[i], thermal));
    const bool foundT = detectPattern(thermalGrey, target, a);
    const bool foundV = detectPattern(toDetectable(load(visibleImages[i], visible)), target, b);
    if (foundT && foundV) {
      ptsT.push_back(a);
      ptsV.push_back(b);
      result.used.push_back(thermalImages[i].string());
    } else {
      result.notFound.push_back(thermalImages[i].string() + " / " + visibleImages[i].string());
    }
  }
  if (ptsT.size() < 3)
    throw InputError("thermal-visible stereo: the target was found in both images of " + std::to_string(ptsT.size()) +
                     " of " + std::to_string(thermalImages.size()) + " pairs; at least 3 are needed");
  const std::vector<std::vector<cv::Point3f>> object(ptsT.size(), targetPoints(target));
  cv::Mat KT = cameraMatrix(thermal), DT = distortion(thermal), KV = cameraMatrix(visible), DV = distortion(visible);
  cv::Mat R, t, E, F;
  // Camera 1 = visible, camera 2 = thermal: R, t map visible-camera points into the thermal camera.
  // Both image sizes differ; OpenCV's size argument only seeds intrinsics, which are fixed here.
  result.rms = cv::stereoCalibrate(object, ptsV, ptsT, KV, DV, KT, DT, cv::Size(visible.width, visible.height), R, t, E,
                                   F, cv::CALIB_FIX_INTRINSIC,
                                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) result.T_thermal_visible.linear()(r, c) = R.at<double>(r, c);
    result.T_thermal_visible.translation()(r) = t.at<double>(r);
  }
  return result;
}

}  // namespace thermomap::estimator
