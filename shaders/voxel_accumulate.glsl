// Accumulates points (world frame) into the voxel map; with a camera, also colours the points
// the camera sees. Body of voxel_accumulate_int64.comp / voxel_accumulate_32.comp; the CPU
// reference is tests/reference/voxel_map.cpp (same arithmetic, same order: keep them in step).
//
// Per point: voxel key -> slot; count and centroid offsets (1/1024 of the voxel edge); first/last
// time (geometry can be switched off: then only visible points touch the map). With a camera
// (flags.x): project (camera.glsl), keep it when its range is within [minRange, maxRange], its
// pixel at least `margin` pixels inside the border, and its depth within (1 + tolerance) of the
// nearest depth of the depth pass in a (2r+1)^2 neighbourhood, and, for a point whose w carries a
// normal (centre_normal.glsl), seen no more obliquely than cos = incidence.x to it. A visible
// point adds an observation, a bilinear RGB sample weighted by w in 1..63 (range and angle to the
// optical axis), a temperature sample (the nearest pixel, or the temperature kernel around it;
// skipping NaN) and, where the temperature is valid, a hot label sample.
#include "camera.glsl"
#include "voxel_table.glsl"
#include "centre_normal.glsl"

layout(local_size_x_id = 0) in;

struct AccumulateParams {
  GpuCamera cam;
  vec4 range;   // minRange maxRange depthTolerance rangeWeightScale
  uvec4 flags;  // hasCamera hasRgb hasTemperature hasLabel
  uvec4 window; // neighbourhood radius (0: done by the image passes), border margin, time (ms), point count
  vec4 voxel;   // size, 1/size, -, -
  uvec4 table;  // capacity, insert geometry, temperature kernel radius (0: the pixel alone), its sum (float bits)
  vec4 taps[9]; // the temperature kernel's quadrant: tap (dx, dy) at |dy| (radius + 1) + |dx|
  uvec4 image;  // a raw RGB frame's visible_decode.glsl format and row stride (bytes)
  vec4 incidence;  // x: the least cos(incidence) of a visible point that carries a normal (0: any);
                   // y != 0: a point without a normal (w < 2) is not sampled (counted oblique), and
                   // one with w = 0 (a deferred pass's, that no camera listed) is not even projected;
                   // z != 0: only the points of VisibleList (at most window.w) are visited
};

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Params { AccumulateParams P; };
// Per pixel: the nearest depth (float bits; project_depth_nearest32), or with window.x = 0 the
// nearest in the pixel's neighbourhood window (then project_depth_window). This image and the
// temperature image are read through texel buffers: a point reads up to 25 depths of its window
// and up to 121 temperatures of the deblur kernel, scattered reads that CPU drivers turn into
// vector gathers there (into a loop over the lanes from a storage buffer): 15-20 % off a thermal
// call on lavapipe (bench_colourise 24k_640x512_thermal).
layout(binding = 2) uniform usamplerBuffer depthTexels;
uint windowDepth(uint i) { return texelFetch(depthTexels, int(i)).x; }
// RGBA8 (R in the low byte), or the raw frame as its camera sent it (decoded per sample).
layout(std430, binding = 3) readonly buffer Rgb { uint rgb[]; };
layout(binding = 4) uniform usamplerBuffer temperatureTexels;  // float bits
float temperature(int i) { return uintBitsToFloat(texelFetch(temperatureTexels, i).x); }
layout(std430, binding = 5) readonly buffer Label { uint label[]; };
// kListVisible: the points this camera sees, for their normals (gpu::Colouriser::recordVisible):
// [0] their count, then their indices, each point once over several cameras (seen[i] set). With
// incidence.z, the points a sampling pass visits: an 8-lane bundle over the whole buffer would run
// every lane's work wherever one of its points was listed (a third of them, scattered).
layout(std430, binding = 13) buffer VisibleList { uint visibleList[]; };
layout(std430, binding = 14) buffer Seen { uint seen[]; };

// The parameters every point uses, read once per invocation (loadParams): read per point, CPU
// drivers load them lane by lane (the depth pass alone: 62 -> 52 ms for 1M points).
GpuCamera g_cam;
vec4 g_range, g_voxel, g_incidence;
uvec4 g_flags, g_window, g_table, g_image;
void loadParams() {
  g_cam = P.cam;
  g_range = P.range;
  g_voxel = P.voxel;
  g_incidence = P.incidence;
  g_flags = P.flags;
  g_window = P.window;
  g_table = P.table;
  g_image = P.image;
}

uint visibleWord(uint i) { return rgb[i]; }
#include "visible_decode.glsl"

shared uint s_tally[19];

