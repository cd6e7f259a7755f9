#include "reference/fusion.hpp"

#include <bit>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "reference/image_stats.hpp"
#include "reference/projection.hpp"

namespace thermomap::reference {

namespace {

bool finite(float v) { return (std::bit_cast<std::uint32_t>(v) & 0x7f800000u) != 0x7f800000u; }

cv::Mat wrap(const Image& img, int type) {
  return cv::Mat(img.height, img.width, type, const_cast<std::uint8_t*>(img.data.data()), img.stride);
}

// The 1/32-pixel quantisation of cv::remap, to decide which taps carry weight.
void taps(float x, float y, int& x0, int& y0, int& fx, int& fy) {
  const int qx = static_cast<int>(std::nearbyint(x * 32.0f)), qy = static_cast<int>(std::nearbyint(y * 32.0f));
  x0 = qx >> 5;
  y0 = qy >> 5;
  fx = qx & 31;
  fy = qy & 31;
}

}  // namespace

cv::Mat decodeVisible(const Image& v) {
  cv::Mat out;
  switch (v.format) {
    case PixelFormat::Gray8: cv::cvtColor(wrap(v, CV_8UC1), out, cv::COLOR_GRAY2RGB); break;
    case PixelFormat::Rgb8: out = wrap(v, CV_8UC3).clone(); break;
    case PixelFormat::Bgr8: cv::cvtColor(wrap(v, CV_8UC3), out, cv::COLOR_BGR2RGB); break;
    // OpenCV names Bayer patterns after the second row's first two pixels: RGGB is "BG".
    case PixelFormat::BayerRggb8: cv::cvtColor(wrap(v, CV_8UC1), out, cv::COLOR_BayerBG2RGB); break;
    default: CV_Error(cv::Error::StsBadArg, "unsupported visible format");
  }
  return out;
}

cv::Mat radiometric(const Image& t, const gpu::Radiometry& r) {
  cv::Mat out(t.height, t.width, CV_32F);
  const float reflected = static_cast<float>(r.R1 / (r.R2 * (std::exp(r.B / (r.reflectedC + 273.15)) - r.F)) - r.O);
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      const float s = t.format == PixelFormat::Gray16 ? float(t.row<std::uint16_t>(y)[x]) : float(t.row<std::uint8_t>(y)[x]);
      float v = s;
      if (r.model == gpu::RadiometricModel::Linear) {
        v = float(r.gain) * s + float(r.offset);
      } else if (r.model == gpu::RadiometricModel::Planck) {
        const float e = float(r.emissivity);
        const float object = (s - (1.0f - e) * reflected) / e;
        const float arg = float(r.R1) / (float(r.R2) * (object + float(r.O))) + float(r.F);
        v = (object + float(r.O) > 0.0f && arg > 1.0f) ? float(r.B) / std::log(arg) - 273.15f : NAN;
      }
      out.at<float>(y, x) = v >= gpu::kMinValidC && v <= gpu::kMaxValidC ? v : NAN;  // NaN fails both
    }
  return out;
}

