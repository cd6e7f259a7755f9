// Shared helpers for every compute shader. Include after #version and extensions.
#ifndef THERMOMAP_COMMON_GLSL
#define THERMOMAP_COMMON_GLSL

// Finite test on the bit pattern: drivers may fold isnan()/isinf() away under relaxed float
// rules, bit tests survive any optimisation.
bool isFiniteBits(float x) { return (floatBitsToUint(x) & 0x7f800000u) != 0x7f800000u; }

#define kInf uintBitsToFloat(0x7f800000u)
#define kNaN uintBitsToFloat(0x7fc00000u)

// Grid-stride loops let the host clamp the group count to the device limit.
#define gridStride() (gl_NumWorkGroups.x * gl_WorkGroupSize.x)

#endif
