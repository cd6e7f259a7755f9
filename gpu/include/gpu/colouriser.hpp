#pragma once
// Projective colourisation: points in the world frame seen by a camera at pose T_W_C colour the
// voxels they fall into. A depth pass comes first (nearest depth per pixel by a 32-bit atomicMin,
// shaders/project_depth_nearest32.comp; it needs no 64-bit atomics on any device); a
// point is visible when its depth is within (1 + depthTolerance) of the nearest depth in a
// (2 * neighbourhood + 1)^2 pixel window, its range within [minRange, maxRange] and its pixel at
// least borderMargin pixels inside the image. Visible points sample RGB (bilinear) and, where
// given, temperature and hot label (nearest pixel, or for the temperature the settings' kernel
// around it, the thermal deblur of gpu/thermal_deblur.hpp; NaN temperature = no sample; the label counts
// only where the temperature is valid, so hot probability = hot / temperature samples). Every finite
// point also adds its geometry to the map. Everything is recorded into the caller's stream.
#include <Eigen/Geometry>
#include <cstdint>
#include <glm/vec4.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera_model.hpp"
#include "core/image.hpp"
#include "core/time.hpp"
#include "gpu/buffer.hpp"

namespace thermomap::gpu {

class Context;
class GpuVoxelMap;
struct GpuCamera;
class Stream;
struct GpuCount;

struct ColouriseSettings {
  float minRange = 0.3f, maxRange = 100.0f;  // metres, from the camera centre
  float depthTolerance = 0.05f;              // relative to the nearest depth of the window
  int neighbourhood = 2;                     // window radius, pixels
  int borderMargin = 2;                      // pixels
  float rangeWeightScale = 10.0f;            // colour weight 1 / (1 + (range/scale)^2) * cos(angle)
  // How the window minimum is found (the result is the same): per point over its window, or by
  // two passes over the depth image first (cheaper when points are dense in the image; only for
  // image widths that are a multiple of 4 and neighbourhood <= 4, else per point). Auto: the
  // image passes when there are at least half as many points as pixels.
  enum class Window { Auto, PerPoint, ImagePasses } window = Window::Auto;
  // Off: only camera samples of visible points are added (a second camera colouring a scan
  // whose geometry is already in the map). A voxel created that way has no points and is not
  // exported.
  bool insertGeometry = true;
  // A kernel quadrant (gpu/thermal_deblur.hpp: thermalDeblurKernel) applied around the pixel of
  // each temperature sample; empty or {1}: the pixel alone.
  std::vector<float> temperatureKernel;
  // Points that carry a normal (map centroids from GpuVoxelMap::recordCentres with normals) are
  // not sampled where the angle between their normal and the view ray passes this (degrees;
  // 90: any angle): a voxel seen that obliquely projects onto the surfaces around it.
  float maxIncidenceDeg = 90.0f;
  // Points whose w carries no normal (GpuVoxelMap::CentreNormals::Deferred centroids that got
  // none, or that no camera listed) are not sampled; they count as oblique views. For the map's
  // own centroids only: no room is reserved for new voxels.
  bool requireNormal = false;
  // The depth pass of this colouriser's last recordVisible() (same points, count and pose, and the
  // map's deferred pass it listed for) instead of a new one; only the points listed there, by any
  // camera, are visited (those no camera listed cannot be visible on that depth pass).
  bool reuseDepthPass = false;
  // Prefixed to the stage names (e.g. "map " for the pipeline's passes over the map's centroids,
  // so that their timings stand apart from the scans').
  std::string stagePrefix;
};

// Images in the camera's pixel grid (width * height, row-major); each may be absent.
struct ColouriseImages {
  ColouriseImages() = default;
  ColouriseImages(const Buffer<std::uint32_t>* rgbImage, const Buffer<float>* temperatureImage,
                  const Buffer<std::uint32_t>* hotLabelImage)
      : rgb(rgbImage), temperature(temperatureImage), hotLabel(hotLabelImage) {}

  // RGBA8 (R in the low byte), one word per pixel; or, with rgbRaw set, the frame's bytes as its
  // camera sent them (mono8, rgb8, bgr8, bayer_rggb8; rows rgbRaw->stride bytes apart), decoded
  // only where a point samples it: no decode pass over every pixel of the frame.
  const Buffer<std::uint32_t>* rgb = nullptr;
  const Buffer<float>* temperature = nullptr;          // degrees C, NaN = invalid
  const Buffer<std::uint32_t>* hotLabel = nullptr;     // 0 = not hot, else region id
  struct Raw {
    PixelFormat format = PixelFormat::Rgb8;
    std::size_t stride = 0;  // bytes per row
  };
  std::optional<Raw> rgbRaw;
};

class Colouriser {
 public:
  Colouriser(Context& context, const CameraModel& camera, std::size_t maxPoints);
  ~Colouriser();

  // Stages "project" (depth pass), "depth window" (the neighbourhood minimum, when neighbourhood > 0)
  // and "colourise" (visibility, sampling, accumulation), each after settings.stagePrefix.
  void record(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
              const Eigen::Isometry3d& T_W_C, const ColouriseImages& images, Nanoseconds stamp,
              const ColouriseSettings& settings = {});
  // The same over the map's own centroids, counted on the GPU by an earlier kernel of the stream
  // (GpuVoxelMap::centreCountOnGpu): nothing is read back, and no room is reserved for new voxels.
  void record(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, const GpuCount& count,
              const Eigen::Isometry3d& T_W_C, const ColouriseImages& images, Nanoseconds stamp,
              const ColouriseSettings& settings = {});

  // A deferred map pass's first step (GpuVoxelMap::CentreNormals::Deferred): the depth pass over
  // the centroids and the list of those this camera sees (by the same test as record(), before
  // the incidence limit), for GpuVoxelMap::recordDeferredNormals. Then record() with
  // reuseDepthPass and requireNormal samples them. Stages "project", "depth window" and "visible".
  void recordVisible(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
                     const Eigen::Isometry3d& T_W_C, const ColouriseSettings& settings = {});
  // The same over a count an earlier kernel of the stream left on the GPU (the map's centroids in
  // view: GpuVoxelMap::centreCountOnGpu), so that the frame need not wait to read it back; the
  // record() that reuses this depth pass takes the same GpuCount.
  void recordVisible(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, const GpuCount& count,
                     const Eigen::Isometry3d& T_W_C, const ColouriseSettings& settings = {});

  const CameraModel& camera() const;

 private:
  void checkPointsAndSettings(std::size_t count, const Buffer<glm::vec4>& points, const ColouriseSettings& settings) const;
  void recordSamples(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
                     const GpuCount* gpuCount, const Eigen::Isometry3d& T_W_C, const ColouriseImages& images,
                     Nanoseconds stamp, const ColouriseSettings& settings);
  void recordVisiblePass(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
                         const GpuCount* gpuCount, const Eigen::Isometry3d& T_W_C, const ColouriseSettings& settings);
  // true: the window passes ran. With gpuCount, count is its bound.
  bool recordDepthPass(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count, const GpuCount* gpuCount,
                       const GpuCamera& cam, const ColouriseSettings& settings);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::gpu
