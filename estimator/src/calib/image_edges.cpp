// Image edges: Canny on the grey (visible) or percentile-normalised, equalised temperature
// (thermal) image, with thresholds from the image's own gradient statistics by default; connected
// edge chains shorter than minContourPx removed (texture and noise).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "estimator/calib/lidar_camera.hpp"
#include "image_mat.hpp"

namespace thermomap::estimator {

cv::Mat greyForEdges(const Image& image, bool thermal) {
  const cv::Mat m = asMat(image);
  cv::Mat grey;
  switch (image.format) {
    case PixelFormat::Bgr8: cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY); break;
    case PixelFormat::Rgb8: cv::cvtColor(m, grey, cv::COLOR_RGB2GRAY); break;
    case PixelFormat::BayerRggb8: cv::cvtColor(m, grey, cv::COLOR_BayerBG2GRAY); break;  // OpenCV names RGGB "BG"
    default: grey = m; break;
  }
  if (grey.depth() == CV_8U && !thermal) return grey.clone();
  // Temperatures (or 8-bit thermal display values): stretch the 1st..99th percentile to 0..255 so
  // that a hot spot does not flatten the rest of the scene.
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  std::vector<float> v;
  v.reserve(f.total());
  for (int y = 0; y < f.rows; ++y) {
    const float* r = f.ptr<float>(y);
    for (int x = 0; x < f.cols; ++x)
      if (std::isfinite(r[x])) v.push_back(r[x]);
  }
  if (v.empty()) throw InputError("image has no finite pixel values");
  const auto lo = v.begin() + std::ptrdiff_t(v.size() / 100), hi = v.begin() + std::ptrdiff_t(v.size() * 99 / 100);
  std::nth_element(v.begin(), lo, v.end());
  const float vlo = *lo;
  std::nth_element(v.begin(), hi, v.end());
  const float vhi = std::max(*hi, vlo + 1e-6f);
  cv::Mat out;
  f.convertTo(out, CV_8U, 255.0 / double(vhi - vlo), -255.0 * double(vlo) / double(vhi - vlo));
  // Hot spots and the cold sky take most of the range; equalising spreads the few kelvin between
  // building surfaces so that their outlines pass Canny's thresholds like visible edges.
  cv::equalizeHist(out, out);
  return out;
}

Image extractImageEdges(const Image& image, bool thermal, const ImageEdgeOptions& o) {
  cv::Mat grey = greyForEdges(image, thermal);
  if (o.blurSigma > 0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), o.blurSigma);
  double low = o.cannyLow, high = o.cannyHigh;
  if (o.autoThresholds) {
    // Fixed thresholds find nothing in a hazy photo and every grain in a sharp one: take the
    // strongest strongFraction of the gradient magnitudes as edges, the weaker Canny threshold
    // at 40% of that (the same L2 Sobel magnitude Canny uses).
    cv::Mat gx, gy, mag;
    cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
    cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
    cv::magnitude(gx, gy, mag);
    std::vector<float> v(mag.begin<float>(), mag.end<float>());
    const auto k = v.begin() + std::ptrdiff_t(double(v.size() - 1) * (1 - std::clamp(o.strongFraction, 1e-4, 0.5)));
    std::nth_element(v.begin(), k, v.end());
    // Capped at half the strongest gradient: in a clean image with many edges the percentile
    // falls on the edge crests themselves and would keep none of them.
    const double peak = double(*std::max_element(v.begin(), v.end()));
    high = std::max(std::min(double(*k), 0.5 * peak), 8.0);  // a flat image has no edges, not noise edges
    low = 0.4 * high;
  }
  cv::Mat edges;
  cv::Canny(grey, edges, low, high, 3, true);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(edges, labels, stats, centroids, 8, CV_32S);
  std::vector<char> keep(std::size_t(n), 0);
  for (int i = 1; i < n; ++i) keep[std::size_t(i)] = stats.at<int>(i, cv::CC_STAT_AREA) >= o.minContourPx;
  Image out(image.width, image.height, PixelFormat::Gray8, image.stamp);
  for (int y = 0; y < edges.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* r = out.row<std::uint8_t>(y);
    for (int x = 0; x < edges.cols; ++x) r[x] = keep[std::size_t(l[x])] ? 255 : 0;
  }
  return out;
}

}  // namespace thermomap::estimator
