#version 460
// Fusion stage 1: thermal counts (8 or 16 bit) to degrees C in the thermal grid. Identity keeps
// the count (display units); linear is gain * count + offset; Planck inverts
// S = R1 / (R2 (exp(B / T) - F)) - O after removing the reflected signal with the emissivity.
// A count that the model cannot invert becomes NaN (an invalid pixel).
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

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

uint byteAt(uint i) { return (raw[i >> 2] >> ((i & 3u) * 8u)) & 255u; }

float toCelsius(uint count) {
  float s = float(count);
  uint model = params.mode.x;
  if (model == kRadiometricLinear) {
    precise float lin = params.radiometric.x * s + params.radiometric.y;
    return lin;
  }
  if (model == kRadiometricPlanck) {
    float R1 = params.radiometric.x, R2 = params.radiometric.y, B = params.radiometric.z, F = params.radiometric.w;
    float O = params.radiometric2.x, e = params.radiometric2.y, reflected = params.radiometric2.z;
    float object = (s - (1.0 - e) * reflected) / e;
    float arg = R1 / (R2 * (object + O)) + F;
    return (object + O > 0.0 && arg > 1.0) ? B / log(arg) - 273.15 : kNaN;
  }
  return s;
}

void main() {
  // 16-bit rows whose stride and width allow it: four pixels from two words, one 16-byte store.
  if (pc.bytes_per_pixel == 2u && (pc.stride & 7u) == 0u && (pc.width & 3u) == 0u) {
    uint quadsPerRow = pc.width / 4u, strideWords = pc.stride / 4u;
    uint total = quadsPerRow * pc.height;
    for (uint q = gl_GlobalInvocationID.x; q < total; q += gridStride()) {
      uint y = q / quadsPerRow, x0 = (q - y * quadsPerRow) * 4u;
      uint w = y * strideWords + x0 / 2u;
      uint a = raw[w], b = raw[w + 1u];
      temperature4[q] = vec4(toCelsius(a & 0xffffu), toCelsius(a >> 16), toCelsius(b & 0xffffu), toCelsius(b >> 16));
    }
    return;
  }
  uint total = pc.width * pc.height;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    uint y = p / pc.width, x = p - y * pc.width;
    uint b = y * pc.stride + x * pc.bytes_per_pixel;
    uint count = pc.bytes_per_pixel == 2u ? (byteAt(b) | (byteAt(b + 1u) << 8)) : byteAt(b);
    temperature[p] = toCelsius(count);
  }
}
