#include "reference/image_stats.hpp"

namespace thermomap::reference {

gpu::ImageStats imageStats(const cv::Mat& image) {
  CV_Assert(image.type() == CV_32FC1);
  // Finite: |x| <= FLT_MAX is false for NaN and for +-Inf.
  cv::Mat mask = cv::abs(image) <= std::numeric_limits<float>::max();
  gpu::ImageStats s;
  s.count = static_cast<std::uint64_t>(cv::countNonZero(mask));
  if (s.count == 0) return s;
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev, mask);
  double mn = 0, mx = 0;
  cv::minMaxLoc(image, &mn, &mx, nullptr, nullptr, mask);
  s.mean = mean[0];
  s.stddev = stddev[0];
  s.sum = s.mean * static_cast<double>(s.count);
  s.sumSquares = (s.stddev * s.stddev + s.mean * s.mean) * static_cast<double>(s.count);
  s.min = static_cast<float>(mn);
  s.max = static_cast<float>(mx);
  return s;
}

}  // namespace thermomap::reference
