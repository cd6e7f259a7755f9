#include "gpu/colouriser.hpp"

#include <bit>
#include <cmath>

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/gpu_types.hpp"
#include "gpu/indirect.hpp"
#include "gpu/kernel.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_deblur.hpp"
#include "gpu/visible_format.hpp"
#include "gpu/voxel_map.hpp"
#include "voxel_map_impl.hpp"

namespace thermomap::gpu {

struct Colouriser::Impl {
  Impl(Context& context, const CameraModel& cam, std::size_t points)
      : camera(cam),
        maxPoints(points),
        gpuCamera(context, 1, "colouriser camera"),
        nearestDepth(context, std::size_t(std::max(cam.width, 1)) * std::size_t(std::max(cam.height, 1)),
                     "colouriser depth"),
        rowDepth(context, nearestDepth.size(), "colouriser window rows"),
        pixelOf(context, std::max<std::size_t>(points, 1), "colouriser depth pixels"),
        noCount(context, 1, "colouriser: no GPU count"),
        depthPass(context, KernelDesc{"project_depth_nearest32",
                                      {Access::Read, Access::Read, Access::ReadWrite, Access::Write, Access::Read},
                                      8, 128, {}}),
        clearPass(context, KernelDesc{"project_depth_clear", {Access::Read, Access::Write}, 4, 128, {}}),
        window(context, KernelDesc{"project_depth_window", {Access::Read, Access::Write}, 16, 128, {}}),
        depthArgs(context, "colouriser depth pass count") {}
  CameraModel camera;
  std::size_t maxPoints;
  Buffer<GpuCamera> gpuCamera;
  Buffer<std::uint32_t> nearestDepth;  // per pixel: float bits of the nearest depth, all ones = empty;
                                       // after the window passes, the nearest in the pixel's window
  Buffer<std::uint32_t> rowDepth;      // between the two window passes
  // The depth pass's pixel per point. The next pass empties just those pixels, when no window
  // pass has written the whole image since the last fill and they are few (kClearListedShare).
  Buffer<std::uint32_t> pixelOf;
  // The most points of a pass since the last fill: pixelOf[0, pixelsListed) holds every pixel
  // written since (a superset, even where a recorded stream was never run).
  std::size_t pixelsListed = 0;
  bool wholeImageDirty = true;   // first pass, or the window passes wrote every pixel
  Buffer<std::uint32_t> noCount;  // bound where the depth pass's count is the host's
  Kernel depthPass, clearPass, window;
  IndirectCount depthArgs;  // a depth pass over a count on the GPU
  struct DepthPass {
    const RawBuffer* points;
    std::size_t count;
    Eigen::Isometry3d T_W_C;
    bool imagePasses;
    const GpuVoxelMap* map;      // whose visible list it wrote,
    std::uint64_t deferredPass;  // for that deferred centroid pass
  };
  std::optional<DepthPass> lastDepth;  // recordVisible's, for ColouriseSettings::reuseDepthPass
};

namespace {

// Listed pixels are emptied one by one while they are at most this share of the image, else the
// image is filled: a scattered store costs lavapipe about what 16 pixels of a fill do (24k points
// into 1280x1024: the colourise call 6.5-6.9 -> 5.6 ms; 1M points into 3840x2160 gain nothing).
constexpr std::size_t kClearListedShare = 16;

// The camera at pose T_W_C as the depth pass and the accumulation kernel take it.
GpuCamera gpuCameraAt(const CameraModel& camera, const Eigen::Isometry3d& T_W_C, const ColouriseSettings& settings) {
  return toGpuCamera(camera, T_W_C.inverse(), 0.01f, std::max(settings.maxRange * 2.0f, 1.0f));
}

// The accumulation kernel's parameters (shaders/voxel_accumulate.glsl) for this camera and settings.
AccumulateParams accumulateParams(const GpuVoxelMap::Impl& m, const GpuCamera& cam, std::size_t count, Nanoseconds stamp,
                                  const ColouriseSettings& settings, const ColouriseImages* images, bool imagePasses) {
  AccumulateParams p = m.baseParams(count, stamp);
  p.cam = cam;
  p.range = {settings.minRange, settings.maxRange, settings.depthTolerance, settings.rangeWeightScale};
  p.flags = {1u, images && images->rgb ? 1u : 0u, images && images->temperature ? 1u : 0u,
             images && images->hotLabel ? 1u : 0u};
  p.window.x = imagePasses ? 0u : static_cast<std::uint32_t>(settings.neighbourhood);
  p.window.y = static_cast<std::uint32_t>(settings.borderMargin);
  p.table.y = settings.insertGeometry ? 1u : 0u;
  p.incidence.x = settings.maxIncidenceDeg >= 90.0f ? 0.0f : float(std::cos(double(settings.maxIncidenceDeg) * M_PI / 180.0));
  p.incidence.y = settings.requireNormal ? 1.0f : 0.0f;
  if (images && images->rgb && images->rgbRaw)
    p.image = {*visibleFormatCode(images->rgbRaw->format), static_cast<std::uint32_t>(images->rgbRaw->stride), 0u, 0u};
  if (!settings.temperatureKernel.empty()) {
    const int r = deblurKernelRadius(settings.temperatureKernel);  // throws for a malformed kernel
    p.table.z = std::uint32_t(r);
    p.table.w = std::bit_cast<std::uint32_t>(deblurKernelSum(settings.temperatureKernel));
    for (std::size_t i = 0; i < settings.temperatureKernel.size(); ++i) p.taps[i / 4][int(i % 4)] = settings.temperatureKernel[i];
  }
  return p;
}

}  // namespace

Colouriser::Colouriser(Context& context, const CameraModel& camera, std::size_t maxPoints) {
  camera.validate();
  if (maxPoints > 0xffffffffull) throw GpuError("Colouriser: more than 2^32-1 points per batch");
  impl_ = std::make_unique<Impl>(context, camera, maxPoints);
}

Colouriser::~Colouriser() = default;

const CameraModel& Colouriser::camera() const { return impl_->camera; }

void Colouriser::record(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
                        const Eigen::Isometry3d& T_W_C, const ColouriseImages& images, Nanoseconds stamp,
                        const ColouriseSettings& settings) {
  recordSamples(stream, map, points, count, nullptr, T_W_C, images, stamp, settings);
}

void Colouriser::record(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, const GpuCount& count,
                        const Eigen::Isometry3d& T_W_C, const ColouriseImages& images, Nanoseconds stamp,
                        const ColouriseSettings& settings) {
  if (!count.buffer) throw GpuError("Colouriser::record: a GPU count without its buffer");
  recordSamples(stream, map, points, count.bound, &count, T_W_C, images, stamp, settings);
}

void Colouriser::recordSamples(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
                               const GpuCount* gpuCount, const Eigen::Isometry3d& T_W_C, const ColouriseImages& images,
                               Nanoseconds stamp, const ColouriseSettings& settings) {
  Impl& c = *impl_;
  checkPointsAndSettings(count, points, settings);
  const std::size_t pixels = std::size_t(c.camera.width) * std::size_t(c.camera.height);
  const auto checkImage = [&](const RawBuffer* b, std::size_t elementBytes, const char* what) {
    if (b && b->bytes() < pixels * elementBytes)
      throw GpuError(std::string("Colouriser: ") + what + " image '" + b->label() + "' holds fewer than " +
                     std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) + " pixels");
  };
  if (images.rgbRaw && images.rgb) {
    const ColouriseImages::Raw& raw = *images.rgbRaw;
    if (!visibleFormatCode(raw.format))
      throw GpuError(std::string("Colouriser: raw RGB frame '") + images.rgb->label() + "': encoding " +
                     encodingName(raw.format) + " is not supported (" + kVisibleFormats + ")");
    const std::size_t row = std::size_t(c.camera.width) * bytesPerPixel(raw.format);
    if (raw.stride < row || raw.stride > 0xffffffffu || images.rgb->bytes() < raw.stride * std::size_t(c.camera.height - 1) + row)
      throw GpuError("Colouriser: raw RGB frame '" + images.rgb->label() + "' of " + std::to_string(images.rgb->bytes()) +
                     " bytes with rows " + std::to_string(raw.stride) + " bytes apart does not hold " +
                     std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) + " " +
                     encodingName(raw.format) + " pixels");
  } else {
    checkImage(images.rgb, 4, "RGB");
  }
  checkImage(images.temperature, 4, "temperature");
  checkImage(images.hotLabel, 4, "hot label");
  if (count == 0) return;
  const GpuCamera cam = gpuCameraAt(c.camera, T_W_C, settings);
  GpuVoxelMap::Impl& m = map.impl();
  bool imagePasses;
  if (settings.reuseDepthPass) {
    if (!c.lastDepth || c.lastDepth->points != &points || c.lastDepth->count != count ||
        !c.lastDepth->T_W_C.isApprox(T_W_C, 0.0) || c.lastDepth->map != &map ||
        c.lastDepth->deferredPass != m.deferredPass)
      throw GpuError("Colouriser: reuseDepthPass without a recordVisible() of the same points, pose and map pass before");
    imagePasses = c.lastDepth->imagePasses;
  } else {
    imagePasses = recordDepthPass(stream, points, count, gpuCount, cam, settings);
  }
  // Room for as many new voxels as points, except for the map's own centroids (a deferred pass's,
  // the only points that carry requireNormal's normals, and those of a count on the GPU): their
  // voxels are in the map, and reserving for every centroid in view grew the table long before
  // its scans filled it.
  if (!settings.requireNormal && !gpuCount) m.reserve(stream, points, count);
  stream.stage(settings.stagePrefix + "colourise");
  AccumulateParams p = accumulateParams(m, cam, count, stamp, settings, &images, imagePasses);
  // On recordVisible's depth pass, only the points listed there (by any camera) can be visible.
  if (settings.reuseDepthPass) p.incidence.z = 1.0f;
  m.recordAccumulate(stream, points, count, p, c.nearestDepth, &images,
                     settings.reuseDepthPass ? GpuVoxelMap::Impl::VisibleList::OverList
                                             : GpuVoxelMap::Impl::VisibleList::None,
                     gpuCount);
}

