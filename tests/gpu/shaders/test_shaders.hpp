#pragma once
// The test-only kernels (tests/gpu/shaders/*.comp): a shader library of their own, so the product
// embeds none of them. A test registers it with gpu::addShaderLibrary before it builds them.
#include "shaders/embedded.hpp"

namespace thermomap::shaders {

const Library& testShaders();

}  // namespace thermomap::shaders
