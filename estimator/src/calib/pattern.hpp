#pragma once
// Private to estimator/src/calib: calibration-target detection shared by the intrinsics and the
// thermal-visible stereo calibration.
#include <opencv2/core.hpp>
#include <vector>

#include "estimator/calib/intrinsics.hpp"

namespace thermomap::estimator {

// 8-bit grey for detection (colour converted, 16-bit thermal normalised to 0..255).
cv::Mat toDetectable(const cv::Mat& image);
// Sub-pixel corners (chessboard) or centres (circle grids, also tried with inverted contrast).
bool detectPattern(const cv::Mat& grey, const IntrinsicsOptions& o, std::vector<cv::Point2f>& points);
// The target's points on its plane z = 0, in the order detection returns them.
std::vector<cv::Point3f> targetPoints(const IntrinsicsOptions& o);

}  // namespace thermomap::estimator