void Colouriser::checkPointsAndSettings(std::size_t count, const Buffer<glm::vec4>& points,
                                        const ColouriseSettings& settings) const {
  const Impl& c = *impl_;
  if (count > c.maxPoints || count > points.size())
    throw GpuError("Colouriser: " + std::to_string(count) + " points, built for " + std::to_string(c.maxPoints) +
                   " in a buffer of " + std::to_string(points.size()));
  if (!(settings.minRange >= 0.0f && settings.maxRange > settings.minRange && settings.depthTolerance >= 0.0f &&
        settings.rangeWeightScale > 0.0f && settings.neighbourhood >= 0 && settings.neighbourhood <= 8 &&
        settings.borderMargin >= 0 && settings.maxIncidenceDeg > 0.0f && settings.maxIncidenceDeg <= 90.0f))
    throw GpuError("Colouriser: invalid settings (ranges, tolerance >= 0, neighbourhood 0..8, margin >= 0, "
                   "incidence in (0, 90] degrees)");
  if (!settings.temperatureKernel.empty()) deblurKernelRadius(settings.temperatureKernel);  // throws when malformed
}

void Colouriser::recordVisible(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
                               const Eigen::Isometry3d& T_W_C, const ColouriseSettings& settings) {
  recordVisiblePass(stream, map, points, count, nullptr, T_W_C, settings);
}

