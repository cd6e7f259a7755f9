// Fusion stage 2b (fusion_register.comp, fusion_register_subgroup.comp): the thermal image
// registered into the undistorted visible grid through the packed map: bilinear; invalid (NaN)
// where a tap with weight lies outside the thermal image or is itself invalid. The identity warp
// (already registered images) copies it. The visible image is not registered here: the passes
// that need it sample it where they use it (fusion_visible.glsl).
// Four consecutive pixels per invocation: the map is read and the result written with one
// 16-byte access each (on CPU devices every access is a loop over the lanes, so fewer, wider
// accesses are what counts). The visible-grid buffers hold a multiple of 4 pixels. Each work
// group also writes the Moments partial of the temperatures it registered (moments_group.glsl):
// the threshold statistics without a pass that reads them back.
#include "fusion.glsl"
#include "moments.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
// The gathered image as a texel buffer (gpu/kernel.hpp, Access::ReadTexels).
layout(binding = 1) uniform usamplerBuffer thermalTexels;
float thermalAt(uint i) { return uintBitsToFloat(texelFetch(thermalTexels, int(i)).x); }
layout(std430, binding = 2) readonly buffer ThermalMap { uvec4 t_map[]; };
layout(std430, binding = 3) writeonly buffer TOut { vec4 t_out[]; };
#define MOMENT_PARTIALS_BINDING 4
#include "moments_group.glsl"

// Replicated border for the value; validity requires every tap with a non-zero weight inside.
float tapT(ivec2 q, uvec2 size, float w, inout bool valid) {
  bool inside = q.x >= 0 && q.y >= 0 && q.x < int(size.x) && q.y < int(size.y);
  ivec2 c = clamp(q, ivec2(0), ivec2(size) - 1);
  float v = thermalAt(uint(c.y) * size.x + uint(c.x));
  if (w != 0.0 && (!inside || !isFiniteBits(v))) valid = false;
  return isFiniteBits(v) ? v : 0.0;
}

float registerT(uint packed, uvec2 tsize) {
  if (packed == kNoPacked) return kNaN;
  ivec2 base;
  vec4 w;
  bilinearTaps(unpackAbsolute(packed), base, w);
  bool valid = true;
  precise float tv = tapT(base, tsize, w.x, valid) * w.x + tapT(base + ivec2(1, 0), tsize, w.y, valid) * w.y +
                     tapT(base + ivec2(0, 1), tsize, w.z, valid) * w.z + tapT(base + ivec2(1, 1), tsize, w.w, valid) * w.w;
  return valid ? tv : kNaN;
}

void main() {
  uvec2 vsize = params.visible.size.xy;
  uvec2 tsize = params.thermal.size.xy;
  uint total = vsize.x * vsize.y;
  uint quads = (total + 3u) / 4u;
  bool identity = params.mode.w == 0u;  // read once: the stores could alias params for the compiler
  Moments moments = emptyMoments();
  ItemRange qItems = itemRange(quads);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    uint p0 = 4u * q;
    vec4 t = vec4(kNaN);
    if (identity) {
      // Already registered: a copy (the tail quad of an odd-sized image reads only real pixels).
      uint last = total - 1u;
      t = vec4(thermalAt(p0), thermalAt(min(p0 + 1u, last)), thermalAt(min(p0 + 2u, last)), thermalAt(min(p0 + 3u, last)));
      t = mix(vec4(kNaN), t, bvec4(isFiniteBits(t.x), isFiniteBits(t.y), isFiniteBits(t.z), isFiniteBits(t.w)));
    } else {
      // Components written out (no dynamic vector indexing); tail pixels beyond the image are
      // padding whose values nobody reads.
      uvec4 tm = t_map[q];
      t = vec4(registerT(tm.x, tsize), registerT(tm.y, tsize), registerT(tm.z, tsize), registerT(tm.w, tsize));
    }
    t_out[q] = t;
    addQuad(moments, t, p0, total);
  }
  writeGroupMoments(moments);
}
