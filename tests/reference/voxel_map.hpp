#pragma once
// CPU reference of the GPU voxel map and colouriser (shaders/voxel_accumulate.glsl and
// voxel_merge.glsl): the same float operations in the same order (compiled with
// -ffp-contract=off), the same fixed-point fields, so the set of voxels, counts and sums agree
// with the GPU bit for bit. A std::map stands in for the hash table.
#include <cstdint>
#include <glm/vec4.hpp>
#include <map>
#include <vector>

#include "gpu/colouriser.hpp"
#include "gpu/gpu_types.hpp"
#include "gpu/voxel_map.hpp"

namespace thermomap::reference {

struct ColouriseImagesCpu {
  const std::vector<std::uint32_t>* rgb = nullptr;
  const std::vector<float>* temperature = nullptr;
  const std::vector<std::uint32_t>* hotLabel = nullptr;
};

class VoxelMapReference {
 public:
  explicit VoxelMapReference(float voxelSize) : voxelSize_(voxelSize), inv_(1.0f / voxelSize) {}

  void insert(const std::vector<glm::vec4>& points, std::uint32_t timeMs);
  // Depth pass with reference::projectDepth, then the visibility test, sampling and accumulation.
  void colourise(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera, const ColouriseImagesCpu& images,
                 std::uint32_t timeMs, const gpu::ColouriseSettings& settings);

  const std::map<std::uint64_t, gpu::VoxelRecord>& voxels() const { return voxels_; }
  const gpu::VoxelMapCounters& counters() const { return counters_; }

 private:
  void accumulate(const std::vector<glm::vec4>& points, const gpu::GpuCamera* camera, const std::vector<std::uint64_t>* depth,
                  const ColouriseImagesCpu& images, std::uint32_t timeMs, const gpu::ColouriseSettings& settings);
  float voxelSize_, inv_;
  std::map<std::uint64_t, gpu::VoxelRecord> voxels_;
  gpu::VoxelMapCounters counters_;
};

}  // namespace thermomap::reference
