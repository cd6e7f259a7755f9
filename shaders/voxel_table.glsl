// The GPU voxel hash map (gpu/voxel_map.hpp), shared by the kernels that insert into it.
// Open addressing with linear probing over a power-of-two table (keys and probe order:
// voxel_key.glsl).
//
// Two insertion paths, chosen by VOXEL_INT64 (define it and enable GL_EXT_shader_atomic_int64
// before including):
//  - int64: atomicCompSwap of the 64-bit key into slots[slot].key.
//  - 32-bit fallback (no 64-bit atomics): a 32-bit owner word per slot. 0 = empty, kSettled = a
//    key inserted by an earlier dispatch (slots[slot].key valid), else 1 + the index of the item of
//    this dispatch that claimed the slot. A thread that loses the claim compares its key with
//    the winner's, recomputed from the winner's input item (ownerKey(), defined by the kernel),
//    so nobody waits for the winner to publish its key. voxel_finalize32 then marks every
//    claimed slot settled before the next dispatch.
// Either way each distinct key gets exactly one slot; which slot depends on thread order, the
// contents of a voxel do not: every field is an integer sum, min or max.
#ifndef THERMOMAP_VOXEL_TABLE_GLSL
#define THERMOMAP_VOXEL_TABLE_GLSL
#include "common.glsl"
#include "voxel_key.glsl"

// What every point touches: the slot (key, then first and ~last time in ms, both kept by atomicMin
// so that an all-ones fill means "empty, never observed": one 16-byte read per probe) and the
// geometry (point count, sums of the offsets in the voxel x, y, z in 1/1024 of the edge). What
// only the camera's visible points touch is in three more arrays: 80 bytes per slot in all, in
// 16-byte elements (a 128 MiB binding limit still allows 8M slots).
// Counts and sums go in pairs, each pair one 64-bit sum (low word | high word << 32): one atomic
// instead of two where the device has 64-bit atomics (ADD_U64). A low word that is a count
// cannot carry in practice; the others carry only where the 32-bit sum would wrap anyway.
#ifdef VOXEL_INT64
struct KeySlot { uint64_t key; uvec2 times; };
struct Geometry { uint64_t countX; uint64_t yz; };           // points | sum x, sum y | sum z
struct ColourCell { uint64_t rg; uint64_t bw; };             // sum w r | w g, sum w b | w
struct TempCell { uint64_t countSum; uint64_t squares; };    // n | sum cC (int), sum cC^2
struct ExtraCell { uint notMin; uint maxT; uint64_t hotObs; };  // ~min, max (ordered cC), hot | observations
#define ADD_U64(M, LO, HI) atomicAdd(M, uint64_t(LO) | (uint64_t(HI) << 32))
#else
struct KeySlot { uvec2 key; uvec2 times; };
struct Geometry { uvec2 countX; uvec2 yz; };
struct ColourCell { uvec2 rg; uvec2 bw; };
struct TempCell { uvec2 countSum; uvec2 squares; };
struct ExtraCell { uint notMin; uint maxT; uvec2 hotObs; };
#define ADD_U64(M, LO, HI) ATOMIC_ADD64(M.x, M.y, LO, HI)
#endif
layout(std430, binding = 6) buffer Keys { KeySlot slots[]; };
layout(std430, binding = 7) buffer Owner { uint owner[]; };
layout(std430, binding = 8) buffer Geo { Geometry geo[]; };
layout(std430, binding = 9) buffer Colour { ColourCell colour[]; };
layout(std430, binding = 10) buffer Temp { TempCell temp[]; };
layout(std430, binding = 11) buffer Extra { ExtraCell extra[]; };
layout(std430, binding = 12) buffer Counters { uint counters[]; };

const uint kSettled = 0xffffffffu;

// Counter slots (gpu/src/voxel_map_impl.hpp: VoxelCounter).
const uint cPoints = 0u, cNewVoxels = 1u, cUpdated = 2u, cDropped = 3u, cProbeFail = 4u, cProjected = 5u,
           cVisible = 6u, cOccluded = 7u, cRgb = 8u, cTemperature = 9u, cHot = 10u, cOutOfView = 11u,
           cMergeNew = 12u, cMergeExisting = 13u, cEvicted = 14u, cRehashNew = 15u,
           cOblique = 16u, cEvictListed = 17u, cSaturated = 18u;

uvec2 ownerKey(uint ownerId);  // the key of this dispatch's item ownerId - 1

