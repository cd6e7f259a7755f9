#pragma once
// Where a GpuVoxelMap keeps the voxels outside its active region: in RAM (MemoryVoxelStore, the
// default) or on disk (host/tile_store.hpp). A store merges what it is given by key
// (mergeVoxel), so a voxel that leaves, comes back and leaves again keeps every sample, and the
// map's content does not depend on which store it went through.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "gpu/voxel_map.hpp"

namespace thermomap::gpu {

class VoxelStore {
 public:
  virtual ~VoxelStore() = default;
  // Merges the records in; returns how many parts of merges kept one side (mergeVoxel).
  virtual std::uint64_t add(std::span<const VoxelRecord> records) = 0;
  // Removes and returns the stored voxels whose centre lies within `radius` of `centre`: all of
  // them, or the nearest maxCount; those left within are counted in `leftWithin`.
  virtual std::vector<VoxelRecord> takeWithin(const Eigen::Vector3d& centre, double radius, std::size_t maxCount,
                                              std::size_t& leftWithin) = 0;
  virtual std::size_t size() const = 0;  // voxels held
  virtual std::size_t peakBytes() const = 0;  // the most RAM its voxels took (an estimate for RAM's)
  virtual void forEach(const std::function<void(const VoxelRecord&)>& visit) const = 0;  // any order
  // The map is consistent here (every active-region update ends with one): a store on disk may
  // commit what it was given since the last. A store that keepsResident() is handed the voxels
  // on the GPU too (a copy; they stay there), so that it holds the whole map as of this moment.
  virtual bool keepsResident() const { return false; }
  // A fact about the map's progress (what a resumed run starts from), committed with the next
  // checkpoint; a store in RAM forgets it.
  virtual void noteProgress(const std::string& /*key*/, const std::string& /*value*/) {}
  virtual void checkpoint(std::vector<VoxelRecord> /*resident*/) {}
};

// The voxel centre's distance to `centre`.
double voxelCentreDistance(std::uint64_t key, double voxelSize, const Eigen::Vector3d& centre);
// Of (distance, key) pairs within the radius: all, or the nearest maxCount by distance, then key
// (the rest counted in leftWithin), so that every store gives back the same voxels.
void keepNearest(std::vector<std::pair<double, std::uint64_t>>& within, std::size_t maxCount,
                 std::size_t& leftWithin);

class MemoryVoxelStore final : public VoxelStore {
 public:
  explicit MemoryVoxelStore(double voxelSize) : voxelSize_(voxelSize) {}
  std::uint64_t add(std::span<const VoxelRecord> records) override;
  std::vector<VoxelRecord> takeWithin(const Eigen::Vector3d& centre, double radius, std::size_t maxCount,
                                      std::size_t& leftWithin) override;
  std::size_t size() const override { return voxels_.size(); }
  std::size_t peakBytes() const override { return peak_ * kEntryBytes; }
  void forEach(const std::function<void(const VoxelRecord&)>& visit) const override;

 private:
  // A hash node (key, record, next pointer, cached hash) and its bucket pointer.
  static constexpr std::size_t kEntryBytes = sizeof(std::pair<const std::uint64_t, VoxelRecord>) + 3 * sizeof(void*);
  double voxelSize_;
  std::size_t peak_ = 0;
  std::unordered_map<std::uint64_t, VoxelRecord> voxels_;
};

}  // namespace thermomap::gpu