void Colouriser::recordVisible(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, const GpuCount& count,
                               const Eigen::Isometry3d& T_W_C, const ColouriseSettings& settings) {
  if (!count.buffer) throw GpuError("Colouriser::recordVisible: a GPU count without its buffer");
  recordVisiblePass(stream, map, points, count.bound, &count, T_W_C, settings);
}

void Colouriser::recordVisiblePass(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points,
                                   std::size_t count, const GpuCount* gpuCount, const Eigen::Isometry3d& T_W_C,
                                   const ColouriseSettings& settings) {
  Impl& c = *impl_;
  checkPointsAndSettings(count, points, settings);
  c.lastDepth.reset();
  if (count == 0) return;
  const GpuCamera cam = gpuCameraAt(c.camera, T_W_C, settings);
  const bool imagePasses = recordDepthPass(stream, points, count, gpuCount, cam, settings);
  GpuVoxelMap::Impl& m = map.impl();
  c.lastDepth = Impl::DepthPass{&points, count, T_W_C, imagePasses, &map, m.deferredPass};
  stream.stage(settings.stagePrefix + "visible");
  ColouriseSettings listing = settings;
  listing.insertGeometry = false;  // the list kernel touches no voxel
  listing.requireNormal = false;   // every centroid is tested (their normals come after)
  m.recordAccumulate(stream, points, count, accumulateParams(m, cam, count, 0, listing, nullptr, imagePasses),
                     c.nearestDepth, nullptr, GpuVoxelMap::Impl::VisibleList::Listing, gpuCount);
}

