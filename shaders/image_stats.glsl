// First pass of the image statistics: each work group reduces a contiguous share of the valid
// (finite) pixels of a float image into one Moments partial. The two variants differ only in how
// the threads of a group are combined (reduceGroup, defined by the including shader).
#include "moments.glsl"

layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Image { float pixels[]; };
layout(std430, binding = 1) writeonly buffer Partials { Moments partials[]; };

layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint row_stride;  // in floats
} pc;

shared Moments s_moments[gl_WorkGroupSize.x];

Moments reduceGroup(Moments mine);

void main() {
  Moments m = emptyMoments();
  uint total = pc.width * pc.height;
  ItemRange iItems = itemRange(total);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    uint y = i / pc.width;
    float v = pixels[y * pc.row_stride + (i - y * pc.width)];
    if (isFiniteBits(v)) addValue(m, v);
  }
  Moments group = reduceGroup(m);
  if (gl_LocalInvocationIndex == 0u) partials[gl_WorkGroupID.x] = group;
}
