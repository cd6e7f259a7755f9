#pragma once
// The paper's per-pixel thermal-visible pipeline, one GPU submission per frame pair:
// counts -> degrees C; registration into the undistorted visible grid; adaptive threshold
// (mu + k sigma between robust percentiles); temporal smoothing of the normalised image and the
// threshold; hot mask; 8-connected hot regions with statistics; colour map and weighted blend.
// State (smoothed image, smoothed threshold) stays on the GPU between frames. The visible image
// is sampled through its undistortion map where a pass needs it (the blend), from the camera's
// raw rgb8/bgr8 bytes where the device has 3-byte texels, and is not stored per frame.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/camera_model.hpp"
#include "core/image.hpp"
#include "gpu/buffer.hpp"

namespace thermomap::gpu {

class Context;
class Stream;

enum class RadiometricModel { Identity, Linear, Planck };

// The valid temperatures, degrees C. A converted value outside [kMinValidC, kMaxValidC] (below
// absolute zero, or Inf from an overflowing gain) is an invalid pixel, like a count the Planck
// model cannot invert: NaN in temperature(), skipped by every statistic (valid pixels, mu, sigma,
// percentiles, mask, regions). The bound above keeps region temperature sums exact. Identity's
// display units (0..65535) are all valid.
inline constexpr float kMinValidC = -273.15f;
inline constexpr float kMaxValidC = 1.0e6f;

struct Radiometry {
  RadiometricModel model = RadiometricModel::Identity;  // identity: 8-bit display units stay units
  double gain = 1.0, offset = 0.0;                      // linear: T = gain * count + offset
  double R1 = 0, R2 = 1, B = 0, F = 1, O = 0;           // Planck: count = R1 / (R2 (exp(B / T_K) - F)) - O
  double emissivity = 1.0;                              // Planck only
  double reflectedC = 20.0;                             // reflected apparent temperature, Planck only
};

struct FusionConfig {
  Radiometry radiometry;
  float k = 1.5f;                     // T_adaptive = (mu + k sigma - T_min) / (T_max - T_min)
  bool percentileRange = true;        // T_min, T_max from percentiles, else fixed
  float pLow = 0.01f, pHigh = 0.99f;  // percentiles (0..1)
  float fixedMin = 0.0f, fixedMax = 100.0f;  // degrees C, fixedMin < fixedMax where used
  float alpha = 0.6f;                 // temporal smoothing weight of the current frame
  std::int64_t resetGapNs = 1'000'000'000;  // smoothing restarts after a longer gap between frames
  bool perPixelWeight = true;         // w_hot inside hot regions, w_base elsewhere; else w_global
  bool blend = true;                  // off: no colour map, fused image or hot labels (the mapper uses the thermal-grid products)
  // Off (the mapper's mapping mode): no registration and nothing in the visible grid. mu, sigma
  // and the percentiles come from the valid pixels of the thermal grid, and a frame runs only
  // radiometric, statistics, histogram, threshold and the thermal-grid mask (no decode of the
  // visible frame: the colouriser samples it raw). The visible-grid accessors (temperature() ...
  // visibleDecodedGpu(), regions()) then throw std::logic_error; visibleRawGpu(), the
  // thermal-grid products and threshold() remain.
  bool visibleGridProducts = true;
  float wHot = 0.7f, wBase = 0.3f, wGlobal = 0.5f;
  std::uint32_t minRegionArea = 20;   // pixels
  std::uint32_t maxRegions = 4096;    // components beyond this are counted, not labelled
  float sceneDepth = 10.0f;           // metres, for the warp without a depth image
  std::array<std::uint32_t, 256> colormap{};  // packed RGBA8 (R in the low byte), e.g. colormapLut

