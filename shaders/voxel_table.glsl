// The GPU voxel hash map (gpu/voxel_map.hpp), shared by the kernels that insert into it.
// Open addressing with linear probing over a power-of-two table. A voxel key packs the integer
// voxel coordinates (21 bits each, biased by 2^20) into 63 bits; all ones marks an empty slot.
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

// Key and observation times share one 16-byte slot (one cache line per lookup): first and ~last
// time in ms, both kept by atomicMin so that an all-ones fill means "empty, never observed".
#ifdef VOXEL_INT64
struct KeySlot { uint64_t key; uvec2 times; };
#else
struct KeySlot { uvec2 key; uvec2 times; };
#endif
layout(std430, binding = 6) buffer Keys { KeySlot slots[]; };
layout(std430, binding = 7) buffer Owner { uint owner[]; };
layout(std430, binding = 8) buffer Geo { uvec4 geo[]; };        // points, sum qx, qy, qz
layout(std430, binding = 9) buffer Colour { uvec4 colour[]; };  // sum w r, w g, w b, sum w
layout(std430, binding = 10) buffer Temp { uvec4 temp[]; };     // n, sum cC (int), sum cC^2 lo, hi
layout(std430, binding = 11) buffer Extra { uvec4 extra[]; };   // ~min, max (ordered cC), hot, observations
// binding 12: unused (kept free so that the binding numbers of the kernels stay put)
layout(std430, binding = 13) buffer Counters { uint counters[]; };

const uint kNoSlot = 0xffffffffu;
const uint kSettled = 0xffffffffu;
const int kKeyBias = 1 << 20;
const uvec2 kEmptyKey = uvec2(0xffffffffu);

// Counter slots (gpu/src/voxel_map_impl.hpp: VoxelCounter).
const uint cPoints = 0u, cNewVoxels = 1u, cUpdated = 2u, cDropped = 3u, cProbeFail = 4u, cProjected = 5u,
           cVisible = 6u, cOccluded = 7u, cRgb = 8u, cTemperature = 9u, cHot = 10u, cOutOfView = 11u,
           cMergeNew = 12u, cMergeExisting = 13u, cEvicted = 14u, cRehashNew = 15u;

uvec2 packKey(ivec3 c) {
  uvec3 b = uvec3(c + ivec3(kKeyBias));
  return uvec2(b.x | (b.y << 21), (b.y >> 11) | (b.z << 10));
}

ivec3 unpackKey(uvec2 k) {
  uvec3 b = uvec3(k.x & 0x1fffffu, (k.x >> 21) | ((k.y & 0x3ffu) << 11), k.y >> 10);
  return ivec3(b) - ivec3(kKeyBias);
}

uint hashKey(uvec2 k) {
  uint h = (k.x * 0x9e3779b1u) ^ (k.y * 0x85ebca77u + 0x165667b1u);
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return h;
}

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

#endif