// The RGB image's kind, one kernel each (gpu/src/voxel_map.cpp): decoding code that a dispatch
// does not run still slows it on CPU drivers. 0: RGBA8; 1: a raw mono8, rgb8 or bgr8 frame
// (g_image: format, row stride); 2: a raw Bayer frame.
layout(constant_id = 1) const uint kRgbSource = 0u;
// A kernel variant that only lists the visible points (the depth test, no map access, no counts).
layout(constant_id = 2) const bool kListVisible = false;

// Texels (xa, y) and (xb, y) of the RGB image as RGBA8.
uvec2 rgbPair(uint xa, uint xb, uint y, uint W, uint H) {
  if (kRgbSource == 2u)
    return uvec2(packRgba8(visiblePixel(xa, y, W, H, g_image.y, kFormatBayerRggb8)),
                 packRgba8(visiblePixel(xb, y, W, H, g_image.y, kFormatBayerRggb8)));
  if (kRgbSource == 1u) return visiblePixelPair(xa, xb, y, g_image.y, g_image.x);
  return uvec2(rgb[y * W + xa], rgb[y * W + xb]);
}

bool voxelOf(vec3 p, out ivec3 c, out uvec3 q) {
  precise vec3 s = p * g_voxel.y;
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

// One channel (bits shift..shift+7) of four RGBA8 texels, bilinearly weighted and rounded.
uint bilinear(uint c00, uint c10, uint c01, uint c11, uint shift, float ax, float ay) {
  precise float top = float((c00 >> shift) & 0xffu) * (1.0 - ax) + float((c10 >> shift) & 0xffu) * ax;
  precise float bottom = float((c01 >> shift) & 0xffu) * (1.0 - ax) + float((c11 >> shift) & 0xffu) * ax;
  precise float v = (top * (1.0 - ay) + bottom * ay) + 0.5;
  return min(uint(v), 255u);
}

// The temperature sample at pixel (px, py): the pixel alone, or the temperature kernel (the
// thermal deblur, gpu/thermal_deblur.hpp) around it. Inside the image with every tap valid, the
// kernel's symmetry groups the taps: per quadrant tap, the sum of its (1, 2 or 4) mirrored
// pixels, weighted once, divided by the whole kernel's sum (table.w's bits). Otherwise edges are
// clamped, invalid taps skipped and the weights renormalised. An invalid pixel stays invalid.
float temperatureAt(int px, int py, int W, int H) {
  float own = temperature(py * W + px);
  int R = int(g_table.z);
  if (R == 0 || !isFiniteBits(own)) return own;
  if (px >= R && py >= R && px + R < W && py + R < H) {
    precise float sum = 0.0;
    for (int dy = 0; dy <= R; ++dy)
      for (int dx = 0; dx <= R; ++dx) {
        int up = (py - dy) * W, down = (py + dy) * W;
        precise float mirrored = temperature(up + px + dx);
        if (dx > 0) mirrored += temperature(up + px - dx);
        if (dy > 0) mirrored += temperature(down + px + dx);
        if (dx > 0 && dy > 0) mirrored += temperature(down + px - dx);
        int i = dy * (R + 1) + dx;
        sum += P.taps[i >> 2][i & 3] * mirrored;
      }
    if (isFiniteBits(sum)) {
      precise float t = sum / uintBitsToFloat(g_table.w);
      return t;
    }
  }
  precise float sum = 0.0, wsum = 0.0;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      float v = temperature(clamp(py + dy, 0, H - 1) * W + clamp(px + dx, 0, W - 1));
      if (isFiniteBits(v)) {
        int i = abs(dy) * (R + 1) + abs(dx);
        float w = P.taps[i >> 2][i & 3];
        sum += w * v;
        wsum += w;
      }
    }
  if (!(wsum > 0.25)) return own;  // only the kernel's negative lobes left: no estimate
  precise float t = sum / wsum;
  return t;
}

