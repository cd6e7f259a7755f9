#version 460
// 32-bit fallback, pass 2 of 2: the lowest colour word among the splats at the nearest depth.
#extension GL_GOOGLE_include_directive : require
#include "splat.glsl"

layout(std430, binding = 2) buffer Frame { uint words[]; };

void main() {
  loadSplatParams();
  ItemRange iItems = itemRange(g_s.info.z);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step)
    FOR_EACH_COVERED_PIXEL(i, {
      if (words[2u * pixel + 1u] == floatBitsToUint(depth)) atomicMin(words[2u * pixel], colour);
    })
}
