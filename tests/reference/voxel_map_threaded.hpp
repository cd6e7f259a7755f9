#pragma once
// A multi-threaded CPU implementation of the colouriser and voxel map (the benchmark's CPU path):
// the depth pass of reference::projectDepthInto, then the per-point work of samplePoint() into an
// open-addressing table with the GPU's layout and atomics (64-bit compare-and-swap on keys,
// fetch_add / max on the fields), so its content equals the GPU's and the reference's.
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
  std::size_t capacity_;
  float inv_;
  std::vector<std::uint64_t> keys_;
  std::vector<gpu::VoxelRecord> fields_;
  std::atomic<std::size_t> size_{0};
  std::vector<std::uint64_t> depth_;
  std::vector<glm::vec2> pixels_;
};

}  // namespace thermomap::reference
