#pragma once
// The map on disk: a SQLite database (WAL) of tiles, cubes of tileVoxels voxels a side, one row
// each holding the tile's voxel records compressed with zstd, with a CRC-32 of the records and
// a schema version (docs/formats.md). As a GpuVoxelMap's store it takes the voxels that leave
// the active region and gives back those that come into it. Decoded tiles stay in RAM up to
// cacheBytes; what changed since the last checkpoint() is one transaction, committed there with
// a copy of the voxels then on the GPU (the resident rows), so a run killed at any moment leaves
// a store that opens and holds the whole map as of its last checkpoint.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gpu/voxel_store.hpp"

namespace thermomap::host {

inline constexpr int kTileStoreSchema = 1;

struct TileStoreOptions {
  double voxelSize = 0.05;
  int tileVoxels = 320;                   // a tile's edge in voxels (16 m at 5 cm)
  std::size_t cacheBytes = 256u << 20;    // decoded tiles held in RAM (map.host_budget_mb)
  std::uint64_t maxFileBytes = 0;         // 0: no limit; else the store stops there as on a full disk
};

struct TileKey {
  int x = 0, y = 0, z = 0;
  std::int64_t packed() const;  // the row's key: 16 bits an axis, biased
  auto operator<=>(const TileKey&) const = default;
};

class TileStore final : public gpu::VoxelStore {
 public:
  // A new store at `path` (an existing file there is an error naming it).
  static std::unique_ptr<TileStore> create(const std::filesystem::path& path, const TileStoreOptions& options);
  // An existing store; options.voxelSize and tileVoxels come from it. Read only unless `writable`.
  // InputError naming the file: not a store, a newer schema, damaged.
  static std::unique_ptr<TileStore> open(const std::filesystem::path& path, bool writable = false,
                                         std::size_t cacheBytes = TileStoreOptions{}.cacheBytes);
  ~TileStore() override;

  std::uint64_t add(std::span<const gpu::VoxelRecord> records) override;
  std::vector<gpu::VoxelRecord> takeWithin(const Eigen::Vector3d& centre, double radius, std::size_t maxCount,
                                           std::size_t& leftWithin) override;
  std::size_t size() const override;
  std::size_t peakBytes() const override;  // of the cache
  void forEach(const std::function<void(const gpu::VoxelRecord&)>& visit) const override;
  bool keepsResident() const override { return true; }
  // Replaces the resident rows with `resident` and commits, on a thread of its own: the next
  // call waits for it, and throws what it threw (InputError naming the file when the disk is
  // full). checkpoint() commits now and keeps the resident rows as they are.
  void checkpoint(std::vector<gpu::VoxelRecord> resident) override;
  void checkpoint();
  std::size_t residentVoxels() const;  // of the last checkpoint
  std::vector<gpu::VoxelRecord> residentRecords() const;  // sorted by key
  void noteProgress(const std::string& key, const std::string& value) override { setMeta(key, value); }

  const TileStoreOptions& options() const;
  const std::filesystem::path& path() const;
  TileKey tileOf(std::uint64_t voxelKey) const;
  // The map's tiles, those with resident voxels included, sorted; a tile's voxels with its
  // resident ones merged in (the whole map of a killed run), sorted by key, checksums verified.
  std::vector<TileKey> tiles() const;
  std::vector<gpu::VoxelRecord> readTile(TileKey key) const;
  // Free-form values kept with the map (the epoch, the levelling), committed with it.
  void setMeta(const std::string& key, const std::string& value);
  std::optional<std::string> meta(const std::string& key) const;
  std::uint64_t commits() const;

 private:
  struct Impl;
  explicit TileStore(std::unique_ptr<Impl> impl);
  void commitNow();
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::host
