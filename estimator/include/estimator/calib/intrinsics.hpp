#pragma once
// Camera intrinsics by Zhang's method (cv::calibrateCamera) from views of a planar target:
// a chessboard, a symmetric circle grid or an asymmetric circle grid (heated circle grids are the
// usual thermal target). 16-bit (thermal) images are normalised to 8 bits, and circle grids are
// also tried with inverted contrast (hot circles are bright).
#include <filesystem>
#include <string>
#include <vector>

#include "core/camera_model.hpp"

namespace thermomap::estimator {

enum class CalibrationPattern { Chessboard, Circles, AsymmetricCircles };
// "chessboard", "circles", "acircles"; throws InputError otherwise.
CalibrationPattern parseCalibrationPattern(const std::string& name);

struct IntrinsicsOptions {
  CalibrationPattern pattern = CalibrationPattern::Chessboard;
  int cols = 9, rows = 6;     // inner corners (chessboard) or circles per row / column
  double square = 0.025;      // metres between neighbouring corners or circle centres
  bool fixAspect = false;     // CALIB_FIX_ASPECT_RATIO (fx = fy)
};

struct IntrinsicsResult {
  CameraModel camera;                 // pinhole with k1 k2 p1 p2 k3
  double rms = 0;                     // px, over all points of all used views
  std::vector<std::string> used;      // image files in which the pattern was found
  std::vector<double> perViewError;   // RMS px per used view
  std::vector<std::string> notFound;  // image files in which it was not
};

// Every image file in `images` (sorted by name). Throws InputError when a file cannot be read,
// sizes differ, or fewer than 3 views show the pattern.
IntrinsicsResult calibrateIntrinsics(const std::vector<std::filesystem::path>& images, const IntrinsicsOptions& options);

}  // namespace thermomap::estimator
