#include "gpu/colouriser.hpp"

#include <cmath>

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/stream.hpp"
#include "gpu/voxel_map.hpp"
#include "voxel_map_impl.hpp"

namespace thermomap::gpu {

struct Colouriser::Impl {
  CameraModel camera;
  std::size_t maxPoints;
  DepthProjector depth;
};

Colouriser::Colouriser(Context& context, const CameraModel& camera, std::size_t maxPoints,
                       DepthProjector::AtomicPath path)
    : impl_(std::make_unique<Impl>(Impl{camera, maxPoints, DepthProjector(context, camera.width, camera.height,
                                                                           std::max<std::size_t>(maxPoints, 1), path)})) {
  camera.validate();
}

Colouriser::~Colouriser() = default;

const CameraModel& Colouriser::camera() const { return impl_->camera; }
const DepthProjector& Colouriser::depthPass() const { return impl_->depth; }

void Colouriser::record(Stream& stream, GpuVoxelMap& map, const Buffer<glm::vec4>& points, std::size_t count,
                        const Eigen::Isometry3d& T_W_C, const ColouriseImages& images, Nanoseconds stamp,
                        const ColouriseSettings& settings) {
  Impl& c = *impl_;
  if (count > c.maxPoints) throw GpuError("Colouriser: " + std::to_string(count) + " points, built for " +
                                          std::to_string(c.maxPoints));
  const std::size_t pixels = std::size_t(c.camera.width) * std::size_t(c.camera.height);
  const auto checkImage = [&](const RawBuffer* b, std::size_t elementBytes, const char* what) {
    if (b && b->bytes() < pixels * elementBytes)
      throw GpuError(std::string("Colouriser: ") + what + " image '" + b->label() + "' holds fewer than " +
                     std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) + " pixels");
  };
  checkImage(images.rgb, 4, "RGB");
  checkImage(images.temperature, 4, "temperature");
  checkImage(images.hotLabel, 4, "hot label");
  if (!(settings.minRange >= 0.0f && settings.maxRange > settings.minRange && settings.depthTolerance >= 0.0f &&
        settings.rangeWeightScale > 0.0f && settings.neighbourhood >= 0 && settings.neighbourhood <= 8 &&
        settings.borderMargin >= 0))
    throw GpuError("Colouriser: invalid settings (ranges, tolerance >= 0, neighbourhood 0..8, margin >= 0)");
  if (count == 0) return;
  const GpuCamera cam = toGpuCamera(c.camera, T_W_C.inverse(), 0.01f, std::max(settings.maxRange * 2.0f, 1.0f));
  c.depth.record(stream, points, count, cam);

  GpuVoxelMap::Impl& m = map.impl();
  m.reserve(stream, count);
  stream.stage("colourise");
  AccumulateParams p = m.baseParams(count, stamp);
  p.cam = cam;
  p.range = {settings.minRange, settings.maxRange, settings.depthTolerance, settings.rangeWeightScale};
  p.flags = {1u, images.rgb ? 1u : 0u, images.temperature ? 1u : 0u, images.hotLabel ? 1u : 0u};
  p.window.x = static_cast<std::uint32_t>(settings.neighbourhood);
  p.window.y = static_cast<std::uint32_t>(settings.borderMargin);
  p.table.y = settings.insertGeometry ? 1u : 0u;
  m.recordAccumulate(stream, points, count, p, c.depth.depthBufferGpu(), &images);
}

}  // namespace thermomap::gpu
