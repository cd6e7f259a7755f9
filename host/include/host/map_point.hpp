#pragma once
// One point of the voxel map: a voxel at its centroid with what the cameras saw there. Map
// export (host/map_export.hpp), anomalies, surfaces, snapshots, comparison and evaluation share it.
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>
#include <optional>

namespace thermomap::host {

struct MapPoint {
  glm::vec3 position{};
  glm::u8vec3 rgb{};
  // Surface temperature (degrees C) of the voxel's thermal samples: their mean, spread and range
  // with the radiometric object parameters applied (host/surface_temperature.hpp); as the camera
  // read them until those are applied.
  float temperature = 0, temperatureStd = 0, temperatureMin = 0, temperatureMax = 0;
  // The mean as the camera read it (emissivity 1, no reflection removed); NaN where unknown.
  float apparentTemperature = std::numeric_limits<float>::quiet_NaN();
  float hotProbability = 0;
  std::uint32_t observations = 0;  // camera observations (visible points)
  std::uint32_t points = 0;        // LiDAR points in the voxel
  // Kept in memory for the semantic layer, not exported:
  std::uint32_t thermalSamples = 0;
  std::uint32_t firstMs = 0, lastMs = 0;  // observation times, ms since the map's epoch
  // Whether the voxel has an RGB sample (gpu::VoxelRecord::coloured(): a thermal-only voxel has
  // observations but none). Unknown for points built without it or read from a PLY without the
  // `coloured` property (files written before it): coloured() then guesses as it always did.
  std::optional<bool> rgbSampled;

  bool coloured() const { return rgbSampled ? *rgbSampled : observations > 0 && (rgb.x | rgb.y | rgb.z) != 0; }
};

}  // namespace thermomap::host
