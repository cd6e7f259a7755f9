// Shared helpers for every compute shader. Include after #version and extensions.
#ifndef THERMOMAP_COMMON_GLSL
#define THERMOMAP_COMMON_GLSL

// Finite test on the bit pattern: drivers may fold isnan()/isinf() away under relaxed float
// rules, bit tests survive any optimisation.
bool isFiniteBits(float x) { return (floatBitsToUint(x) & 0x7f800000u) != 0x7f800000u; }

#define kInf uintBitsToFloat(0x7f800000u)
#define kNaN uintBitsToFloat(0x7fc00000u)

// The items [0, n) of this invocation in a 1-D dispatch of any group count (so the host may clamp
// it to the device limit): `ItemRange r = itemRange(n); for (uint i = r.first; i < r.end; i +=
// r.step)`. Each work group takes one contiguous chunk, its invocations side by side. A grid
// stride would do on a GPU, but a CPU device (lavapipe) runs each 8-lane bundle of a group through
// its whole loop in turn, so there every step of a grid stride jumped by the whole grid, to a new
// page: a map-table scan ran at about half a GB/s.
struct ItemRange {
  uint first, end, step;
};
ItemRange itemRangeOf(uint n, uint groupSize) {
  // At least a group's width per chunk: a dispatch sized for more items than there are leaves
  // whole groups idle rather than most invocations of every group.
  uint chunk = max(n / gl_NumWorkGroups.x + (n % gl_NumWorkGroups.x != 0u ? 1u : 0u), groupSize);
  uint begin = gl_WorkGroupID.x * chunk;
  return ItemRange(begin + gl_LocalInvocationIndex, min(n, begin + chunk), groupSize);
}
// A macro: gl_WorkGroupSize is the default (1, 1, 1) before the shader's layout(local_size_x_id)
// declaration, which comes after this include.
#define itemRange(N) itemRangeOf(N, gl_WorkGroupSize.x)

#endif
