// Accumulates points (world frame) into the voxel map; with a camera, also colours the points
// the camera sees. Body of voxel_accumulate_int64.comp / voxel_accumulate_32.comp; the CPU
// reference is tests/reference/voxel_map.cpp (same arithmetic, same order: keep them in step).
//
// Per point: voxel key -> slot; count and centroid offsets (1/1024 of the voxel edge); first/last
// time (geometry can be switched off: then only visible points touch the map). With a camera (flags.x): project (camera.glsl), keep it when its range is within
// [minRange, maxRange], its pixel at least `margin` pixels inside the border, and its depth within
// (1 + tolerance) of the nearest depth of the depth pass in a (2r+1)^2 neighbourhood. A visible
// point adds an observation, a bilinear RGB sample weighted by w in 1..63 (range and angle to the
// optical axis), a temperature sample (skipping NaN) and, where the temperature is valid, a hot
// label sample.
#include "camera.glsl"
#include "voxel_table.glsl"

layout(local_size_x_id = 0) in;

struct AccumulateParams {
  GpuCamera cam;
  vec4 range;   // minRange maxRange depthTolerance rangeWeightScale
  uvec4 flags;  // hasCamera hasRgb hasTemperature hasLabel
  uvec4 window; // neighbourhood radius, border margin, time (ms), point count
  vec4 voxel;   // size, 1/size, -, -
  uvec4 table;  // capacity, insert geometry, -, -
};

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Params { AccumulateParams P; };
layout(std430, binding = 2) readonly buffer Depth { uint depthWords[]; };  // [2p] index, [2p+1] depth bits
layout(std430, binding = 3) readonly buffer Rgb { uint rgb[]; };           // RGBA8, R in the low byte
layout(std430, binding = 4) readonly buffer Temperature { float temperature[]; };
layout(std430, binding = 5) readonly buffer Label { uint label[]; };

shared uint s_tally[16];

bool voxelOf(vec3 p, out ivec3 c, out uvec3 q) {
  precise vec3 s = p * P.voxel.y;
  vec3 f = floor(s);
  c = ivec3(0);
  q = uvec3(0u);
  if (any(lessThan(f, vec3(-float(kKeyBias)))) || any(greaterThanEqual(f, vec3(float(kKeyBias))))) return false;
  c = ivec3(f);
  precise vec3 frac = (s - f) * 1024.0;
  q = min(uvec3(frac), uvec3(1023u));
  return true;
}

uvec2 ownerKey(uint ownerId) {
  ivec3 c;
  uvec3 q;
  voxelOf(points[ownerId - 1u].xyz, c, q);
  return packKey(c);
}

uint channel(uint packed, uint ch) { return (packed >> (8u * ch)) & 0xffu; }

