#pragma once
// Projects points (float4, world frame) into a camera and keeps, per pixel, the nearest depth and
// the index of that point: a 64-bit atomicMin of depth|index where the device has
// shaderBufferInt64Atomics, a 32-bit two-pass fallback (nearest depth, then lowest index at that
// depth) where it does not. Both give the same buffer bit for bit. Also writes every point's
// pixel position (NaN when dropped) and counts what was dropped and why.
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>
#include <memory>
#include <vector>

#include "gpu/buffer.hpp"
#include "gpu/gpu_types.hpp"
#include "gpu/kernel.hpp"

namespace thermomap::gpu {

class Stream;

struct ProjectionCounts {
  std::uint32_t projected = 0;
  std::uint32_t invalid = 0;  // non-finite coordinates
  std::uint32_t behind = 0;   // z <= near
  std::uint32_t beyond = 0;   // z > far
  std::uint32_t outside = 0;  // outside the image or the valid field of view
};

class DepthProjector {
 public:
  enum class AtomicPath { Auto, Int64, TwoPass32 };

  // Buffers for images of width x height and up to maxPoints points.
  DepthProjector(Context& context, int width, int height, std::size_t maxPoints, AtomicPath path = AtomicPath::Auto);

  AtomicPath path() const { return path_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // Records the projection of points[0, count) into `stream` (stage "project").
  void record(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count, const GpuCamera& camera);

  // Results of the last completed submission.
  std::vector<DepthIndex> depthBuffer() const;
  std::vector<glm::vec2> pixels(std::size_t count) const;
  ProjectionCounts counts() const;

  const Buffer<DepthIndex>& depthBufferGpu() const { return depth_; }
  const Buffer<glm::vec2>& pixelsGpu() const { return uv_; }

 private:
  int width_, height_;
  std::size_t maxPoints_;
  AtomicPath path_;
  Buffer<GpuCamera> camera_;
  Buffer<DepthIndex> depth_;
  Buffer<glm::vec2> uv_;
  Buffer<std::uint32_t> counters_;
  std::vector<Kernel> kernels_;  // Int64: one; TwoPass32: min depth, then min index
};

}  // namespace thermomap::gpu
