#version 460
// The undistorted visible image (fusion_visible.glsl), four pixels per invocation, for
// ThermalFusion::visibleUndistorted(): run on request, not per frame.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
#define VISIBLE_TEXELS_BINDING 1
#include "fusion_visible.glsl"
layout(std430, binding = 2) writeonly buffer Out { uvec4 rgb_out[]; };

void main() {
  uvec2 vsize = params.visible.size.xy;
  uint total = vsize.x * vsize.y;
  bool geometric = params.mode.w != 0u;
  loadVisibleLens();
  ItemRange qItems = itemRange((total + 3u) / 4u);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    rgb_out[q] = visibleUndistortedQuad(4u * q, vsize, geometric);
  }
}
