#version 460
// Fusion stage 5c: per region area, bounding box, centroid sums and temperature sum and maximum,
// all in integers (exact, independent of thread order).
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Labels { uint labels[]; };
layout(std430, binding = 2) readonly buffer RegionOf { uint region_of[]; };
layout(std430, binding = 3) buffer Regions { Region regions[]; };
layout(std430, binding = 4) readonly buffer T { float t[]; };

void main() {
  uint w = params.visible.size.x;
  uint total = w * params.visible.size.y;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    uint root = labels[p];
    if (root == kNoLabel) continue;
    uint r = region_of[root];
    if (r == kNoLabel) continue;
    uint y = p / w, x = p - y * w;
    float v = t[p];  // hot pixels are valid
    uint mk = uint(max(roundEven((v + 273.15) * 1000.0), 0.0));
    atomicAdd(regions[r].area, 1u);
    atomicMin(regions[r].min_x, x);
    atomicMin(regions[r].min_y, y);
    atomicMax(regions[r].max_x, x);
    atomicMax(regions[r].max_y, y);
    ATOMIC_ADD64(regions[r].sum_x_lo, regions[r].sum_x_hi, x);
    ATOMIC_ADD64(regions[r].sum_y_lo, regions[r].sum_y_hi, y);
    ATOMIC_ADD64(regions[r].sum_t_lo, regions[r].sum_t_hi, mk);
    atomicMax(regions[r].max_t_key, orderedKey(v));
  }
}
