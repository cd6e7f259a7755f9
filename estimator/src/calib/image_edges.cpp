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

namespace {

// Canny mask, and the blurred float grey for the sub-pixel refinement. For a thermal image that
// is the raw temperature (or count) image, not the equalised one Canny runs on: equalisation is
// nonlinear, and a nonlinear map of an optically blurred step moves its gradient peak towards
// the steeper side of the map by a good part of a pixel.
cv::Mat cannyMask(const Image& image, bool thermal, const ImageEdgeOptions& options, cv::Mat* blurredFloat) {
  ImageEdgeOptions o = options;
  if (thermal) o.blurSigma = options.thermalBlurSigma;
  cv::Mat grey = greyForEdges(image, thermal);
  if (blurredFloat) {
    const cv::Mat raw = asMat(image);
    if (thermal && raw.channels() == 1) {
      raw.convertTo(*blurredFloat, CV_32F);
      cv::patchNaNs(*blurredFloat, 0);
    } else {
      grey.convertTo(*blurredFloat, CV_32F);
    }
    const double peakBlur = thermal ? o.thermalPeakBlurSigma : o.peakBlurSigma;
    if (peakBlur > 0) cv::GaussianBlur(*blurredFloat, *blurredFloat, cv::Size(0, 0), peakBlur);
  }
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
  cv::Mat mask(edges.size(), CV_8UC1);
  for (int y = 0; y < edges.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* r = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < edges.cols; ++x) r[x] = keep[std::size_t(l[x])] ? 255 : 0;
  }
  return mask;
}

Image toImage(const cv::Mat& mask, const Image& like) {
  Image out(like.width, like.height, PixelFormat::Gray8, like.stamp);
  for (int y = 0; y < mask.rows; ++y) std::memcpy(out.row<std::uint8_t>(y), mask.ptr(y), std::size_t(mask.cols));
  return out;
}

}  // namespace

Image extractImageEdges(const Image& image, bool thermal, const ImageEdgeOptions& o) {
  return toImage(cannyMask(image, thermal, o, nullptr), image);
}

// Canny keeps whole pixels, and on a step between two pixels its tie-break picks the same side
// everywhere: a bias of up to half a pixel that a sub-pixel calibration cannot average out. The
// gradient-magnitude peak along the gradient (a climb to the crest, then a parabola through three
// samples) puts each edge pixel where the blurred step really is.
std::vector<Eigen::Vector2d> extractImageEdgePoints(const Image& image, bool thermal, const ImageEdgeOptions& o,
                                                    Image* maskOut) {
  cv::Mat f;
  const cv::Mat mask = cannyMask(image, thermal, o, &f);
  if (maskOut) *maskOut = toImage(mask, image);
  cv::Mat gx, gy, mag;
  cv::Sobel(f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  auto at = [&](double x, double y) {  // bilinear, clamped to the image
    x = std::clamp(x, 0.0, double(mag.cols - 1) - 1e-9);
    y = std::clamp(y, 0.0, double(mag.rows - 1) - 1e-9);
    const int x0 = int(x), y0 = int(y);
    const int x1 = std::min(x0 + 1, mag.cols - 1), y1 = std::min(y0 + 1, mag.rows - 1);
    const double ax = x - x0, ay = y - y0;
    return (1 - ay) * ((1 - ax) * double(mag.at<float>(y0, x0)) + ax * double(mag.at<float>(y0, x1))) +
           ay * ((1 - ax) * double(mag.at<float>(y1, x0)) + ax * double(mag.at<float>(y1, x1)));
  };
  std::vector<Eigen::Vector2d> pts;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      Eigen::Vector2d p(x, y);
      const Eigen::Vector2d g(double(gx.at<float>(y, x)), double(gy.at<float>(y, x)));
      if (g.norm() > 1e-9) {
        const Eigen::Vector2d n = g.normalized();
        auto m = [&](double s) { return at(x + s * n.x(), y + s * n.y()); };
        double s = 0;  // along n: to the crest in whole pixels, then the parabola
        for (int k = 0; k < o.maxPeakClimbPx; ++k) {
          if (m(s + 1) > m(s) && m(s + 1) >= m(s - 1)) s += 1;
          else if (m(s - 1) > m(s)) s -= 1;
          else break;
        }
        const double m0 = m(s), mm = m(s - 1), mp = m(s + 1);
        const double den = mm - 2 * m0 + mp;
        if (den < -1e-9) s += std::clamp(0.5 * (mm - mp) / den, -0.5, 0.5);
        p += s * n;
      }
      pts.push_back(p);
    }
  return pts;
}

}  // namespace thermomap::estimator
