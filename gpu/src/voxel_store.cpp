#include "gpu/voxel_store.hpp"

#include <algorithm>
#include <glm/glm.hpp>

namespace thermomap::gpu {

double voxelCentreDistance(std::uint64_t key, double voxelSize, const Eigen::Vector3d& centre) {
  const glm::dvec3 c = (glm::dvec3(unpackVoxelKey(key)) + 0.5) * voxelSize;
  return (Eigen::Vector3d(c.x, c.y, c.z) - centre).norm();
}

void keepNearest(std::vector<std::pair<double, std::uint64_t>>& within, std::size_t maxCount,
                 std::size_t& leftWithin) {
  if (within.size() <= maxCount) return;
  std::sort(within.begin(), within.end());
  leftWithin += within.size() - maxCount;
  within.resize(maxCount);
}

std::uint64_t MemoryVoxelStore::add(std::span<const VoxelRecord> records) {
  std::uint64_t saturated = 0;
  for (const VoxelRecord& r : records) {
    auto [it, fresh] = voxels_.try_emplace(r.key, r);
    if (!fresh) saturated += mergeVoxel(it->second, r);
  }
  peak_ = std::max(peak_, voxels_.size());
  return saturated;
}

std::vector<VoxelRecord> MemoryVoxelStore::takeWithin(const Eigen::Vector3d& centre, double radius,
                                                      std::size_t maxCount, std::size_t& leftWithin) {
  std::vector<std::pair<double, std::uint64_t>> within;
  for (const auto& [key, record] : voxels_) {
    const double d = voxelCentreDistance(key, voxelSize_, centre);
    if (d < radius) within.emplace_back(d, key);
  }
  keepNearest(within, maxCount, leftWithin);
  std::vector<VoxelRecord> out;
  out.reserve(within.size());
  for (const auto& [d, key] : within) {
    auto it = voxels_.find(key);
    out.push_back(it->second);
    voxels_.erase(it);
  }
  return out;
}

void MemoryVoxelStore::forEach(const std::function<void(const VoxelRecord&)>& visit) const {
  for (const auto& [key, record] : voxels_) visit(record);
}

}  // namespace thermomap::gpu
