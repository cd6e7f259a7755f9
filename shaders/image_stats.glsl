// First pass of the image statistics: each work group reduces a contiguous share of the valid
// (finite) pixels of a float image into one Moments partial (moments_group.glsl; the two
// variants differ only in how the threads of a group are combined).
#include "moments.glsl"

layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Image { float pixels[]; };
#define MOMENT_PARTIALS_BINDING 1
#include "moments_group.glsl"

layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint row_stride;  // in floats
} pc;

void main() {
  Moments m = emptyMoments();
  uint total = pc.width * pc.height;
  ItemRange iItems = itemRange(total);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    uint y = i / pc.width;
    float v = pixels[y * pc.row_stride + (i - y * pc.width)];
    if (isFiniteBits(v)) addValue(m, v);
  }
  writeGroupMoments(m);
}
