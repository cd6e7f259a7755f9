#pragma once
// Counter-based random numbers: each sample is a hash of (seed, stream, index), so any frame,
// row or point can be generated alone, in any thread, with the same result.
#include <cstdint>

namespace thermomap::drivers::sim {

inline std::uint64_t mixBits(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline std::uint64_t streamKey(std::uint64_t seed, std::uint64_t stream) {
  return mixBits(seed * 0x2545F4914F6CDD1Dull + stream);
}
// noiseKey(seed, stream, i) == indexKey(streamKey(seed, stream), i): per-pixel loops hoist the
// stream part.
inline std::uint64_t indexKey(std::uint64_t stream, std::uint64_t index) { return mixBits(stream ^ index); }
inline std::uint64_t noiseKey(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return indexKey(streamKey(seed, stream), index);
}

// Uniform in [0, 1).
inline double uniform01(std::uint64_t key) { return static_cast<double>(mixBits(key) >> 11) * (1.0 / 9007199254740992.0); }

// Approximately standard normal (sum of four 16-bit uniforms, unit variance): cheap enough per
// pixel, and per-pixel sensor noise needs no tails.
inline double gaussApprox(std::uint64_t key) {
  const std::uint64_t h = mixBits(key);
  double s = 0;
  for (int i = 0; i < 4; ++i) s += static_cast<double>((h >> (16 * i)) & 0xFFFF) * (1.0 / 65536.0);
  return (s - 2.0) * 1.7320508075688772;
}

}  // namespace thermomap::drivers::sim
