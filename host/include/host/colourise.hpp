#pragma once
// Single-frame colourisation from files (`thermomap colourise`): a LiDAR cloud (the world frame
// is the LiDAR frame), an RGB image with its camera and T_camera_lidar, optionally a thermal
// image with its own camera and extrinsic, into a GpuVoxelMap.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <vector>

#include "core/camera_model.hpp"
#include "gpu/colouriser.hpp"
#include "gpu/stream.hpp"
#include "gpu/voxel_map.hpp"

namespace thermomap::host {

struct ColouriseFiles {
  std::filesystem::path cloud, image, camera, extrinsic;
  std::filesystem::path thermal, thermalCamera, thermalExtrinsic;  // optional, all three together
  // T = scale * value + offset, each defaulting on its own by the image's depth: 8-bit scale 1,
  // offset 0; 16-bit scale 0.01, offset -273.15 (centikelvin). Given without a thermal image, they
  // and hotThreshold are a UsageError.
  std::optional<double> thermalScale, thermalOffset;
  std::optional<double> hotThreshold;  // thermal: hot label where T >= threshold
};

struct ColouriseInputs {
  std::vector<glm::vec4> points;  // LiDAR frame = world frame
  CameraModel camera;
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  std::vector<std::uint32_t> rgb;  // RGBA8, R in the low byte
  std::optional<CameraModel> thermalCamera;
  Eigen::Isometry3d T_W_T = Eigen::Isometry3d::Identity();
  std::vector<float> temperature;     // thermal grid, degrees C
  std::vector<std::uint32_t> hotLabel;  // thermal grid (empty without a threshold)
};

ColouriseInputs loadColouriseInputs(const ColouriseFiles& files);

struct ColouriseResult {
  std::vector<gpu::VoxelRecord> voxels;
  gpu::VoxelMapCounters counters;         // the map's totals (points counted by both cameras' passes)
  gpu::VoxelMapCounters rgbCounters;      // the RGB camera's pass: the scan's points, once
  std::optional<gpu::VoxelMapCounters> thermalCounters;  // the thermal camera's pass
  std::vector<gpu::StageTime> stages;
};

ColouriseResult colourise(gpu::Context& context, const ColouriseInputs& inputs, float voxelSize,
                          const gpu::ColouriseSettings& settings);

}  // namespace thermomap::host
