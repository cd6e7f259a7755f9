#pragma once
// A multi-threaded CPU implementation of the colouriser and voxel map (the benchmark's CPU path):
// the depth pass of reference::nearestDepth, then the per-point work of samplePoint() into an
// open-addressing table with the GPU's layout and atomics (one 32-byte slot of key, times and
// geometry, 64-bit compare-and-swap on keys, 64-bit fetch_add on the pairs of counts and sums,
// compare-and-swap max on the extremes), so its content equals the GPU's and the reference's.
#include <atomic>
#include <cstdint>
#include <vector>

#include "reference/voxel_map.hpp"

namespace thermomap::reference {

class ThreadedVoxelTable {
 public:
  ThreadedVoxelTable(std::size_t capacity, float voxelSize);  // capacity: a power of two, no growth

  void colourise(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera, const ColouriseImagesCpu& images,
                 std::uint32_t timeMs, const gpu::ColouriseSettings& settings, unsigned threads);
  std::vector<gpu::VoxelRecord> records() const;  // sorted by key
  std::size_t size() const { return size_.load(); }

 private:
  struct alignas(32) Slot {  // shaders/voxel_table.glsl: Slot
    std::uint64_t key = ~0ull;
    std::uint32_t first = ~0u, notLast = ~0u;
    std::uint64_t geoA = 0, geoB = 0;  // points | sum x << 32, sum y | sum z << 32
  };
  struct Camera {  // as the GPU's colour, temp and extra cells
    std::uint64_t rg = 0, bw = 0;           // sum w r | w g << 32, sum w b | w << 32
    std::uint64_t countSum = 0, squares = 0;  // n | sum cC << 32, sum cC^2
    std::uint32_t notMin = 0, maxT = 0;
    std::uint64_t hotObs = 0;  // hot | observations << 32
  };
  std::size_t capacity_;
  float inv_;
  std::vector<Slot> slots_;
  std::vector<Camera> camera_;
  std::atomic<std::size_t> size_{0};
  std::vector<std::uint32_t> depth_;
};

}  // namespace thermomap::reference