Registered registerPair(const cv::Mat& rgb, const cv::Mat& thermalC, const std::optional<gpu::FusionGeometry>& g,
                        float sceneDepth, const cv::Mat* depth) {
  Registered r;
  if (!g) {
    r.rgb = rgb.clone();
    r.temperature = thermalC.clone();
    r.temperature.forEach<float>([](float& v, const int*) { v = finite(v) ? v : NAN; });
    return r;
  }
  const int w = rgb.cols, h = rgb.rows;
  const gpu::GpuCamera vis = gpu::toGpuCamera(g->visible, Eigen::Isometry3d::Identity(), 1e-6f, 1e30f);
  const gpu::GpuCamera th = gpu::toGpuCamera(g->thermal, g->T_T_V, 1e-6f, 1e30f);
  cv::Mat rgbMapX(h, w, CV_32F), rgbMapY(h, w, CV_32F), tMapX(h, w, CV_32F), tMapY(h, w, CV_32F);
  cv::Mat tValid(h, w, CV_8U, cv::Scalar(0));
  const float fx = vis.focal_centre.x, fy = vis.focal_centre.y, cx = vis.focal_centre.z, cy = vis.focal_centre.w;
  const float k1 = vis.radial.x, k2 = vis.radial.y, k3 = vis.radial.z, p1 = vis.tangential.x, p2 = vis.tangential.y;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      // The same float operations, in the same order, as shaders/fusion_register.comp.
      const float x = (float(u) - cx) / fx, y = (float(v) - cy) / fy;
      const float r2 = x * x + y * y;
      const float radial = 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
      const float xy2 = 2.0f * x * y;
      const float xd = x * radial + p1 * xy2 + p2 * (r2 + 2.0f * x * x);
      const float yd = y * radial + p1 * (r2 + 2.0f * y * y) + p2 * xy2;
      rgbMapX.at<float>(v, u) = fx * xd + cx;
      rgbMapY.at<float>(v, u) = fy * yd + cy;
      const float d = depth ? depth->at<float>(v, u) : sceneDepth;
      glm::vec2 uv(-1e6f);
      float z;
      std::uint32_t pixel;
      if (finite(d) && d > 0.0f &&
          projectPoint(th, glm::vec4(x * d, y * d, d, 1.0f), uv, z, pixel) == Outcome::Projected)
        tValid.at<std::uint8_t>(v, u) = 1;
      tMapX.at<float>(v, u) = tValid.at<std::uint8_t>(v, u) ? uv.x : -1e6f;
      tMapY.at<float>(v, u) = tValid.at<std::uint8_t>(v, u) ? uv.y : -1e6f;
    }
  cv::remap(rgb, r.rgb, rgbMapX, rgbMapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));

  // Temperature: non-finite taps count as 0 in the value and make the pixel invalid when they
  // carry weight, as do taps outside the image.
  cv::Mat source = thermalC.clone();
  source.forEach<float>([](float& v, const int*) { v = finite(v) ? v : 0.0f; });
  cv::remap(source, r.temperature, tMapX, tMapY, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      bool ok = tValid.at<std::uint8_t>(v, u) != 0;
      if (ok) {
        int x0, y0, qx, qy;
        taps(tMapX.at<float>(v, u), tMapY.at<float>(v, u), x0, y0, qx, qy);
        for (int dy = 0; dy < 2 && ok; ++dy)
          for (int dx = 0; dx < 2 && ok; ++dx) {
            const bool weighted = (dx ? qx : 32 - qx) != 0 && (dy ? qy : 32 - qy) != 0;
            const int tx = x0 + dx, ty = y0 + dy;
            if (!weighted) continue;
            ok = tx >= 0 && ty >= 0 && tx < thermalC.cols && ty < thermalC.rows && finite(thermalC.at<float>(ty, tx));
          }
      }
      if (!ok) r.temperature.at<float>(v, u) = NAN;
    }
  return r;
}

float histogramQuantile(const cv::Mat& t, float p) {
  constexpr std::uint32_t kBins = 1024;
  const gpu::ImageStats s = imageStats(t);
  if (s.count == 0) return 0.0f;
  const float lo = s.min, hi = s.max;
  std::vector<std::uint32_t> hist(kBins, 0);
  for (int i = 0; i < int(t.total()); ++i) {
    const float v = t.at<float>(i);
    if (!finite(v)) continue;
    std::uint32_t b = 0;
    if (hi > lo) {
      const float f = (v - lo) / (hi - lo) * float(kBins);
      b = std::min(static_cast<std::uint32_t>(std::max(f, 0.0f)), kBins - 1);
    }
    ++hist[b];
  }
  const float target = p * float(s.count);
  std::uint32_t cumulative = 0, bin = kBins - 1;
  for (std::uint32_t b = 0; b < kBins; ++b) {
    cumulative += hist[b];
    if (float(cumulative) >= target) {
      bin = b;
      break;
    }
  }
  return std::clamp(lo + (float(bin) + 0.5f) * ((hi - lo) / float(kBins)), lo, hi);
}

ThresholdInputs thresholdInputs(const cv::Mat& t, const gpu::FusionConfig& c) {
  const gpu::ImageStats s = imageStats(t);
  ThresholdInputs in{s.mean, s.stddev, c.fixedMin, c.fixedMax};
  if (c.percentileRange) {
    in.tMin = histogramQuantile(t, c.pLow);
    in.tMax = histogramQuantile(t, c.pHigh);
  }
  return in;
}

float adaptiveThreshold(const ThresholdInputs& in, float k) {
  const float range = in.tMax - in.tMin;
  if (!(range > 0.0f)) return 0.0f;
  return std::clamp((float(in.mu) + k * float(in.sigma) - in.tMin) / range, 0.0f, 1.0f);
}

cv::Mat normalise(const cv::Mat& t, float tMin, float tMax) {
  cv::Mat out(t.size(), CV_32F);
  const float range = tMax - tMin;
  for (int i = 0; i < int(t.total()); ++i) {
    const float v = t.at<float>(i);
    out.at<float>(i) = finite(v) && range > 0.0f ? std::clamp((v - tMin) / range, 0.0f, 1.0f) : 0.0f;
  }
  return out;
}

void smooth(const cv::Mat& normalised, const cv::Mat& t, cv::Mat& smoothed, float alpha, bool reset) {
  if (reset || smoothed.empty()) {
    smoothed = normalised.clone();
  } else {
    cv::accumulateWeighted(normalised, smoothed, alpha);  // smoothed = (1 - alpha) smoothed + alpha normalised
  }
  for (int i = 0; i < int(t.total()); ++i)
    if (!finite(t.at<float>(i))) smoothed.at<float>(i) = 0.0f;
}