bool Colouriser::recordDepthPass(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count,
                                 const GpuCount* gpuCount, const GpuCamera& cam, const ColouriseSettings& settings) {
  Impl& c = *impl_;
  const std::size_t pixels = std::size_t(c.camera.width) * std::size_t(c.camera.height);
  const auto n = static_cast<std::uint32_t>(count);
  stream.stage(settings.stagePrefix + "project");
  stream.update(c.gpuCamera, &cam, sizeof(cam));
  if (c.wholeImageDirty || c.pixelsListed > pixels / kClearListedShare) {
    stream.fill(c.nearestDepth, kEmptyDepthWord);
    c.pixelsListed = 0;
  } else if (c.pixelsListed > 0) {
    const auto listed = static_cast<std::uint32_t>(c.pixelsListed);
    stream.dispatch(c.clearPass, c.clearPass.groupsFor(listed), {&c.pixelOf, &c.nearestDepth}, listed);
  }
  // shaders/project_depth_nearest32.comp: Push. With a GPU count, `count` is its bound: the
  // pixels listed for the next clear are a superset, and the shader reads the count itself.
  struct DepthPush {
    std::uint32_t count, countWord;
  };
  if (gpuCount) {
    c.depthArgs.record(stream, *gpuCount->buffer, gpuCount->word, n, c.depthPass);
    c.depthArgs.dispatch(stream, c.depthPass,
                         {&points, &c.gpuCamera, &c.nearestDepth, &c.pixelOf, &c.depthArgs.buffer()},
                         DepthPush{n, IndirectCount::kCountWord});
  } else {
    stream.dispatch(c.depthPass, c.depthPass.groupsFor(n),
                    {&points, &c.gpuCamera, &c.nearestDepth, &c.pixelOf, &c.noCount}, DepthPush{n, 0xffffffffu});
  }
  c.pixelsListed = std::max(c.pixelsListed, count);
  c.wholeImageDirty = false;
  // The image passes take four pixels at a time: image widths that are a multiple of 4 and
  // windows of radius <= 4; elsewhere the window is found per point.
  const bool imagePassesFit = settings.neighbourhood > 0 && settings.neighbourhood <= 4 && c.camera.width % 4 == 0;
  const bool imagePasses = imagePassesFit && (settings.window == ColouriseSettings::Window::ImagePasses ||
                                              (settings.window == ColouriseSettings::Window::Auto && 2 * count >= pixels));
  if (imagePasses) {
    struct WindowPush {
      std::uint32_t width4, height, radius, columns;
    };
    const auto w4 = static_cast<std::uint32_t>(c.camera.width / 4), h = static_cast<std::uint32_t>(c.camera.height);
    const auto r = static_cast<std::uint32_t>(settings.neighbourhood);
    const std::uint32_t groups = c.window.groupsFor(pixels / 4);
    stream.stage(settings.stagePrefix + "depth window");
    stream.dispatch(c.window, groups, {&c.nearestDepth, &c.rowDepth}, WindowPush{w4, h, r, 0});
    stream.dispatch(c.window, groups, {&c.rowDepth, &c.nearestDepth}, WindowPush{w4, h, r, 1});
    c.wholeImageDirty = true;
  }
  return imagePasses;
}

}  // namespace thermomap::gpu
