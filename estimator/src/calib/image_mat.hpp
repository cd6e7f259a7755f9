#pragma once
// Private to estimator/src/calib: core::Image as a cv::Mat header (no copy) and the grey image
// edges are detected on.
#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "core/image.hpp"

namespace thermomap::estimator {

inline cv::Mat asMat(const Image& image) {
  int type = CV_8UC1;
  switch (image.format) {
    case PixelFormat::Gray8: case PixelFormat::BayerRggb8: type = CV_8UC1; break;
    case PixelFormat::Gray16: type = CV_16UC1; break;
    case PixelFormat::Rgb8: case PixelFormat::Bgr8: type = CV_8UC3; break;
    case PixelFormat::Float32: type = CV_32FC1; break;
  }
  if (image.empty()) throw InputError("empty image");
  return cv::Mat(image.height, image.width, type, const_cast<std::uint8_t*>(image.data.data()), image.stride);
}

// 8-bit grey: colour and Bayer converted; 16-bit, float and (thermal) 8-bit display values
// stretched between their 1st and 99th percentiles.
cv::Mat greyForEdges(const Image& image, bool thermal);

}  // namespace thermomap::estimator
