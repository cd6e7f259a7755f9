#version 460
// Empties the pixels the colouriser's last depth pass wrote (project_depth_nearest32.comp lists
// them per point) instead of filling the whole depth image: the points cover a fraction of it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer PixelOf { uint pixelOf[]; };
layout(std430, binding = 1) writeonly buffer Depth { uint nearestDepth[]; };
layout(push_constant) uniform Push { uint count; } pc;

const uint kEmptyDepth = 0xffffffffu;

void main() {
  uint count = pc.count;
  // Not-projected points are listed as all ones, outside the image like anything else left out.
  uint pixels = uint(nearestDepth.length());
  ItemRange iItems = itemRange(count);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    uint p = pixelOf[i];
    if (p < pixels) nearestDepth[p] = kEmptyDepth;
  }
}
