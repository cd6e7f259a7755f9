#include "estimator/calib/intrinsics.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "pattern.hpp"

namespace thermomap::estimator {

cv::Mat toDetectable(const cv::Mat& image) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  if (image.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  if (grey.depth() != CV_8U) cv::normalize(grey, grey, 0, 255, cv::NORM_MINMAX, CV_8U);  // 16-bit thermal
  return grey;
}

bool detectPattern(const cv::Mat& grey, const IntrinsicsOptions& o, std::vector<cv::Point2f>& points) {
  const cv::Size size(o.cols, o.rows);
  if (o.pattern == CalibrationPattern::Chessboard) {
    if (!cv::findChessboardCorners(grey, size, points, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
      return false;
    cv::cornerSubPix(grey, points, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    return true;
  }
  const int flags = o.pattern == CalibrationPattern::Circles ? cv::CALIB_CB_SYMMETRIC_GRID : cv::CALIB_CB_ASYMMETRIC_GRID;
  if (cv::findCirclesGrid(grey, size, points, flags)) return true;
  cv::Mat inverted = 255 - grey;  // heated circles are bright on a darker board
  return cv::findCirclesGrid(inverted, size, points, flags);
}

std::vector<cv::Point3f> targetPoints(const IntrinsicsOptions& o) {
  std::vector<cv::Point3f> out;
  for (int r = 0; r < o.rows; ++r)
    for (int c = 0; c < o.cols; ++c) {
      const double x = o.pattern == CalibrationPattern::AsymmetricCircles ? (2 * c + r % 2) * o.square : c * o.square;
      out.emplace_back(float(x), float(r * o.square), 0.0f);
    }
  return out;
}

CalibrationPattern parseCalibrationPattern(const std::string& name) {
  if (name == "chessboard") return CalibrationPattern::Chessboard;
  if (name == "circles") return CalibrationPattern::Circles;
  if (name == "acircles") return CalibrationPattern::AsymmetricCircles;
  throw InputError("unknown calibration pattern '" + name + "' (chessboard, circles, acircles)");
}

IntrinsicsResult calibrateIntrinsics(const std::vector<std::filesystem::path>& images, const IntrinsicsOptions& o) {
  if (o.cols < 2 || o.rows < 2) throw InputError("calibration pattern: --cols and --rows must be at least 2");
  if (!(o.square > 0)) throw InputError("calibration pattern: --square must be a positive length in metres");
  IntrinsicsResult result;
  std::vector<std::vector<cv::Point2f>> imagePoints;
  cv::Size size;
  for (const auto& path : images) {
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) throw InputError(path.string() + ": not an image OpenCV can read");
    if (size.area() == 0) size = image.size();
    if (image.size() != size)
      throw InputError(path.string() + ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                       ", the other images are " + std::to_string(size.width) + "x" + std::to_string(size.height));
    std::vector<cv::Point2f> points;
    if (detectPattern(toDetectable(image), o, points)) {
      imagePoints.push_back(points);
      result.used.push_back(path.string());
    } else {
      result.notFound.push_back(path.string());
    }
  }
  if (imagePoints.size() < 3)
    throw InputError("calibration: the pattern was found in " + std::to_string(imagePoints.size()) + " of " +
                     std::to_string(images.size()) + " images; at least 3 views are needed");

  const std::vector<std::vector<cv::Point3f>> objectPoints(imagePoints.size(), targetPoints(o));
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D = cv::Mat::zeros(5, 1, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  result.rms = cv::calibrateCamera(objectPoints, imagePoints, size, K, D, rvecs, tvecs,
                                   o.fixAspect ? cv::CALIB_FIX_ASPECT_RATIO : 0);
  for (std::size_t v = 0; v < imagePoints.size(); ++v) {
    std::vector<cv::Point2f> projected;
    cv::projectPoints(objectPoints[v], rvecs[v], tvecs[v], K, D, projected);
    result.perViewError.push_back(cv::norm(imagePoints[v], projected, cv::NORM_L2) /
                                  std::sqrt(double(projected.size())));
  }
  CameraModel& c = result.camera;
  c.width = size.width;
  c.height = size.height;
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  c.k1 = D.at<double>(0);
  c.k2 = D.at<double>(1);
  c.p1 = D.at<double>(2);
  c.p2 = D.at<double>(3);
  c.k3 = D.at<double>(4);
  return result;
}

}  // namespace thermomap::estimator