cv::Mat hotMask(const cv::Mat& smoothed, const cv::Mat& t, float threshold) {
  cv::Mat mask(t.size(), CV_8U, cv::Scalar(0));
  for (int i = 0; i < int(t.total()); ++i)
    if (finite(t.at<float>(i)) && smoothed.at<float>(i) > threshold) mask.at<std::uint8_t>(i) = 255;
  return mask;
}

Regions hotRegions(const cv::Mat& mask, const cv::Mat& t, int minArea) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  Regions out;
  std::vector<int> id(std::size_t(n), 0);
  for (int l = 1; l < n; ++l) {
    if (stats.at<int>(l, cv::CC_STAT_AREA) < minArea) continue;
    gpu::HotRegion r;
    r.id = static_cast<std::uint32_t>(out.regions.size() + 1);
    r.areaPx = static_cast<std::uint32_t>(stats.at<int>(l, cv::CC_STAT_AREA));
    r.x = stats.at<int>(l, cv::CC_STAT_LEFT);
    r.y = stats.at<int>(l, cv::CC_STAT_TOP);
    r.w = stats.at<int>(l, cv::CC_STAT_WIDTH);
    r.h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    r.cx = centroids.at<double>(l, 0);
    r.cy = centroids.at<double>(l, 1);
    r.maxC = -INFINITY;
    id[std::size_t(l)] = int(r.id);
    out.regions.push_back(r);
  }
  std::vector<double> sum(out.regions.size(), 0.0);
  out.labels = cv::Mat(mask.size(), CV_32S, cv::Scalar(0));
  for (int i = 0; i < int(mask.total()); ++i) {
    const int k = id[std::size_t(labels.at<int>(i))];
    if (k == 0) continue;
    out.labels.at<int>(i) = k;
    const float v = t.at<float>(i);
    sum[std::size_t(k - 1)] += double(v);
    out.regions[std::size_t(k - 1)].maxC = std::max(out.regions[std::size_t(k - 1)].maxC, v);
  }
  for (std::size_t k = 0; k < out.regions.size(); ++k)
    out.regions[k].meanC = float(sum[k] / out.regions[k].areaPx);
  return out;
}

cv::Mat blend(const cv::Mat& rgb, const cv::Mat& smoothed, const cv::Mat& t, const cv::Mat& labels,
              const gpu::FusionConfig& c) {
  cv::Mat levels;
  smoothed.convertTo(levels, CV_8U, 255.0);
  cv::Mat lut(256, 1, CV_8UC3);
  for (int i = 0; i < 256; ++i)
    for (int ch = 0; ch < 3; ++ch)
      lut.at<cv::Vec3b>(i)[ch] = static_cast<std::uint8_t>(c.colormap[std::size_t(i)] >> (8 * ch));
  cv::Mat thermal;
  cv::applyColorMap(levels, thermal, lut);
  cv::Mat hot, base;
  const double wh = c.perPixelWeight ? c.wHot : c.wGlobal, wb = c.perPixelWeight ? c.wBase : c.wGlobal;
  cv::addWeighted(thermal, wh, rgb, 1.0 - wh, 0.0, hot);
  cv::addWeighted(thermal, wb, rgb, 1.0 - wb, 0.0, base);
  cv::Mat out = base.clone();
  hot.copyTo(out, labels > 0);
  for (int i = 0; i < int(t.total()); ++i)
    if (!finite(t.at<float>(i))) out.at<cv::Vec3b>(i) = rgb.at<cv::Vec3b>(i);
  return out;
}

FusionChain::Frame FusionChain::step(const Image& visible, const Image& thermal, bool reset) {
  Frame f;
  f.registered = registerPair(decodeVisible(visible), radiometric(thermal, config_.radiometry), geometry_,
                              config_.sceneDepth);
  const cv::Mat& t = f.registered.temperature;
  f.inputs = thresholdInputs(t, config_);
  f.tAdaptive = adaptiveThreshold(f.inputs, config_.k);
  f.tAdaptiveSmoothed =
      reset ? f.tAdaptive : config_.alpha * f.tAdaptive + (1.0f - config_.alpha) * thresholdSmoothed_;
  thresholdSmoothed_ = f.tAdaptiveSmoothed;
  smooth(normalise(t, f.inputs.tMin, f.inputs.tMax), t, smoothed_, config_.alpha, reset);
  f.smoothed = smoothed_.clone();
  f.mask = hotMask(f.smoothed, t, f.tAdaptiveSmoothed);
  f.regions = hotRegions(f.mask, t, int(config_.minRegionArea));
  f.fused = blend(f.registered.rgb, f.smoothed, t, f.regions.labels, config_);
  return f;
}

}  // namespace thermomap::reference
