#pragma once
// The pipeline YAML (`thermomap map --config pipeline.yaml`): voxel map, fusion, colouriser,
// frame pairing, semantic-layer and radiometric settings. Every key is optional (defaults below and in the
// README); unknown keys are an InputError naming the key.
#include <filesystem>
#include <optional>
#include <string>

#include "host/evidence_config.hpp"
#include "host/isolated_voxels.hpp"
#include "gpu/colouriser.hpp"
#include "gpu/device_info.hpp"
#include "gpu/thermal_fusion.hpp"
#include "gpu/voxel_map.hpp"

namespace thermomap::host {

struct AnomalyConfig {
  double hotProbability = 0.5;  // a voxel is hot above this share of hot thermal samples...
  double hotDeltaK = 3.0;       // ...and this far above its surroundings
  double hotStrongDeltaK = 8.0; // this far above them it is hot whatever the frame-relative threshold said
  int minObservations = 3;      // thermal samples a voxel needs to count
  int minVoxels = 4;            // smaller clusters are dropped
  double mergeGap = 0.15;       // m: clusters (each of minVoxels) at most this far apart are one anomaly (0: none joined)
  double coldDeltaK = 2.0;      // cold: this far below the surroundings
  double coldRadius = 1.0;      // m, the surroundings of a voxel (cells of this size, 3 x 3 x 3)
  float coldMaxCurvature = 0.05f;  // cold voxels lie on a plain surface: flat...
  float coldMinCoherence = 0.94f;  // ...and with neighbours' normals within 20 deg
  // A cluster must also stand out against its own ring: the surface within ringM of it (same
  // plane, within 0.15 m of it along its normal), which a broad gradient or a sun patch on
  // partly shaded ground does not. Hot: at least hotRingDeltaK above the ring's upper quartile;
  // cold: at least coldRingDeltaK below its lower one, and in RGB no brighter than
  // coldMaxLuminanceRatio times the ring (wet materials darken; a cold patch brighter than its
  // ring is a shadow that has moved on, or a reflection of the cold sky). Hot: not both more than
  // hotMaxLuminanceRatio times brighter than the ring and lit like the ring's voxels without
  // thermal samples where those are the larger part (solar loading: sunlit ground at the edge of
  // the thermal view, its thermally observed ring in shade); its ring leaves out other hot voxels
  // and voxels off its plane.
  double ringM = 0.5;
  double hotRingDeltaK = 2.0, coldRingDeltaK = 1.0;
  double coldMaxLuminanceRatio = 1.0;  // 0: no RGB test
  double hotMaxLuminanceRatio = 1.6;   // 0: no RGB test
  // Thin cold lines (cracks, host/src/cold_lines.hpp): lineDeltaK cooler than the surface on both
  // sides across the line, in RGB no brighter than lineMaxLuminanceRatio of the darker side, and
  // lineBelowK below the lower quartile of the surface around; at least lineMinLengthM long (0: none).
  double lineDeltaK = 0.15, lineBelowK = 0.2, lineMaxLuminanceRatio = 0.95, lineMinLengthM = 0.3;
};

// radiometry.*: the object parameters that turn each voxel's apparent temperature (what the
// camera reads) into its surface temperature, for voxels no site emissivity zone covers
// (host/surface_temperature.hpp).
struct RadiometryConfig {
  double emissivity = 0.95;
  // degrees C; absent ("auto"): the median apparent temperature of the map's observed voxels,
  // the surroundings' temperature (right indoors; outdoors the sky reflects colder: measure it).
  std::optional<double> reflectedC;
};

inline gpu::VoxelMapConfig mapDefaults() {
  gpu::VoxelMapConfig c;
  c.initialCapacity = std::size_t(1) << 20;  // a minute of walking without a rehash
  return c;
}

// map.store and the budgets: where the voxels outside the active region go (a run's tile store,
// DIR/store.sqlite, host/tile_store.hpp) and the memory the map may take.
struct MapStoreConfig {
  bool onDisk = true;       // map.store: the tile store (false: RAM, as a run with no output folder)
  double tileSize = 16.0;   // map.tile_size: a tile's edge, m (rounded to whole voxels)
  // map.host_budget_mb: decoded tiles held in RAM; 0: a quarter of the machine's memory, at most 4 GiB.
  double hostBudgetMb = 0;
  // map.gpu_budget_mb: the voxel table's most memory, with the copy a rehash needs beside it;
  // 0: what the device can bind.
  double gpuBudgetMb = 0;
  double maxMb = 0;         // map.store_max_mb: the store file's most size (as a full disk); 0: none
  std::size_t hostBudgetBytes() const;  // 0 resolved
};

struct PipelineConfig {
  gpu::VoxelMapConfig map = mapDefaults();  // voxel_size (0.05 m), initial_capacity (2^20), max_load
  MapStoreConfig store;                     // map.store, map.tile_size, map.*_budget_mb, map.store_max_mb
  double activeRadius = 60.0;           // m: voxels farther from the sensor go to the store
  int activeRegionEvery = 50;           // scans between active-region updates (a synchronous transfer)
  // map.evict_min_share: an update streams the voxels outside the radius out only when they are at
  // least this share of the GPU's voxels (each time: 0); fewer stay until a later update.
  double evictMinShare = 0.05;
  bool refineCentroids = true;          // map.refine_centroids: exported centroids onto their local plane
  IsolatedVoxelFilter isolated;         // map.isolated_*: strays (mixed LiDAR returns) left out of the map
  gpu::FusionConfig fusion;             // fusion.* (the mapper runs its mapping mode: thermal grid only)
  std::string colormap = "ironbow";     // fusion.colormap
  gpu::ColouriseSettings colourise;     // colourise.*
  int deblurIterations = 8;             // colourise.deblur_iterations: against the thermal lens blur; 0: off
  // colourise.map_voxels_every: every n-th camera frame also colours the map's voxels (their
  // centroids) that the cameras see, not just the current scan; 0: never; "auto" (the default,
  // kMapVoxelsAuto): kAutoMapVoxelsEvery on a GPU, kAutoMapVoxelsEveryCpu on a CPU device such as
  // lavapipe, where a pass of a grown map costs a few hundred ms (mapVoxelsEveryOn gives the value
  // a device runs).
  static constexpr int kMapVoxelsAuto = -1;
  static constexpr int kAutoMapVoxelsEvery = 10;
  static constexpr int kAutoMapVoxelsEveryCpu = 20;
  int mapVoxelsEvery = kMapVoxelsAuto;
  // colourise.map_voxels: which of them, "all" or "unobserved" (those still without an RGB or a
  // temperature sample: the gaps the scans left; a fifth of the cost, fewer samples per voxel).
  std::string mapVoxels = "all";
  // colourise.map_max_incidence_deg: a map pass samples only voxels with a surface normal (from
  // their neighbours' centroids) within this angle of the view ray; 90: every voxel, at any angle.
  double mapMaxIncidenceDeg = 45.0;
  // colourise.map_depth_tolerance: the map passes' depth tolerance (relative, as
  // colourise.depth_tolerance): centroids carry no range noise.
  float mapDepthTolerance = 0.005f;
  double pairToleranceS = 0.02;         // RGB and thermal frames closer than this form a pair
  AnomalyConfig anomalies;
  RadiometryConfig radiometry;
  // evidence.*: the camera views kept of anomaly candidates for the report (host/camera_evidence.hpp);
  // max_candidates, every (thermal frames between looks; 0: none kept), hot_k, cold_k.
  EvidenceConfig evidence;

  void validate() const;  // InputError naming the field
  int mapVoxelsEveryOn(gpu::DeviceType device) const;  // map_voxels_every with "auto" resolved
};

PipelineConfig parsePipelineYaml(const std::string& text, const std::string& source = "pipeline YAML");
PipelineConfig readPipelineYaml(const std::filesystem::path& path);

}  // namespace thermomap::host
