#pragma once
// A run's tile store as a map file (.ply, .pcd, .vtp), tile by tile, never the whole map in
// memory: each tile with a halo of its neighbours' voxels, so that the isolated-voxel filter,
// the centroid refinement and the surface temperature see what they saw in the run, and the
// points are those of the run's map.ply (without its anomaly ids), in key order within tiles.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>

#include "core/time.hpp"
#include "host/pipeline_config.hpp"
#include "host/tile_store.hpp"

namespace thermomap::host {

// What the run's map.ply was made with, kept in the store's meta.
struct StoredMapFacts {
  Eigen::Matrix3d R_G_W = Eigen::Matrix3d::Identity();  // the levelling
  Nanoseconds epoch = 0;                                // observation times count from here
  bool refineCentroids = true;
  IsolatedVoxelFilter isolated;
  RadiometryConfig radiometry;  // reflectedC as the run resolved it
  std::string zonesYaml;        // the emissivity zones applied (core/emissivity_zones.hpp); empty: none
};
void writeStoredMapFacts(TileStore& store, const StoredMapFacts& facts);  // and checkpoints
StoredMapFacts readStoredMapFacts(const TileStore& store);  // InputError naming the store and key

struct StoreExportResult {
  std::size_t points = 0, tiles = 0;
};
// box: only the points whose exported (levelled) position lies inside it.
StoreExportResult exportStore(const std::filesystem::path& store, const std::filesystem::path& out,
                              const std::optional<Eigen::AlignedBox3d>& box = std::nullopt);

}  // namespace thermomap::host
