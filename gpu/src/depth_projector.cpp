#include "gpu/depth_projector.hpp"

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/stream.hpp"

namespace thermomap::gpu {

namespace {

struct ProjectPush {
  std::uint32_t count;
  std::uint32_t record;
};

KernelDesc projectKernel(const char* shader) {
  return {shader, {Access::Read, Access::Read, Access::ReadWrite, Access::Write, Access::ReadWrite},
          sizeof(ProjectPush), 256, {}};
}

}  // namespace

DepthProjector::DepthProjector(Context& context, int width, int height, std::size_t maxPoints, AtomicPath path)
    : width_(width),
      height_(height),
      maxPoints_(maxPoints),
      path_(path),
      camera_(context, 1, "projection camera"),
      depth_(context, static_cast<std::size_t>(std::max(width, 0)) * static_cast<std::size_t>(std::max(height, 0)),
             "depth buffer"),
      uv_(context, maxPoints, "projected pixels"),
      counters_(context, 5, "projection counters") {
  if (width <= 0 || height <= 0)
    throw GpuError("DepthProjector: image size " + std::to_string(width) + "x" + std::to_string(height) +
                   " must be positive");
  if (maxPoints > 0xffffffffull) throw GpuError("DepthProjector: more than 2^32-1 points per batch");
  const bool int64 = context.device().features.bufferInt64Atomics;
  if (path_ == AtomicPath::Auto) path_ = int64 ? AtomicPath::Int64 : AtomicPath::TwoPass32;
  if (path_ == AtomicPath::Int64 && !int64)
    throw GpuError("DepthProjector: 64-bit atomics requested but '" + context.device().name +
                   "' has no shaderBufferInt64Atomics (or it was disabled)");
  if (path_ == AtomicPath::Int64) {
    kernels_.emplace_back(context, projectKernel("project_depth_int64"));
  } else {
    kernels_.emplace_back(context, projectKernel("project_depth_min32"));
    kernels_.emplace_back(context, projectKernel("project_depth_index32"));
  }
}

void DepthProjector::record(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count,
                            const GpuCamera& camera) {
  if (count > maxPoints_ || count > points.size())
    throw GpuError("DepthProjector: " + std::to_string(count) + " points for buffers of " +
                   std::to_string(std::min(maxPoints_, points.size())));
  if (camera.size.x != static_cast<std::uint32_t>(width_) || camera.size.y != static_cast<std::uint32_t>(height_))
    throw GpuError("DepthProjector: camera is " + std::to_string(camera.size.x) + "x" + std::to_string(camera.size.y) +
                   ", depth buffer is " + std::to_string(width_) + "x" + std::to_string(height_));
  stream.stage("project");
  stream.update(camera_, &camera, sizeof(camera));
  stream.fill(depth_, kEmptyDepthWord);
  stream.fill(counters_, 0);
  const auto n = static_cast<std::uint32_t>(count);
  for (std::size_t pass = 0; pass < kernels_.size(); ++pass) {
    const Kernel& k = kernels_[pass];
    stream.dispatch(k, k.groupsFor(n), {&points, &camera_, &depth_, &uv_, &counters_},
                    ProjectPush{n, pass == 0 ? 1u : 0u});
  }
}

std::vector<DepthIndex> DepthProjector::depthBuffer() const { return depth_.download(); }

std::vector<glm::vec2> DepthProjector::pixels(std::size_t count) const {
  std::vector<glm::vec2> out(std::min(count, maxPoints_));
  uv_.download(std::span<glm::vec2>(out));
  return out;
}

ProjectionCounts DepthProjector::counts() const {
  const auto c = counters_.download();
  return {c[0], c[1], c[2], c[3], c[4]};
}

}  // namespace thermomap::gpu
