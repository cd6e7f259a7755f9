#pragma once
// CPU reference of the splatting renderer (shaders/splat*.comp): the same float operations in
// the same order, the per-pixel minimum of (depth bits << 32 | colour), then the resolve pass
// with its eye-dome lighting. Matches the GPU bit for bit without eye-dome lighting; with it
// within 1 per channel (the GPU's log and exp are not the C library's).
#include <cstdint>
#include <glm/vec4.hpp>
#include <vector>

#include "gpu/renderer.hpp"

namespace thermomap::reference {

std::vector<std::uint32_t> renderSplats(const std::vector<glm::vec4>& points, const gpu::RenderView& view);

}  // namespace thermomap::reference
