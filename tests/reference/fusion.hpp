#pragma once
// CPU reference of the thermal-visible fusion (gpu::ThermalFusion), stage by stage, with OpenCV
// where OpenCV has the operation: cvtColor (decode, demosaic), remap (registration, with maps
// computed by the same float arithmetic as the shader), meanStdDev, accumulateWeighted,
// connectedComponentsWithStats, applyColorMap, addWeighted.
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/image.hpp"
#include "gpu/thermal_fusion.hpp"

namespace thermomap::reference {

cv::Mat decodeVisible(const Image& visible);                           // CV_8UC3, RGB order
// CV_32F, thermal grid; NaN where the model cannot invert the count or the result lies outside
// gpu::kMinValidC..kMaxValidC (an invalid pixel).
cv::Mat radiometric(const Image& thermal, const gpu::Radiometry& r);

struct Registered {
  cv::Mat rgb;          // CV_8UC3 RGB, undistorted visible grid
  cv::Mat temperature;  // CV_32F, NaN = no thermal data
};
Registered registerPair(const cv::Mat& rgb, const cv::Mat& thermalC, const std::optional<gpu::FusionGeometry>& g,
                        float sceneDepth, const cv::Mat* depth = nullptr);

// The percentile as the GPU computes it: the centre of the histogram bin (1024 over [min, max])
// holding the p-quantile.
float histogramQuantile(const cv::Mat& temperature, float p);

struct ThresholdInputs {
  double mu, sigma;
  float tMin, tMax;
};
ThresholdInputs thresholdInputs(const cv::Mat& temperature, const gpu::FusionConfig& c);
float adaptiveThreshold(const ThresholdInputs& in, float k);

// Normalised image and its smoothing into `smoothed` (cv::accumulateWeighted; copied on reset).
cv::Mat normalise(const cv::Mat& temperature, float tMin, float tMax);
void smooth(const cv::Mat& normalised, const cv::Mat& temperature, cv::Mat& smoothed, float alpha, bool reset);
cv::Mat hotMask(const cv::Mat& smoothed, const cv::Mat& temperature, float threshold);  // CV_8U 0/255

struct Regions {
  cv::Mat labels;  // CV_32S, 1..n for kept regions in raster order of their first pixel, 0 elsewhere
  std::vector<gpu::HotRegion> regions;
};
Regions hotRegions(const cv::Mat& mask, const cv::Mat& temperature, int minArea);

cv::Mat blend(const cv::Mat& rgb, const cv::Mat& smoothed, const cv::Mat& temperature, const cv::Mat& labels,
              const gpu::FusionConfig& c);  // CV_8UC3 RGB

// The whole chain with state, frame after frame.
class FusionChain {
 public:
  FusionChain(gpu::FusionConfig config, std::optional<gpu::FusionGeometry> geometry)
      : config_(std::move(config)), geometry_(std::move(geometry)) {}
  struct Frame {
    Registered registered;
    ThresholdInputs inputs{};
    float tAdaptive = 0, tAdaptiveSmoothed = 0;
    cv::Mat smoothed, mask, fused;
    Regions regions;
  };
  Frame step(const Image& visible, const Image& thermal, bool reset);

 private:
  gpu::FusionConfig config_;
  std::optional<gpu::FusionGeometry> geometry_;
  cv::Mat smoothed_;
  float thresholdSmoothed_ = 0;
};

}  // namespace thermomap::reference
