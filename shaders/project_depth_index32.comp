#version 460
// 32-bit fallback, pass 2 of 2: among the points at a pixel's nearest depth, the lowest index.
#extension GL_GOOGLE_include_directive : require
#include "project_depth.glsl"

layout(std430, binding = 2) buffer Depth { uint words[]; };  // [2p] index, [2p+1] depth bits

void main() {
  loadCamera();
  ItemRange iItems = itemRange(pc.count);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    float depth;
    uint pixel;
    if (projectIndex(i, depth, pixel) == kProjected &&
        words[2u * pixel + 1u] == floatBitsToUint(depth))
      atomicMin(words[2u * pixel], i);
  }
}
