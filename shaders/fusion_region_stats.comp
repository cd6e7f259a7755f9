#version 460
// Fusion stage 5b: every hot pixel finds its root (and points straight at it, for the blend);
// the first pixel of a component to arrive takes a region slot for it; per region the area,
// bounding box, centroid sums, temperature sum and maximum, all in integers (exact, independent
// of thread order). The temperature sum is 64-bit all the way: a valid pixel (the radiometric
// stage keeps -273.15..1e6 C) is up to about 1.0003e9 mK, so even a run's partial needs two
// words. Visits the hot pixel list; each invocation walks a run of consecutive list
// entries (neighbouring pixels, as groups append them in order) and flushes its partial sums
// only when the region changes, so big regions cost few atomics.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) buffer Labels { uint labels[]; };
layout(std430, binding = 2) buffer RegionOf { uint region_of[]; };  // filled with kNoLabel
layout(std430, binding = 3) buffer Regions { Region regions[]; };   // filled with zeros
layout(std430, binding = 4) readonly buffer T { float t[]; };
layout(std430, binding = 5) buffer State { Threshold state; };
layout(std430, binding = 6) readonly buffer HotList { uint hot_list[]; };
#include "fusion_cc.glsl"

const uint kRun = 16u;

uint slotOf(uint root) {
  uint slot = region_of[root];
  if (slot != kNoLabel) return slot;
  uint mine = atomicAdd(state.raw_regions, 1u);  // slots lost in a race stay empty (area 0)
  uint claim = mine < params.sizes.y ? mine : kOverflow;
  uint previous = atomicCompSwap(region_of[root], kNoLabel, claim);
  if (previous != kNoLabel) return previous;
  if (claim == kOverflow) atomicAdd(state.region_overflow, 1u);
  else regions[claim].root = root;
  return claim;
}

struct Partial {
  uint slot, area, minX, minY, maxX, maxY, sumX, sumY, sumTLo, sumTHi, maxKey;
};

void flush(Partial a) {
  if (a.area == 0u || a.slot >= params.sizes.y) return;
  uint r = a.slot;
  atomicAdd(regions[r].area, a.area);
  atomicMax(regions[r].inv_min_x, ~a.minX);
  atomicMax(regions[r].inv_min_y, ~a.minY);
  atomicMax(regions[r].max_x, a.maxX);
  atomicMax(regions[r].max_y, a.maxY);
  ATOMIC_ADD64(regions[r].sum_x_lo, regions[r].sum_x_hi, a.sumX);
  ATOMIC_ADD64(regions[r].sum_y_lo, regions[r].sum_y_hi, a.sumY);
  ATOMIC_ADD64(regions[r].sum_t_lo, regions[r].sum_t_hi, a.sumTLo);
  if (a.sumTHi != 0u) atomicAdd(regions[r].sum_t_hi, a.sumTHi);
  atomicMax(regions[r].max_t_key, a.maxKey);
}

void main() {
  uint w = params.visible.size.x;
  uint total = state.hot_pixels;
  uint runs = (total + kRun - 1u) / kRun;
  ItemRange runItems = itemRange(runs);
  for (uint run = runItems.first; run < runItems.end; run += runItems.step) {
    Partial a = Partial(kNoLabel, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
    uint end = min(total, (run + 1u) * kRun);
    for (uint i = run * kRun; i < end; ++i) {
      uint p = hot_list[i];
      uint root = findRoot(p);
      labels[p] = root;
      uint slot = slotOf(root);
      if (slot != a.slot) {
        flush(a);
        a = Partial(slot, 0u, 0xffffffffu, 0xffffffffu, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
      }
      uint y = p / w, x = p - y * w;
      float v = t[p];  // hot pixels are valid
      a.area += 1u;
      a.minX = min(a.minX, x);
      a.minY = min(a.minY, y);
      a.maxX = max(a.maxX, x);
      a.maxY = max(a.maxY, y);
      a.sumX += x;
      a.sumY += y;
      // Millikelvin; the clamp only absorbs float rounding at absolute zero.
      uint mk = uint(max(roundEven((v + 273.15) * 1000.0), 0.0));
      a.sumTLo += mk;
      if (a.sumTLo < mk) ++a.sumTHi;  // carry
      a.maxKey = max(a.maxKey, orderedKey(v));
    }
    flush(a);
  }
}
