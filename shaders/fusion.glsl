// Shared declarations of the thermal-visible fusion kernels (shaders/fusion_*.comp), mirrored on
// the host by gpu::GpuFusionParams / GpuRegion / GpuThreshold (gpu/src/fusion_types.hpp).
#ifndef THERMOMAP_FUSION_GLSL
#define THERMOMAP_FUSION_GLSL
#include "camera.glsl"

struct FusionParams {
  GpuCamera visible;   // intrinsics, distortion and size of the visible camera (T_C_W unused)
  GpuCamera thermal;   // the same for the thermal camera
  mat4 T_T_V;          // visible camera frame -> thermal camera frame
  vec4 radiometric;    // linear: gain offset - - | planck: R1 R2 B F
  vec4 radiometric2;   // planck: O emissivity reflected_signal -
  vec4 threshold;      // k alpha fixed_min fixed_max
  vec4 percentiles;    // p_low p_high - -
  vec4 blend;          // w_hot w_base w_global scene_depth
  uvec4 mode;          // radiometric model, range mode (0 fixed, 1 percentile), weight mode (0 global, 1 per pixel), warp (0 identity, 1 geometric)
  uvec4 sizes;         // min_region_area max_regions histogram_bins visible_format
};

const uint kRadiometricIdentity = 0u;
const uint kRadiometricLinear = 1u;
const uint kRadiometricPlanck = 2u;

const uint kNoLabel = 0xffffffffu;
const uint kOverflow = 0xfffffffeu;  // region_of of a root whose component found no free slot

// Threshold state, one per fusion instance (persists across frames).
struct Threshold {
  float mu;
  float sigma;
  float t_min;
  float t_max;
  float t_adaptive;           // this frame's raw value
  float t_adaptive_smoothed;  // after temporal smoothing: the value the mask uses
  uint valid_pixels;
  uint region_count;          // regions kept after the area filter
  uint region_overflow;       // components beyond max_regions (not labelled)
  uint raw_regions;           // slots taken while labelling; components before the area filter after finalize
  uint slots;  // region slots in use (some may have lost a race and stay empty)
  uint hot_pixels;  // entries in the hot pixel list
};

// Zero-initialised by a buffer fill each frame, so the minima are kept inverted (~min_x as a
// maximum).
struct Region {
  uint area;
  uint inv_min_x;
  uint inv_min_y;
  uint max_x;
  uint max_y;
  uint sum_x_lo;
  uint sum_x_hi;
  uint sum_y_lo;
  uint sum_y_hi;
  uint sum_t_lo;  // sum of (T + 273.15) in millikelvin
  uint sum_t_hi;
  uint max_t_key; // order-preserving key of the largest temperature
  uint id;        // 1-based id after the area filter, 0 when dropped
  uint root;  // pixel index of the component's root (its smallest pixel index)
  uint pad1;
  uint pad2;
};

uint packRgba(vec3 c) {
  uvec3 u = uvec3(clamp(roundEven(c), vec3(0.0), vec3(255.0)));
  return u.r | (u.g << 8) | (u.b << 16) | (255u << 24);
}
vec3 unpackRgb(uint p) { return vec3(float(p & 255u), float((p >> 8) & 255u), float((p >> 16) & 255u)); }

// The paper's blend of one pixel, I_fused = w I_thermal + (1 - w) I_visible, where I_thermal is
// the colour map's entry (packed RGBA8) at colourLevel of the smoothed normalised temperature.
uint colourLevel(float s) { return uint(roundEven(clamp(s, 0.0, 1.0) * 255.0)); }
uint blendPixel(uint visible, uint thermal, float w) {
  precise float wv = 1.0 - w;
  precise vec3 c = unpackRgb(thermal) * w + unpackRgb(visible) * wv;
  return packRgba(c);
}

// Float <-> uint key whose unsigned order is the float order (for atomicMax on signed values).
uint orderedKey(float f) {
  uint b = floatBitsToUint(f);
  return (b & 0x80000000u) != 0u ? ~b : (b | 0x80000000u);
}

// 64-bit unsigned accumulation from two 32-bit atomics (a macro: atomics need the buffer member
// itself). The carry is derived from the returned old value, so the final sum is exact and
// independent of thread order.
#define ATOMIC_ADD64(lo, hi, value)                      \
  {                                                      \
    uint v_ = (value);                                   \
    uint old_ = atomicAdd(lo, v_);                       \
    if (old_ > 0xffffffffu - v_) atomicAdd(hi, 1u);      \
  }

// OpenCV's remap INTER_LINEAR: the source position is rounded to 1/32 pixel (INTER_TAB_SIZE),
// then the four taps are weighted by products of the 1-D weights. The registration maps hold
// these quantised positions; kNoPosition marks "no source".
const int kNoPosition = -2147483647 - 1;
ivec2 quantisePosition(vec2 pos) { return ivec2(roundEven(pos * 32.0)); }

// Packed map entries, one uint per pixel so that the register stage loads four pixels' entries
// with one uvec4 load. Positions are first clamped to [-2, size + 1] pixels: beyond that every tap
// lies outside the image either way, so the clamp changes no result. Thermal map: absolute,
// 16 bits per axis offset by 2 pixels (sizes up to 2044). (The visible undistortion has no map:
// fusion_visible.glsl computes it where it samples.)
const uint kNoPacked = 0xffffffffu;
ivec2 clampPosition(ivec2 q, uvec2 size) { return clamp(q, ivec2(-64), ivec2(size + 1u) * 32); }
uint packAbsolute(ivec2 q, uvec2 size) {
  uvec2 u = uvec2(clampPosition(q, size) + 64);
  return u.x | (u.y << 16);
}
ivec2 unpackAbsolute(uint w) { return ivec2(int(w & 0xffffu), int(w >> 16)) - 64; }

// Output pixel p0 + i of a quad starting at (x, y): the quad may run into the next row.
uvec2 quadPixel(uint x, uint y, uint i, uint width) {
  uvec2 pixel = uvec2(x + i, y);
  while (pixel.x >= width) {
    pixel.x -= width;
    ++pixel.y;
  }
  return pixel;
}

void bilinearTaps(ivec2 q, out ivec2 base, out vec4 w) {
  base = q >> 5;
  vec2 f = vec2(q & 31) / 32.0;
  precise float ax = 1.0 - f.x, ay = 1.0 - f.y;
  precise float w00 = ay * ax, w01 = ay * f.x, w10 = f.y * ax, w11 = f.y * f.x;
  w = vec4(w00, w01, w10, w11);
}

#endif