void main() {
  loadParams();
  if (gl_LocalInvocationIndex < 19u) s_tally[gl_LocalInvocationIndex] = 0u;
  barrier();
  uint W = g_cam.size.x, H = g_cam.size.y;
  // Per-thread tallies, merged into shared memory once at the end (an atomic per point and
  // outcome costs more than the point's own work on CPU drivers).
  uint nPoints = 0u, nNew = 0u, nUpdated = 0u, nDropped = 0u, nProbeFail = 0u, nProjected = 0u, nVisible = 0u,
       nOccluded = 0u, nRgb = 0u, nTemperature = 0u, nHot = 0u, nOutOfView = 0u, nOblique = 0u, nSaturated = 0u;
  bool overList = g_incidence.z != 0.0;
  ItemRange iItems = itemRange(overList ? min(visibleList[0], g_window.w) : g_window.w);
  for (uint k = iItems.first; k < iItems.end; k += iItems.step) {
    uint i = overList ? visibleList[1u + k] : k;
    vec4 point = points[i];
    vec3 p = point.xyz;
    ++nPoints;
    // A deferred pass's centroid that no camera listed (w = 0): no camera sees it, by this test.
    if (g_incidence.y != 0.0 && point.w == 0.0) continue;
    ivec3 c;
    uvec3 q;
    if (!isFiniteBits(p.x) || !isFiniteBits(p.y) || !isFiniteBits(p.z) || !voxelOf(p, c, q)) {
      ++nDropped;
      continue;
    }
    bool visible = false;
    uint pixel = 0u;
    int px = 0, py = 0;  // the pixel's column and row
    vec2 uv = vec2(0.0);
    uint w = 0u;
    if (g_flags.x != 0u) {
      float depth;
      if (projectPoint(g_cam, p, uv, depth, pixel) == kProjected) {
        ++nProjected;
        mat4 M = g_cam.T_C_W;
        precise float xc = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
        precise float yc = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
        precise float r = sqrt((xc * xc + yc * yc) + depth * depth);
        // The pixel's column and row as projectPoint() rounded them (no integer division: CPU
        // drivers have no vector form of it).
        precise float fu = floor(uv.x + 0.5), fv = floor(uv.y + 0.5);
        px = int(fu);
        py = int(fv);
        int m = int(g_window.y);
        if (r >= g_range.x && r <= g_range.y && px >= m && py >= m && px + m < int(W) && py + m < int(H)) {
          // window.x = 0: the depth image already holds each pixel's window minimum (the image
          // passes). Else the minimum over the window here, skipped where the point is occluded at
          // its own pixel already (the window's minimum is at most the own pixel's, and rounding
          // is monotonic).
          uint nearest = windowDepth(pixel);
          int rad = int(g_window.x);
          precise float ownLimit = uintBitsToFloat(nearest) * (1.0 + g_range.z);
          if (rad > 0 && depth <= ownLimit) {
            for (int dy = -rad; dy <= rad; ++dy)
              for (int dx = -rad; dx <= rad; ++dx) {
                int x = px + dx, y = py + dy;
                if (x >= 0 && y >= 0 && x < int(W) && y < int(H))
                  nearest = min(nearest, windowDepth(uint(y) * W + uint(x)));
              }
          }
          precise float limit = uintBitsToFloat(nearest) * (1.0 + g_range.z);
          visible = depth <= limit;
          if (kListVisible) {
            if (visible && atomicOr(seen[i], 1u) == 0u) visibleList[1u + atomicAdd(visibleList[0], 1u)] = i;
            continue;
          }
          // A centroid with a normal (voxel_centres) seen too obliquely: its pixels belong to the
          // surfaces around the voxel (the corner it sits on, the background past a silhouette).
          vec3 n;
          bool oblique = false;
          if (visible && g_incidence.y != 0.0 && !(point.w >= 2.0)) {
            oblique = true;  // no normal to judge the angle by
            visible = false;
          } else if (visible && g_incidence.x > 0.0 && decodeCentreNormal(point.w, n)) {
            precise vec3 nc = vec3(M[0][0] * n.x + M[1][0] * n.y + M[2][0] * n.z,
                                   M[0][1] * n.x + M[1][1] * n.y + M[2][1] * n.z,
                                   M[0][2] * n.x + M[1][2] * n.y + M[2][2] * n.z);
            precise float along = abs((nc.x * xc + nc.y * yc) + nc.z * depth);
            precise float len = sqrt((n.x * n.x + n.y * n.y) + n.z * n.z);
            oblique = along < (g_incidence.x * r) * len;
            visible = !oblique;
          }
          if (oblique) ++nOblique; else if (visible) ++nVisible; else ++nOccluded;
          if (visible) {
            precise float rs = r / g_range.w;
            precise float wf = (1.0 / (1.0 + rs * rs)) * (depth / r) * 63.0 + 0.5;
            w = clamp(uint(wf), 1u, 63u);
          }
        } else {
          ++nOutOfView;
        }
      }
    }
    if (g_table.y == 0u && !visible) continue;  // camera samples only
    uvec2 key = packKey(c);
    // Warm the geometry line of the key's home slot with a plain read before the atomics below:
    // CPU drivers run atomics one after another, and a cache miss inside each serialises them,
    // while plain reads of all lanes overlap. (The count can never be all ones: that would be
    // 2^32 points in one voxel, so the test only keeps the read alive.)
    if (slotGeometry(hashKey(key) & (g_table.x - 1u)).x == 0xffffffffu) ++nProbeFail;
    bool isNew;
    uint s = insertKey(key, i + 1u, g_table.x, isNew);
    if (s == kNoSlot) {
      ++nProbeFail;
      continue;
    }
    if (isNew) ++nNew; else ++nUpdated;
    // A voxel's sums stop at the limits (voxel_table.glsl): the sample is counted, not added.
    // (Threads of one dispatch may pass the test together: the limits leave room for that.)
    if (g_table.y != 0u) {
      if (slotPoints(s) < kPointLimit) ADD_GEOMETRY(s, 1u, q.x, q.y, q.z)
      else ++nSaturated;
    }
    // Every time write of one dispatch carries the same value (this dispatch's time), so the
    // thread that created the slot may store both words plainly: whatever it races with writes
    // the same numbers. Others test before the atomic (times change once per frame per voxel; a
    // stale read only costs an atomic that does nothing).
    if (isNew) {
      slots[s].times = uvec2(g_window.z, ~g_window.z);
    } else {
      uvec2 seen = slots[s].times;
      if (seen.x > g_window.z) atomicMin(slots[s].times.x, g_window.z);
      if (seen.y > ~g_window.z) atomicMin(slots[s].times.y, ~g_window.z);
    }
    if (!visible) continue;
    if (readCameraLines(s)) ++nProbeFail;  // warms the lines, as above
    uint hot = 0u;
    if (g_flags.y != 0u) {
      precise float x0 = floor(uv.x), y0 = floor(uv.y);
      precise float ax = uv.x - x0, ay = uv.y - y0;
      uint xa = uint(clamp(int(x0), 0, int(W) - 1)), xb = uint(clamp(int(x0) + 1, 0, int(W) - 1));
      uint ya = uint(clamp(int(y0), 0, int(H) - 1)), yb = uint(clamp(int(y0) + 1, 0, int(H) - 1));
      uvec2 top = rgbPair(xa, xb, ya, W, H), bottom = rgbPair(xa, xb, yb, W, H);
      uint c00 = top.x, c10 = top.y, c01 = bottom.x, c11 = bottom.y;
      // One call per channel (no loop over a vector index: CPU drivers would spill the vector).
      uvec3 sampled = uvec3(bilinear(c00, c10, c01, c11, 0u, ax, ay), bilinear(c00, c10, c01, c11, 8u, ax, ay),
                            bilinear(c00, c10, c01, c11, 16u, ax, ay));
      if (slotColourWeight(s) < kColourWeightLimit) {
        ADD_U64(colour[s].rg, w * sampled.x, w * sampled.y);
        ADD_U64(colour[s].bw, w * sampled.z, w);
        ++nRgb;
      } else {
        ++nSaturated;
      }
    }
    if (g_flags.z != 0u) {
      float t = temperatureAt(px, py, int(W), int(H));
      if (isFiniteBits(t) && abs(slotTemperatureSum(s)) >= kTemperatureSumLimit) {
        ++nSaturated;
      } else if (isFiniteBits(t)) {
        precise float scaled = floor(t * 100.0 + 0.5);
        int tq = int(clamp(scaled, -1048576.0, 1048576.0));
        uint mag = uint(abs(tq));
        uint sqHi, sqLo;
        umulExtended(mag, mag, sqHi, sqLo);
        ADD_U64(temp[s].countSum, 1u, uint(tq));
        ADD_U64(temp[s].squares, sqLo, sqHi);
        // Extremes change rarely: test before the atomic.
        uint ordered = uint(tq) ^ 0x80000000u;
        if (extra[s].notMin < ~ordered) atomicMax(extra[s].notMin, ~ordered);
        if (extra[s].maxT < ordered) atomicMax(extra[s].maxT, ordered);
        ++nTemperature;
        if (g_flags.w != 0u && label[pixel] != 0u) {
          hot = 1u;
          ++nHot;
        }
      }
    }
    ADD_U64(extra[s].hotObs, hot, 1u);
  }
  if (kListVisible) return;  // no counts: a pass over the same points follows (uniform: no barrier after)
#define TALLY(slot, n) \
  if (n != 0u) atomicAdd(s_tally[slot], n);
  TALLY(cPoints, nPoints) TALLY(cNewVoxels, nNew) TALLY(cUpdated, nUpdated) TALLY(cDropped, nDropped)
  TALLY(cProbeFail, nProbeFail) TALLY(cProjected, nProjected) TALLY(cVisible, nVisible) TALLY(cOccluded, nOccluded)
  TALLY(cRgb, nRgb) TALLY(cTemperature, nTemperature) TALLY(cHot, nHot) TALLY(cOutOfView, nOutOfView)
  TALLY(cOblique, nOblique) TALLY(cSaturated, nSaturated)
  barrier();
  if (gl_LocalInvocationIndex < 19u && s_tally[gl_LocalInvocationIndex] != 0u)
    atomicAdd(counters[gl_LocalInvocationIndex], s_tally[gl_LocalInvocationIndex]);
}