void main() {
  if (gl_LocalInvocationIndex < 16u) s_tally[gl_LocalInvocationIndex] = 0u;
  barrier();
  uint W = P.cam.size.x, H = P.cam.size.y;
  // Per-thread tallies, merged into shared memory once at the end (an atomic per point and
  // outcome costs more than the point's own work on CPU drivers).
  uint nPoints = 0u, nNew = 0u, nUpdated = 0u, nDropped = 0u, nProbeFail = 0u, nProjected = 0u, nVisible = 0u,
       nOccluded = 0u, nRgb = 0u, nTemperature = 0u, nHot = 0u, nOutOfView = 0u;
  for (uint i = gl_GlobalInvocationID.x; i < P.window.w; i += gridStride()) {
    vec3 p = points[i].xyz;
    ++nPoints;
    ivec3 c;
    uvec3 q;
    if (!isFiniteBits(p.x) || !isFiniteBits(p.y) || !isFiniteBits(p.z) || !voxelOf(p, c, q)) {
      ++nDropped;
      continue;
    }
    bool visible = false;
    uint pixel = 0u;
    vec2 uv = vec2(0.0);
    uint w = 0u;
    if (P.flags.x != 0u) {
      float depth;
      if (projectPoint(P.cam, p, uv, depth, pixel) == kProjected) {
        ++nProjected;
        mat4 M = P.cam.T_C_W;
        precise float xc = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
        precise float yc = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
        precise float r = sqrt((xc * xc + yc * yc) + depth * depth);
        int px = int(pixel % W), py = int(pixel / W), m = int(P.window.y);
        if (r >= P.range.x && r <= P.range.y && px >= m && py >= m && px + m < int(W) && py + m < int(H)) {
          // Occluded at its own pixel already means occluded in the window (the window's minimum is
          // at most the own pixel's, and rounding is monotonic): skip the window then.
          int rad = int(P.window.x);
          uint nearest = depthWords[2u * pixel + 1u];
          precise float ownLimit = uintBitsToFloat(nearest) * (1.0 + P.range.z);
          if (depth <= ownLimit) {
            for (int dy = -rad; dy <= rad; ++dy)
              for (int dx = -rad; dx <= rad; ++dx) {
                int x = px + dx, y = py + dy;
                if (x >= 0 && y >= 0 && x < int(W) && y < int(H))
                  nearest = min(nearest, depthWords[2u * (uint(y) * W + uint(x)) + 1u]);
              }
          }
          precise float limit = uintBitsToFloat(nearest) * (1.0 + P.range.z);
          visible = depth <= limit;
          if (visible) ++nVisible; else ++nOccluded;
          if (visible) {
            precise float rs = r / P.range.w;
            precise float wf = (1.0 / (1.0 + rs * rs)) * (depth / r) * 63.0 + 0.5;
            w = clamp(uint(wf), 1u, 63u);
          }
        } else {
          ++nOutOfView;
        }
      }
    }
    if (P.table.y == 0u && !visible) continue;  // camera samples only
    bool isNew;
    uint s = insertKey(packKey(c), i + 1u, P.table.x, isNew);
    if (s == kNoSlot) {
      ++nProbeFail;
      continue;
    }
    if (isNew) ++nNew; else ++nUpdated;
    if (P.table.y != 0u) {
      atomicAdd(geo[s].x, 1u);
      atomicAdd(geo[s].y, q.x);
      atomicAdd(geo[s].z, q.y);
      atomicAdd(geo[s].w, q.z);
    }
    // Times change once per frame per voxel: test before the atomic (a stale read only costs an
    // atomic that does nothing).
    uvec2 seen = slots[s].times;
    if (seen.x > P.window.z) atomicMin(slots[s].times.x, P.window.z);
    if (seen.y > ~P.window.z) atomicMin(slots[s].times.y, ~P.window.z);
    if (!visible) continue;
    atomicAdd(extra[s].w, 1u);
    if (P.flags.y != 0u) {
      precise float x0 = floor(uv.x), y0 = floor(uv.y);
      precise float ax = uv.x - x0, ay = uv.y - y0;
      uint xa = uint(clamp(int(x0), 0, int(W) - 1)), xb = uint(clamp(int(x0) + 1, 0, int(W) - 1));
      uint ya = uint(clamp(int(y0), 0, int(H) - 1)), yb = uint(clamp(int(y0) + 1, 0, int(H) - 1));
      uint c00 = rgb[ya * W + xa], c10 = rgb[ya * W + xb], c01 = rgb[yb * W + xa], c11 = rgb[yb * W + xb];
      uvec3 sampled;
      for (uint ch = 0u; ch < 3u; ++ch) {
        precise float top = float(channel(c00, ch)) * (1.0 - ax) + float(channel(c10, ch)) * ax;
        precise float bottom = float(channel(c01, ch)) * (1.0 - ax) + float(channel(c11, ch)) * ax;
        precise float v = (top * (1.0 - ay) + bottom * ay) + 0.5;
        sampled[ch] = min(uint(v), 255u);
      }
      atomicAdd(colour[s].x, w * sampled.x);
      atomicAdd(colour[s].y, w * sampled.y);
      atomicAdd(colour[s].z, w * sampled.z);
      atomicAdd(colour[s].w, w);
      ++nRgb;
    }
    if (P.flags.z != 0u) {
      float t = temperature[pixel];
      if (isFiniteBits(t)) {
        precise float scaled = floor(t * 100.0 + 0.5);
        int tq = int(clamp(scaled, -1048576.0, 1048576.0));
        uint mag = uint(abs(tq));
        uint sqHi, sqLo;
        umulExtended(mag, mag, sqHi, sqLo);
        atomicAdd(temp[s].x, 1u);
        atomicAdd(temp[s].y, uint(tq));
        ATOMIC_ADD64(temp[s].z, temp[s].w, sqLo, sqHi);
        uint ordered = uint(tq) ^ 0x80000000u;
        atomicMax(extra[s].x, ~ordered);
        atomicMax(extra[s].y, ordered);
        ++nTemperature;
        if (P.flags.w != 0u && label[pixel] != 0u) {
          atomicAdd(extra[s].z, 1u);
          ++nHot;
        }
      }
    }
  }
#define TALLY(slot, n) \
  if (n != 0u) atomicAdd(s_tally[slot], n);
  TALLY(cPoints, nPoints) TALLY(cNewVoxels, nNew) TALLY(cUpdated, nUpdated) TALLY(cDropped, nDropped)
  TALLY(cProbeFail, nProbeFail) TALLY(cProjected, nProjected) TALLY(cVisible, nVisible) TALLY(cOccluded, nOccluded)
  TALLY(cRgb, nRgb) TALLY(cTemperature, nTemperature) TALLY(cHot, nHot) TALLY(cOutOfView, nOutOfView)
  barrier();
  if (gl_LocalInvocationIndex < 16u && s_tally[gl_LocalInvocationIndex] != 0u)
    atomicAdd(counters[gl_LocalInvocationIndex], s_tally[gl_LocalInvocationIndex]);
}
