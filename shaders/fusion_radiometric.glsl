// Fusion stage 1 (fusion_radiometric.comp, fusion_radiometric_subgroup.comp): thermal counts (8
// or 16 bit) to degrees C in the thermal grid. Identity keeps the count (display units); linear is
// gain * count + offset; Planck inverts S = R1 / (R2 (exp(B / T) - F)) - O after removing the
// reflected signal with the emissivity. A count that the model cannot invert becomes NaN (an
// invalid pixel), as does a result outside [-273.15, 1e6] C (below absolute zero, or beyond what
// the region statistics sum exactly, Inf included): every later statistic skips it. With kMoments
// (mapping mode, whose threshold statistics are those of this grid)
// each work group also writes the Moments partial of what it converted (moments_group.glsl).
#include "fusion.glsl"
#include "moments.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Raw { uint raw[]; };
layout(std430, binding = 2) writeonly buffer Temperature { float temperature[]; };
layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint stride;  // bytes per row
  uint bytes_per_pixel;
} pc;

layout(std430, binding = 3) writeonly buffer Temperature4 { vec4 temperature4[]; };  // the same buffer
#define MOMENT_PARTIALS_BINDING 4
#include "moments_group.glsl"
layout(constant_id = 1) const bool kMoments = false;

uint byteAt(uint i) { return (raw[i >> 2] >> ((i & 3u) * 8u)) & 255u; }

// The model and its constants, read once per invocation (a write to the output could alias the
// parameter buffer as far as the compiler knows, so reads inside the loop would repeat per pixel).
struct Model {
  uint kind;
  vec4 a;  // linear: gain, offset; Planck: R1, R2, B, F
  vec4 b;  // Planck: O, emissivity, reflected signal
};

// The valid temperatures (gpu/include/gpu/thermal_fusion.hpp kMinValidC, kMaxValidC).
const float kMinValidC = -273.15;
const float kMaxValidC = 1.0e6;

float modelCelsius(uint count, Model m) {
  float s = float(count);
  if (m.kind == kRadiometricLinear) {
    precise float lin = m.a.x * s + m.a.y;
    return lin;
  }
  if (m.kind == kRadiometricPlanck) {
    float R1 = m.a.x, R2 = m.a.y, B = m.a.z, F = m.a.w;
    float O = m.b.x, e = m.b.y, reflected = m.b.z;
    float object = (s - (1.0 - e) * reflected) / e;
    float arg = R1 / (R2 * (object + O)) + F;
    return (object + O > 0.0 && arg > 1.0) ? B / log(arg) - 273.15 : kNaN;
  }
  return s;
}

// The bit test first: a compiler may take comparisons with NaN as false or true alike.
float toCelsius(uint count, Model m) {
  float t = modelCelsius(count, m);
  return isFiniteBits(t) && t >= kMinValidC && t <= kMaxValidC ? t : kNaN;
}

void main() {
  Model m = Model(params.mode.x, params.radiometric, params.radiometric2);
  Moments moments = emptyMoments();
  // 16-bit rows whose stride and width allow it: four pixels from two words, one 16-byte store.
  if (pc.bytes_per_pixel == 2u && (pc.stride & 7u) == 0u && (pc.width & 3u) == 0u) {
    uint quadsPerRow = pc.width / 4u, strideWords = pc.stride / 4u;
    uint total = quadsPerRow * pc.height;
    ItemRange qItems = itemRange(total);
    for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
      uint y = q / quadsPerRow, x0 = (q - y * quadsPerRow) * 4u;
      uint w = y * strideWords + x0 / 2u;
      uint a = raw[w], b = raw[w + 1u];
      vec4 t = vec4(toCelsius(a & 0xffffu, m), toCelsius(a >> 16, m), toCelsius(b & 0xffffu, m), toCelsius(b >> 16, m));
      temperature4[q] = t;
      if (kMoments) addQuad(moments, t, 4u * q, 4u * total);
    }
  } else {
    uint total = pc.width * pc.height;
    ItemRange pItems = itemRange(total);
    for (uint p = pItems.first; p < pItems.end; p += pItems.step) {
      uint y = p / pc.width, x = p - y * pc.width;
      uint b = y * pc.stride + x * pc.bytes_per_pixel;
      uint count = pc.bytes_per_pixel == 2u ? (byteAt(b) | (byteAt(b + 1u) << 8)) : byteAt(b);
      float t = toCelsius(count, m);
      temperature[p] = t;
      if (kMoments && isFiniteBits(t)) addValue(moments, t);
    }
  }
  if (kMoments) writeGroupMoments(moments);
}
