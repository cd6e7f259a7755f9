// The pipeline YAML: defaults, every section read, and one clear error per bad input.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "host/pipeline_config.hpp"

namespace thermomap::host {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parsePipelineYaml(yaml, "p.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PipelineConfig, DefaultsAndEverySection) {
  const PipelineConfig d = parsePipelineYaml("", "p.yaml");
  EXPECT_FLOAT_EQ(d.map.voxelSize, 0.05f);
  EXPECT_FLOAT_EQ(d.fusion.k, 1.5f);
  EXPECT_FLOAT_EQ(d.fusion.alpha, 0.6f);
  EXPECT_EQ(d.deblurIterations, 8);
  const PipelineConfig c = parsePipelineYaml(
      "map: {voxel_size: 0.1, active_radius: 30, evict_min_share: 0}\n"
      "fusion: {k: 2.0, alpha: 0.5, colormap: inferno, w_hot: 0.8}\n"
      "colourise: {depth_tolerance: 0.1, neighbourhood: 3, deblur_iterations: 0, map_voxels_every: 5, map_voxels: unobserved,\n"
      "            map_max_incidence_deg: 60, map_depth_tolerance: 0.01}\n"
      "frames: {pair_tolerance: 0.01}\n"
      "anomalies: {hot_probability: 0.6, min_voxels: 8, cold_delta_k: 2, cold_ring_delta_k: 1.5, cold_max_luminance_ratio: 0, hot_max_luminance_ratio: 2.5, merge_gap: 0.1,\n"
      "            line_delta_k: 0.3, line_below_k: 0.1, line_max_luminance_ratio: 0.9, line_min_length_m: 0.5}\n",
      "p.yaml");
  EXPECT_FLOAT_EQ(c.map.voxelSize, 0.1f);
  EXPECT_DOUBLE_EQ(c.activeRadius, 30);
  EXPECT_DOUBLE_EQ(c.evictMinShare, 0);
  EXPECT_DOUBLE_EQ(d.evictMinShare, 0.05);
  EXPECT_FLOAT_EQ(c.fusion.k, 2.0f);
  EXPECT_EQ(c.colormap, "inferno");
  EXPECT_NE(c.fusion.colormap, d.fusion.colormap);
  EXPECT_FLOAT_EQ(c.fusion.wHot, 0.8f);
  EXPECT_FLOAT_EQ(c.colourise.depthTolerance, 0.1f);
  EXPECT_EQ(c.colourise.neighbourhood, 3);
  EXPECT_EQ(c.deblurIterations, 0);
  EXPECT_EQ(c.mapVoxelsEvery, 5);
  EXPECT_EQ(c.mapVoxels, "unobserved");
  EXPECT_DOUBLE_EQ(c.mapMaxIncidenceDeg, 60);
  EXPECT_DOUBLE_EQ(d.mapMaxIncidenceDeg, 45);
  EXPECT_FLOAT_EQ(c.mapDepthTolerance, 0.01f);
  EXPECT_FLOAT_EQ(d.mapDepthTolerance, 0.005f);
  EXPECT_EQ(d.mapVoxelsEvery, PipelineConfig::kMapVoxelsAuto);
  EXPECT_EQ(d.mapVoxelsEveryOn(gpu::DeviceType::Cpu), PipelineConfig::kAutoMapVoxelsEveryCpu);
  EXPECT_EQ(d.mapVoxelsEveryOn(gpu::DeviceType::Discrete), PipelineConfig::kAutoMapVoxelsEvery);
  EXPECT_EQ(d.mapVoxelsEveryOn(gpu::DeviceType::Integrated), PipelineConfig::kAutoMapVoxelsEvery);
  EXPECT_EQ(c.mapVoxelsEveryOn(gpu::DeviceType::Cpu), 5);  // a number is taken as given on every device
  EXPECT_EQ(parsePipelineYaml("colourise: {map_voxels_every: auto}", "p.yaml").mapVoxelsEvery, PipelineConfig::kMapVoxelsAuto);
  EXPECT_EQ(parsePipelineYaml("colourise: {map_voxels_every: 0}", "p.yaml").mapVoxelsEveryOn(gpu::DeviceType::Discrete), 0);
  EXPECT_DOUBLE_EQ(c.pairToleranceS, 0.01);
  EXPECT_DOUBLE_EQ(c.anomalies.hotProbability, 0.6);
  EXPECT_EQ(c.anomalies.minVoxels, 8);
  EXPECT_DOUBLE_EQ(c.anomalies.coldRingDeltaK, 1.5);
  EXPECT_DOUBLE_EQ(c.anomalies.mergeGap, 0.1);
  EXPECT_DOUBLE_EQ(c.anomalies.coldMaxLuminanceRatio, 0.0);
  EXPECT_DOUBLE_EQ(c.anomalies.hotMaxLuminanceRatio, 2.5);
  EXPECT_DOUBLE_EQ(d.anomalies.hotMaxLuminanceRatio, 1.6);
  EXPECT_DOUBLE_EQ(c.anomalies.ringM, 0.5);
  EXPECT_DOUBLE_EQ(c.anomalies.hotRingDeltaK, 2.0);
  EXPECT_DOUBLE_EQ(c.anomalies.lineDeltaK, 0.3);
  EXPECT_DOUBLE_EQ(c.anomalies.lineBelowK, 0.1);
  EXPECT_DOUBLE_EQ(c.anomalies.lineMaxLuminanceRatio, 0.9);
  EXPECT_DOUBLE_EQ(c.anomalies.lineMinLengthM, 0.5);
  EXPECT_DOUBLE_EQ(d.anomalies.lineMinLengthM, 0.3);
}

TEST(PipelineConfig, BadInputNamesTheFileAndField) {
  EXPECT_NE(errorOf("map: {voxel_sise: 0.1}").find("p.yaml: map.voxel_sise: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("mapp: {}").find("mapp: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("map: {voxel_size: fine}").find("map.voxel_size: has a bad value 'fine'"), std::string::npos);
  EXPECT_NE(errorOf("map: {voxel_size: -1}").find("map.voxel_size"), std::string::npos);
  EXPECT_NE(errorOf("map: {evict_min_share: 1}").find("map.evict_min_share: must be in [0, 1)"), std::string::npos);
  EXPECT_NE(errorOf("fusion: {colormap: rainbow}").find("fusion.colormap"), std::string::npos);
  EXPECT_NE(errorOf("anomalies: {hot_probability: 2}").find("anomalies.hot_probability"), std::string::npos);
  EXPECT_NE(errorOf("anomalies: {ring_m: 0}").find("anomalies.ring_m"), std::string::npos);
  EXPECT_NE(errorOf("anomalies: {hot_max_luminance_ratio: -1}").find("anomalies.hot_max_luminance_ratio"), std::string::npos);
  EXPECT_NE(errorOf("colourise: {map_voxels_every: -1}").find("p.yaml: colourise.map_voxels_every: has a bad value '-1'"),
            std::string::npos);
  EXPECT_NE(errorOf("colourise: {map_voxels_every: often}").find("colourise.map_voxels_every: has a bad value 'often'"),
            std::string::npos);
  EXPECT_NE(errorOf("colourise: {map_voxels_every: 2.5}").find("colourise.map_voxels_every"), std::string::npos);
  EXPECT_NE(errorOf("colourise: {map_max_incidence_deg: 0}").find("colourise.map_max_incidence_deg: must be in (0, 90]"),
            std::string::npos);
  EXPECT_NE(errorOf("colourise: {map_depth_tolerance: 0}").find("colourise.map_depth_tolerance: must be positive"),
            std::string::npos);
  EXPECT_NE(errorOf("colourise: {map_voxels: some}").find("colourise.map_voxels: must be unobserved or all"), std::string::npos);
  EXPECT_NE(errorOf("anomalies: {line_max_luminance_ratio: 0}").find("anomalies.line_max_luminance_ratio"), std::string::npos);
  EXPECT_NE(errorOf("anomalies: {line_min_length_m: -1}").find("anomalies.line_min_length_m"), std::string::npos);
  EXPECT_NE(errorOf("colourise: {deblur_iterations: -1}").find("p.yaml: colourise.deblur_iterations: must be 0..64"),
            std::string::npos);
  EXPECT_NE(errorOf("map: [1, 2").find("p.yaml: not valid YAML"), std::string::npos);
}

}  // namespace
}  // namespace thermomap::host
