#version 460
// The colouriser's depth pass: per pixel the nearest depth (float bits; positive floats order like
// their bits, all ones = empty), by a 32-bit atomicMin that only runs when a plain read says it
// could win. The visibility test needs no point index, so 32-bit atomics serve every device and
// the buffer is half the size of DepthProjector's depth|index words.
#extension GL_GOOGLE_include_directive : require
#include "camera.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Camera { GpuCamera cam; };
layout(std430, binding = 2) buffer Depth { uint nearestDepth[]; };
// Each point's pixel (kNoPixel: not projected), so that the next pass empties only these
// (project_depth_clear.comp).
layout(std430, binding = 3) writeonly buffer PixelOf { uint pixelOf[]; };
const uint kNoPixel = 0xffffffffu;
// A count left on the GPU by an earlier kernel (gpu::GpuCount), at word pc.countWord; kNoWord:
// the count is pc.count alone.
layout(std430, binding = 4) readonly buffer ItemCount { uint itemCount[]; };
const uint kNoWord = 0xffffffffu;
layout(push_constant) uniform Push {
  uint count;  // the points, or with a GPU count its bound
  uint countWord;
} pc;

void main() {
  GpuCamera c = cam;  // read once: read per point, CPU drivers load its 128 bytes lane by lane
  uint n = pc.countWord == kNoWord ? pc.count : min(pc.count, itemCount[pc.countWord]);
  ItemRange iItems = itemRange(n);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    vec2 uv;
    float depth;
    uint pixel;
    if (projectPoint(c, points[i].xyz, uv, depth, pixel) != kProjected) {
      pixelOf[i] = kNoPixel;
      continue;
    }
    pixelOf[i] = pixel;
    uint bits = floatBitsToUint(depth);
    if (bits < nearestDepth[pixel]) atomicMin(nearestDepth[pixel], bits);
  }
}
