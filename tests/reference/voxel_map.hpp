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

// What one point contributes (shared by the single-threaded map and the threaded table).
struct PointSample {
  bool dropped = false, projected = false, visible = false, occluded = false, outOfView = false, oblique = false;
  std::uint64_t key = 0;
  glm::uvec3 q{0};
  std::uint32_t w = 0;
  bool hasRgb = false, hasTemperature = false, hot = false;
  glm::uvec3 rgb{0};
  int tq = 0;
};
// The colouriser's depth pass (shaders/project_depth_nearest32.comp): per pixel the float bits of
// the nearest depth, all ones = empty; on `threads` threads, by compare-and-swap as the GPU.
void nearestDepth(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera, unsigned threads,
                  std::vector<std::uint32_t>& depth);
PointSample samplePoint(const glm::vec4& p, float invVoxel, const gpu::GpuCamera* camera, const std::uint32_t* depth,
                        const ColouriseImagesCpu& images, const gpu::ColouriseSettings& settings);
// shaders/voxel_centres.comp: the voxels' centroids (float, as the GPU computes them), w = 1 or,
// with normals, the normal from the 26 neighbours where they are planar (encodeCentreNormal).
std::vector<glm::vec4> voxelCentres(const std::vector<gpu::VoxelRecord>& voxels, float voxelSize, bool normals);
// Adds what the voxel's limits let in (gpu::kVoxelPointLimit and the others; `s` then says which
// samples were added) and returns how many samples they left out.
int addSample(gpu::VoxelRecord& voxel, PointSample& s, std::uint32_t timeMs, bool insertGeometry);
void count(gpu::VoxelMapCounters& counters, const PointSample& s, bool touched, bool fresh);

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
  void accumulate(const std::vector<glm::vec4>& points, const gpu::GpuCamera* camera, const std::vector<std::uint32_t>* depth,
                  const ColouriseImagesCpu& images, std::uint32_t timeMs, const gpu::ColouriseSettings& settings);
  float voxelSize_, inv_;
  std::map<std::uint64_t, gpu::VoxelRecord> voxels_;
  gpu::VoxelMapCounters counters_;
};

}  // namespace thermomap::reference