  void validate() const;  // throws InputError naming the field
};

// The cameras of the pair. Without it the images are taken as registered (same size).
struct FusionGeometry {
  CameraModel visible, thermal;
  Eigen::Isometry3d T_T_V = Eigen::Isometry3d::Identity();  // visible camera frame -> thermal
};

struct HotRegion {
  std::uint32_t id = 0;  // 1..n in the order of the region's first pixel (row-major)
  std::uint32_t areaPx = 0;
  int x = 0, y = 0, w = 0, h = 0;  // bounding box
  double cx = 0, cy = 0;           // centroid, pixels
  float maxC = 0, meanC = 0;
};

struct FusionThreshold {
  float mu = 0, sigma = 0, tMin = 0, tMax = 0;
  float tAdaptive = 0, tAdaptiveSmoothed = 0;
  std::uint32_t validPixels = 0, regions = 0, rawRegions = 0, regionOverflow = 0;
  bool reset = false;  // the smoothing restarted with this frame
};

class ThermalFusion {
 public:
  // Sizes of the frames to come; throws InputError for zero sizes, a bad config, registered
  // images (no geometry) of different sizes, and, with geometry, a thermal image of more than
  // 2044 pixels a side (the limit of the packed registration map).
  ThermalFusion(Context& context, int visibleWidth, int visibleHeight, int thermalWidth, int thermalHeight,
                const FusionConfig& config, std::optional<FusionGeometry> geometry = std::nullopt);
  ~ThermalFusion();

  // Uploads the frames and records the whole chain into `stream` (a named stage per step).
  // visible: mono8, rgb8, bgr8 or bayer_rggb8; thermal: mono16 counts or mono8 display values;
  // depth (optional, not in mapping mode): Float32 metres in the undistorted visible grid. Throws
  // InputError on a wrong size or encoding. Do not call again before the stream's previous submission completed.
  void record(Stream& stream, const Image& visible, const Image& thermal, const Image* depth = nullptr);
  // A thermal frame without its visible partner (that camera failed): only the counts to degrees
  // C in the thermal grid, by the same radiometric kernel, into thermalTemperatureGpu(). The
  // temporal state (smoothing, threshold) stays as the last pair left it.
  void recordThermal(Stream& stream, const Image& thermal);
  void requestReset();  // e.g. after a large pose jump: the next frame restarts the smoothing

  // Results of the last completed submission.
  FusionThreshold threshold() const;
  std::vector<HotRegion> regions() const;
  Image temperature() const;          // Float32, degrees C in the visible grid, NaN = no thermal data
  Image normalised() const;           // Float32 0..1, smoothed
  Image hotMask() const;              // Gray8 0/255: smoothed value above the smoothed threshold
  Image fused() const;                // Rgb8
  Image visibleUndistorted() const;   // Rgb8, the last frame (registered on request)
  std::vector<std::uint32_t> hotLabels() const;  // region id per pixel, 0 = none
  // In the thermal camera's own (distorted) grid: degrees C after the radiometric conversion, and
  // the hot mask (1 where the normalised temperature is above the smoothed threshold; no area
  // filter). The mapper samples these through the thermal camera: no parallax from the warp.
  Image thermalTemperature() const;
  std::vector<std::uint32_t> thermalHotMask() const;

  // GPU products, for the colouriser: row-major, width x height values first (the buffers may
  // hold up to 3 more, as the four-pixel kernels pad them). The visible-grid ones throw
  // std::logic_error in mapping mode (FusionConfig::visibleGridProducts off).
  const Buffer<float>& temperatureGpu() const;
  const Buffer<std::uint32_t>& hotLabelGpu() const;
  const Buffer<std::uint32_t>& fusedGpu() const;    // packed RGBA8
  // Packed RGBA8 in the camera's own grid. Throws std::logic_error after a frame that was
  // sampled from its raw bytes (rgb8/bgr8 without row padding, DeviceFeatures::rgb8TexelBuffers).
  const Buffer<std::uint32_t>& visibleDecodedGpu() const;
  // The last visible frame as its camera sent it (rows visibleRawStride() bytes apart), in either
  // mode: the mapper's colouriser samples it (ColouriseImages::rgbRaw).
  const Buffer<std::uint32_t>& visibleRawGpu() const;
  PixelFormat visibleRawFormat() const;
  std::size_t visibleRawStride() const;
  const Buffer<float>& thermalTemperatureGpu() const;      // thermal grid, degrees C
  const Buffer<std::uint32_t>& thermalHotGpu() const;      // thermal grid, 1 hot / 0

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::gpu
