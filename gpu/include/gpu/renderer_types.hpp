#pragma once
// Host mirror of shaders/splat.glsl: SplatParams (std430), shared with the CPU reference.
#include <cstddef>
#include <glm/glm.hpp>

#include "gpu/renderer.hpp"

namespace thermomap::gpu {

struct SplatParams {
  glm::mat4 T_V_W;
  glm::vec4 proj;   // focal cx cy orthographic
  glm::vec4 splat;  // size (m), max radius (px), near, edl
  glm::uvec4 info;  // width height count sections
  glm::vec4 sections[4];
  glm::uvec4 background;
};
static_assert(sizeof(SplatParams) == 192);
static_assert(offsetof(SplatParams, proj) == 64);
static_assert(offsetof(SplatParams, splat) == 80);
static_assert(offsetof(SplatParams, info) == 96);
static_assert(offsetof(SplatParams, sections) == 112);
static_assert(offsetof(SplatParams, background) == 176);

SplatParams toSplatParams(const RenderView& view, std::size_t count);

}  // namespace thermomap::gpu
