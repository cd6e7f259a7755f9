// Fusion stage 2b (fusion_register.comp, fusion_register_subgroup.comp): registration into the
// undistorted visible grid through the packed maps. RGB: bilinear with a black border (as
// cv::undistort). Temperature: bilinear; invalid (NaN) where a tap with weight lies outside the
// thermal image or is itself invalid. The identity warp (already registered images) copies both.
// Four consecutive pixels per invocation: the maps are read and the results written with one
// 16-byte access each (on CPU devices every access is a loop over the lanes, so fewer, wider
// accesses are what counts). The visible-grid buffers hold a multiple of 4 pixels. Each work
// group also writes the Moments partial of the temperatures it registered (moments_group.glsl):
// the threshold statistics without a pass that reads them back.
#include "fusion.glsl"
#include "moments.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
// The gathered images as texel buffers (gpu/kernel.hpp, Access::ReadTexels).
layout(binding = 1) uniform usamplerBuffer rgbaTexels;
layout(binding = 2) uniform usamplerBuffer thermalTexels;
uint rgbaAt(uint i) { return texelFetch(rgbaTexels, int(i)).x; }
float thermalAt(uint i) { return uintBitsToFloat(texelFetch(thermalTexels, int(i)).x); }
layout(std430, binding = 3) readonly buffer RgbMap { uvec4 rgb_map[]; };
layout(std430, binding = 4) readonly buffer ThermalMap { uvec4 t_map[]; };
layout(std430, binding = 5) writeonly buffer RgbOut { uvec4 rgb_out[]; };
layout(std430, binding = 6) writeonly buffer TOut { vec4 t_out[]; };
#define MOMENT_PARTIALS_BINDING 7
#include "moments_group.glsl"

vec3 tapRgb(ivec2 q, uvec2 size) {
  if (q.x < 0 || q.y < 0 || q.x >= int(size.x) || q.y >= int(size.y)) return vec3(0.0);
  return unpackRgb(rgbaAt(uint(q.y) * size.x + uint(q.x)));
}

// Replicated border for the value; validity requires every tap with a non-zero weight inside.
float tapT(ivec2 q, uvec2 size, float w, inout bool valid) {
  bool inside = q.x >= 0 && q.y >= 0 && q.x < int(size.x) && q.y < int(size.y);
  ivec2 c = clamp(q, ivec2(0), ivec2(size) - 1);
  float v = thermalAt(uint(c.y) * size.x + uint(c.x));
  if (w != 0.0 && (!inside || !isFiniteBits(v))) valid = false;
  return isFiniteBits(v) ? v : 0.0;
}

uint registerRgb(uint packed, uvec2 pixel, uvec2 vsize) {
  ivec2 base;
  vec4 w;
  bilinearTaps(unpackRelative(packed, pixel), base, w);
  precise vec3 c = tapRgb(base, vsize) * w.x + tapRgb(base + ivec2(1, 0), vsize) * w.y +
                   tapRgb(base + ivec2(0, 1), vsize) * w.z + tapRgb(base + ivec2(1, 1), vsize) * w.w;
  return packRgba(c);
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

// Output pixel p0 + i of a quad starting at (x, y): the quad may run into the next row.
uvec2 quadPixel(uint x, uint y, uint i, uint width) {
  uvec2 pixel = uvec2(x + i, y);
  while (pixel.x >= width) {
    pixel.x -= width;
    ++pixel.y;
  }
  return pixel;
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
    uvec4 rgb = uvec4(0u);
    vec4 t = vec4(kNaN);
    if (identity) {
      // Already registered: a copy (the tail quad of an odd-sized image reads only real pixels).
      uint last = total - 1u;
      rgb = uvec4(rgbaAt(p0), rgbaAt(min(p0 + 1u, last)), rgbaAt(min(p0 + 2u, last)), rgbaAt(min(p0 + 3u, last)));
      t = vec4(thermalAt(p0), thermalAt(min(p0 + 1u, last)), thermalAt(min(p0 + 2u, last)), thermalAt(min(p0 + 3u, last)));
      t = mix(vec4(kNaN), t, bvec4(isFiniteBits(t.x), isFiniteBits(t.y), isFiniteBits(t.z), isFiniteBits(t.w)));
    } else {
      // Components written out (no dynamic vector indexing); tail pixels beyond the image are
      // padding whose values nobody reads.
      uvec4 rm = rgb_map[q], tm = t_map[q];
      uint y = p0 / vsize.x, x = p0 - y * vsize.x;
      rgb.x = registerRgb(rm.x, uvec2(x, y), vsize);
      rgb.y = registerRgb(rm.y, quadPixel(x, y, 1u, vsize.x), vsize);
      rgb.z = registerRgb(rm.z, quadPixel(x, y, 2u, vsize.x), vsize);
      rgb.w = registerRgb(rm.w, quadPixel(x, y, 3u, vsize.x), vsize);
      t = vec4(registerT(tm.x, tsize), registerT(tm.y, tsize), registerT(tm.z, tsize), registerT(tm.w, tsize));
    }
    rgb_out[q] = rgb;
    t_out[q] = t;
    addQuad(moments, t, p0, total);
  }
  writeGroupMoments(moments);
}
