#pragma once
// The test-only kernels (tests/gpu/shaders/*.comp): a shader library of their own, so the product
// embeds none of them. A test registers it with gpu::addShaderLibrary before it builds them.
#include <cstdint>

#include "gpu/kernel.hpp"
#include "shaders/embedded.hpp"

namespace thermomap::shaders {

const Library& testShaders();

}  // namespace thermomap::shaders

namespace thermomap::gpu::test_kernels {

// test_fill_index.comp: out[i] = scale * i + offset for i < count.
struct FillPush {
  std::uint32_t count;
  float scale, offset;
};
// test_scale.comp: out[i] = factor * in[i] for i < count.
struct ScalePush {
  std::uint32_t count;
  float factor;
};

inline KernelDesc fillDesc(std::uint32_t localSize = 64) {
  return {"test_fill_index", {Access::Write}, sizeof(FillPush), localSize, {}};
}
inline KernelDesc scaleDesc() { return {"test_scale", {Access::Read, Access::Write}, sizeof(ScalePush), 128, {}}; }

}  // namespace thermomap::gpu::test_kernels
