#pragma once
// CPU reference of the depth-buffer projection (shaders/project_depth*.comp): the same float
// operations in the same order, so results match the GPU bit for bit. Multi-threaded on request
// (the benchmark's CPU path); the result does not depend on the thread count.
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>
#include <vector>

#include "gpu/depth_projector.hpp"
#include "gpu/gpu_types.hpp"

namespace thermomap::reference {

struct ProjectionResult {
  std::vector<gpu::DepthIndex> depth;  // width * height
  std::vector<glm::vec2> pixels;       // per point, NaN when dropped
  gpu::ProjectionCounts counts;
};

// Outcome codes as in shaders/camera.glsl.
enum class Outcome { Projected, Invalid, Behind, Beyond, Outside };
Outcome projectPoint(const gpu::GpuCamera& camera, const glm::vec4& point, glm::vec2& uv, float& depth,
                     std::uint32_t& pixel);

ProjectionResult projectDepth(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera,
                              unsigned threads = 1);

// The same work into caller-owned storage (no allocation): for the benchmark's CPU path.
void projectDepthInto(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera, unsigned threads,
                      std::vector<std::uint64_t>& depth, std::vector<glm::vec2>& pixels, gpu::ProjectionCounts& counts);

}  // namespace thermomap::reference
