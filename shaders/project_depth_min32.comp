#version 460
// 32-bit fallback, pass 1 of 2: nearest depth per pixel (positive floats order like their bits).
#extension GL_GOOGLE_include_directive : require
#include "project_depth.glsl"

layout(std430, binding = 2) buffer Depth { uint words[]; };  // [2p] index, [2p+1] depth bits

void main() {
  beginCounts();
  ItemRange iItems = itemRange(pc.count);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    float depth;
    uint pixel;
    if (projectIndex(i, depth, pixel) == kProjected)
      atomicMin(words[2u * pixel + 1u], floatBitsToUint(depth));
  }
  endCounts();
}