// The slot of key k in a table of `capacity` slots (a power of two), inserting it if absent.
uint insertKey(uvec2 k, uint ownerId, uint capacity, out bool isNew) {
  isNew = false;
  uint mask = capacity - 1u;
  uint s = hashKey(k) & mask;
#ifdef VOXEL_INT64
  uint64_t key = uint64_t(k.x) | (uint64_t(k.y) << 32);
  for (uint probe = 0u; probe < capacity; ++probe) {
    // A plain read first: a key never changes once set, so only an empty slot needs the atomic.
    // (A stale or torn read cannot equal `key`: its high word is below 0x80000000.)
    uint64_t prev = slots[s].key;
    if (prev == ~uint64_t(0)) {
      prev = atomicCompSwap(slots[s].key, ~uint64_t(0), key);
      if (prev == ~uint64_t(0)) {
        isNew = true;
        return s;
      }
    }
    if (prev == key) return s;
    s = (s + 1u) & mask;
  }
#else
  for (uint probe = 0u; probe < capacity; ++probe) {
    uint prev = owner[s];  // owners only go 0 -> claimed (this dispatch); settled ones are final
    if (prev == 0u) {
      prev = atomicCompSwap(owner[s], 0u, ownerId);
      if (prev == 0u) {
        slots[s].key = k;
        isNew = true;
        return s;
      }
    }
    uvec2 other = prev == kSettled ? slots[s].key : ownerKey(prev);
    if (other == k) return s;
    s = (s + 1u) & mask;
  }
#endif
  return kNoSlot;
}

// 64-bit sum in two words: order-independent, since both words are sums modulo 2^32 and the
// carry of each addition is added exactly once. (A macro: atomics need the buffer lvalue.)
#define ATOMIC_ADD64(LO, HI, ADD_LO, ADD_HI)                  \
  {                                                           \
    uint addLo_ = (ADD_LO);                                   \
    uint old_ = atomicAdd(LO, addLo_);                        \
    uint addHi_ = (ADD_HI) + ((old_ + addLo_) < old_ ? 1u : 0u); \
    if (addHi_ != 0u) atomicAdd(HI, addHi_);                  \
  }

// Adds COUNT points with offset sums QX, QY, QZ to the geometry of slot S.
#define ADD_GEOMETRY(S, COUNT, QX, QY, QZ)                       \
  {                                                              \
    ADD_U64(geo[S].countX, COUNT, QX);                           \
    if ((QY) != 0u || (QZ) != 0u) ADD_U64(geo[S].yz, QY, QZ);    \
  }

// A voxel stops taking a kind of sample once its sums reach these (gpu/voxel_map.hpp:
// kVoxelPointLimit and the others, which say why), so that no 32-bit sum wraps.
const uint kPointLimit = 1u << 20, kColourWeightLimit = 1u << 22;
const int kTemperatureSumLimit = 1 << 29;

#ifdef VOXEL_INT64
uint slotPoints(uint s) { return uint(geo[s].countX); }
uint slotColourWeight(uint s) { return uint(colour[s].bw >> 32); }
int slotTemperatureSum(uint s) { return int(uint(temp[s].countSum >> 32)); }
uvec4 slotGeometry(uint s) {
  uint64_t a = geo[s].countX, b = geo[s].yz;
  return uvec4(uint(a), uint(a >> 32), uint(b), uint(b >> 32));
}
uvec2 slotKey(uint s) {
  uint64_t k = slots[s].key;
  return uvec2(uint(k), uint(k >> 32));
}
// A plain read of the three camera lines of slot s, so that their cache misses overlap before
// the atomics (true only for 2^32 observations: the caller just keeps the read alive).
bool readCameraLines(uint s) { return (colour[s].bw & temp[s].countSum & extra[s].hotObs) == ~uint64_t(0); }
#else
uint slotPoints(uint s) { return geo[s].countX.x; }
uint slotColourWeight(uint s) { return colour[s].bw.y; }
int slotTemperatureSum(uint s) { return int(temp[s].countSum.y); }
uvec4 slotGeometry(uint s) { return uvec4(geo[s].countX, geo[s].yz); }
uvec2 slotKey(uint s) { return slots[s].key; }
bool readCameraLines(uint s) { return (colour[s].bw & temp[s].countSum & extra[s].hotObs) == uvec2(0xffffffffu); }
#endif

#endif
