#pragma once
// CPU reference of the image statistics: OpenCV's meanStdDev and minMaxLoc over the finite pixels.
#include <opencv2/core.hpp>

#include "gpu/image_stats.hpp"

namespace thermomap::reference {

gpu::ImageStats imageStats(const cv::Mat& image);  // CV_32FC1

}  // namespace thermomap::reference
