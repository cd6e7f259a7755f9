#pragma once
// Host mirrors of the structs in shaders/fusion.glsl (std430).
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>

#include "gpu/gpu_types.hpp"

namespace thermomap::gpu {

struct GpuFusionParams {
  GpuCamera visible;
  GpuCamera thermal;  // T_C_W holds T_T_V
  glm::mat4 T_T_V;
  glm::vec4 radiometric;
  glm::vec4 radiometric2;
  glm::vec4 threshold;    // k alpha fixed_min fixed_max
  glm::vec4 percentiles;  // p_low p_high
  glm::vec4 blend;        // w_hot w_base w_global scene_depth
  glm::uvec4 mode;        // radiometric, range mode, weight mode, warp
  glm::uvec4 sizes;       // min_region_area max_regions histogram_bins visible_format
};
static_assert(sizeof(GpuFusionParams) == 128 * 2 + 64 + 16 * 7);
static_assert(offsetof(GpuFusionParams, T_T_V) == 256);
static_assert(offsetof(GpuFusionParams, mode) == 400);

struct GpuThreshold {
  float mu, sigma, tMin, tMax, tAdaptive, tAdaptiveSmoothed;
  std::uint32_t validPixels, regionCount, regionOverflow, rawRegions, slots, hotPixels;
};
static_assert(sizeof(GpuThreshold) == 48);

struct GpuRegion {
  std::uint32_t area, invMinX, invMinY, maxX, maxY;
  std::uint32_t sumXLo, sumXHi, sumYLo, sumYHi, sumTLo, sumTHi;
  std::uint32_t maxTKey, id, root, pad1, pad2;
};
static_assert(sizeof(GpuRegion) == 64);

inline constexpr std::uint32_t kHistogramBins = 1024;
inline constexpr std::uint32_t kNoLabel = 0xffffffffu;

}  // namespace thermomap::gpu
