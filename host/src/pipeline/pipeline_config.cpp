#include "host/pipeline_config.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/yaml_section.hpp"
#include "core/colormap.hpp"

namespace thermomap::host {
namespace {

void fail(const std::string& field, const std::string& why) { throw InputError(field + ": " + why); }

void readMapSection(Section m, PipelineConfig& c) {
  m.read("voxel_size", c.map.voxelSize);
  m.read("initial_capacity", c.map.initialCapacity);
  m.read("max_load", c.map.maxLoad);
  m.read("active_radius", c.activeRadius);
  m.read("active_region_every", c.activeRegionEvery);
  m.read("evict_min_share", c.evictMinShare);
  m.read("refine_centroids", c.refineCentroids);
  m.read("store", c.store.onDisk);
  m.read("tile_size", c.store.tileSize);
  m.read("host_budget_mb", c.store.hostBudgetMb);
  m.read("gpu_budget_mb", c.store.gpuBudgetMb);
  m.read("store_max_mb", c.store.maxMb);
  int maxPoints = static_cast<int>(c.isolated.maxPoints);
  m.read("isolated_max_points", maxPoints);
  m.read("isolated_min_neighbours", c.isolated.minNeighbours);
  if (maxPoints < 0) fail("map.isolated_max_points", "must be 0 (off) or more");
  if (c.isolated.minNeighbours < 1 || c.isolated.minNeighbours > 26) fail("map.isolated_min_neighbours", "must be in [1, 26]");
  c.isolated.maxPoints = static_cast<std::uint32_t>(maxPoints);
  m.finish();
}

void readFusionSection(Section f, PipelineConfig& c) {
  gpu::FusionConfig& z = c.fusion;
  f.read("k", z.k);
  f.read("percentile_range", z.percentileRange);
  f.read("p_low", z.pLow);
  f.read("p_high", z.pHigh);
  f.read("fixed_min", z.fixedMin);
  f.read("fixed_max", z.fixedMax);
  f.read("alpha", z.alpha);
  double gap = double(z.resetGapNs) * 1e-9;
  f.read("reset_gap", gap);
  z.resetGapNs = std::int64_t(gap * 1e9);
  f.read("per_pixel_weight", z.perPixelWeight);
  f.read("w_hot", z.wHot);
  f.read("w_base", z.wBase);
  f.read("w_global", z.wGlobal);
  f.read("min_region_area", z.minRegionArea);
  f.read("scene_depth", z.sceneDepth);
  f.read("colormap", c.colormap);
  try {
    z.colormap = colormapLut(parseColormap(c.colormap));
  } catch (const std::exception& e) {
    f.fail(f.field("colormap"), e.what());
  }
  f.finish();
}

// colourise.map_voxels_every: a count of frames, or "auto"; left as it is when absent.
void readMapVoxelsEvery(Section& s, int& mapVoxelsEvery) {
  std::string every;
  s.read("map_voxels_every", every);
  if (every == "auto") {
    mapVoxelsEvery = PipelineConfig::kMapVoxelsAuto;
  } else if (!every.empty()) {
    const char* end = every.data() + every.size();
    const auto [stop, error] = std::from_chars(every.data(), end, mapVoxelsEvery);
    if (error != std::errc() || stop != end || mapVoxelsEvery < 0)
      s.fail(s.field("map_voxels_every"), "has a bad value '" + every + "' (a count of frames >= 0, or auto)");
  }
}

void readColouriseSection(Section s, PipelineConfig& c) {
  gpu::ColouriseSettings& z = c.colourise;
  s.read("min_range", z.minRange);
  s.read("max_range", z.maxRange);
  s.read("depth_tolerance", z.depthTolerance);
  s.read("neighbourhood", z.neighbourhood);
  s.read("border_margin", z.borderMargin);
  s.read("range_weight_scale", z.rangeWeightScale);
  s.read("deblur_iterations", c.deblurIterations);
  readMapVoxelsEvery(s, c.mapVoxelsEvery);
  s.read("map_voxels", c.mapVoxels);
  s.read("map_max_incidence_deg", c.mapMaxIncidenceDeg);
  s.read("map_depth_tolerance", c.mapDepthTolerance);
  s.finish();
}

void readFramesSection(Section s, PipelineConfig& c) {
  s.read("pair_tolerance", c.pairToleranceS);
  s.finish();
}

void readAnomaliesSection(Section s, AnomalyConfig& a) {
  s.read("hot_probability", a.hotProbability);
  s.read("hot_strong_delta_k", a.hotStrongDeltaK);
  s.read("hot_delta_k", a.hotDeltaK);
  s.read("min_observations", a.minObservations);
  s.read("min_voxels", a.minVoxels);
  s.read("merge_gap", a.mergeGap);
  s.read("cold_delta_k", a.coldDeltaK);
  s.read("cold_radius", a.coldRadius);
  s.read("cold_max_curvature", a.coldMaxCurvature);
  s.read("cold_min_coherence", a.coldMinCoherence);
  s.read("ring_m", a.ringM);
  s.read("hot_ring_delta_k", a.hotRingDeltaK);
  s.read("cold_ring_delta_k", a.coldRingDeltaK);
  s.read("cold_max_luminance_ratio", a.coldMaxLuminanceRatio);
  s.read("hot_max_luminance_ratio", a.hotMaxLuminanceRatio);
  s.read("line_delta_k", a.lineDeltaK);
  s.read("line_below_k", a.lineBelowK);
  s.read("line_max_luminance_ratio", a.lineMaxLuminanceRatio);
  s.read("line_min_length_m", a.lineMinLengthM);
  s.finish();
}

void readEvidenceSection(Section s, EvidenceConfig& e) {
  int candidates = int(e.maxCandidates);
  s.read("max_candidates", candidates);
  e.maxCandidates = std::size_t(std::max(0, candidates));
  s.read("every", e.every);
  s.read("hot_k", e.hotK);
  s.read("cold_k", e.coldK);
  s.finish();
}

// radiometry.reflected_temperature: degrees C, or "auto".
void readRadiometrySection(Section s, RadiometryConfig& r) {
  s.read("emissivity", r.emissivity);
  std::string reflected;
  s.read("reflected_temperature", reflected);
  if (!reflected.empty() && reflected != "auto") {
    double value = 0;
    s.read("reflected_temperature", value);
    r.reflectedC = value;
  } else if (reflected == "auto") {
    r.reflectedC.reset();
  }
  s.finish();
}

}  // namespace

std::size_t MapStoreConfig::hostBudgetBytes() const {
  if (hostBudgetMb > 0) return static_cast<std::size_t>(hostBudgetMb * 1048576.0);
  std::ifstream meminfo("/proc/meminfo");
  std::string line;
  while (std::getline(meminfo, line)) {
    unsigned long long kb = 0;
    if (std::sscanf(line.c_str(), "MemTotal: %llu kB", &kb) == 1)
      return std::min<std::size_t>(static_cast<std::size_t>(kb) * 1024 / 4, std::size_t(4) << 30);
  }
  return std::size_t(1) << 30;  // no /proc: 1 GiB
}

void PipelineConfig::validate() const {
  if (!(map.voxelSize > 0.005f && map.voxelSize <= 10.0f)) fail("map.voxel_size", "must be in (0.005, 10] m");
  if (!(map.maxLoad > 0.1 && map.maxLoad < 0.95)) fail("map.max_load", "must be in (0.1, 0.95)");
  if (!(activeRadius > 0)) fail("map.active_radius", "must be positive");
  if (activeRegionEvery < 1) fail("map.active_region_every", "must be at least 1");
  if (!(evictMinShare >= 0 && evictMinShare < 1)) fail("map.evict_min_share", "must be in [0, 1)");
  const double voxel = map.voxelSize;
  if (!(store.tileSize >= 2 * voxel && store.tileSize <= 4096 * voxel))
    fail("map.tile_size", "must be 2 to 4096 voxels");
  if (!(store.hostBudgetMb >= 0)) fail("map.host_budget_mb", "must be 0 (auto) or more");
  if (!(store.gpuBudgetMb >= 0)) fail("map.gpu_budget_mb", "must be 0 (auto) or more");
  if (!(store.maxMb >= 0)) fail("map.store_max_mb", "must be 0 (none) or more");
  if (!(pairToleranceS >= 0 && pairToleranceS < 1)) fail("frames.pair_tolerance", "must be in [0, 1) s");
  if (!(colourise.minRange >= 0 && colourise.maxRange > colourise.minRange))
    fail("colourise.max_range", "must be above colourise.min_range >= 0");
  if (!(colourise.depthTolerance > 0)) fail("colourise.depth_tolerance", "must be positive");
  if (colourise.neighbourhood < 0 || colourise.neighbourhood > 8) fail("colourise.neighbourhood", "must be 0..8");
  if (deblurIterations < 0 || deblurIterations > 64) fail("colourise.deblur_iterations", "must be 0..64");
  if (mapVoxelsEvery < 0 && mapVoxelsEvery != kMapVoxelsAuto)
    fail("colourise.map_voxels_every", "must not be negative (0: never, or auto)");
  if (!(mapDepthTolerance > 0)) fail("colourise.map_depth_tolerance", "must be positive");
  if (!(mapMaxIncidenceDeg > 0 && mapMaxIncidenceDeg <= 90))
    fail("colourise.map_max_incidence_deg", "must be in (0, 90] degrees");
  if (mapVoxels != "unobserved" && mapVoxels != "all")
    fail("colourise.map_voxels", "must be unobserved or all, not '" + mapVoxels + "'");
  if (evidence.every < 0) fail("evidence.every", "must not be negative (0: off)");
  if (!(evidence.hotK > 0)) fail("evidence.hot_k", "must be positive");
  if (!(evidence.coldK > 0)) fail("evidence.cold_k", "must be positive");
  if (!(anomalies.hotProbability > 0 && anomalies.hotProbability <= 1)) fail("anomalies.hot_probability", "must be in (0, 1]");
  if (!(anomalies.hotStrongDeltaK > 0)) fail("anomalies.hot_strong_delta_k", "must be positive");
  if (anomalies.minObservations < 1) fail("anomalies.min_observations", "must be at least 1");
  if (anomalies.minVoxels < 1) fail("anomalies.min_voxels", "must be at least 1");
  if (!(anomalies.mergeGap >= 0 && anomalies.mergeGap <= 2)) fail("anomalies.merge_gap", "must be in [0, 2] m");
  if (!(anomalies.hotDeltaK >= 0)) fail("anomalies.hot_delta_k", "must not be negative");
  if (!(anomalies.coldDeltaK > 0)) fail("anomalies.cold_delta_k", "must be positive");
  if (!(anomalies.coldRadius > 0)) fail("anomalies.cold_radius", "must be positive");
  if (!(anomalies.coldMaxCurvature >= 0 && anomalies.coldMaxCurvature <= 1.0f / 3.0f))
    fail("anomalies.cold_max_curvature", "must be in [0, 1/3]");
  if (!(anomalies.coldMinCoherence >= 0 && anomalies.coldMinCoherence <= 1)) fail("anomalies.cold_min_coherence", "must be in [0, 1]");
  if (!(anomalies.ringM > 0)) fail("anomalies.ring_m", "must be positive");
  if (!(anomalies.hotRingDeltaK >= 0)) fail("anomalies.hot_ring_delta_k", "must not be negative");
  if (!(anomalies.coldRingDeltaK >= 0)) fail("anomalies.cold_ring_delta_k", "must not be negative");
  if (!(anomalies.coldMaxLuminanceRatio >= 0)) fail("anomalies.cold_max_luminance_ratio", "must not be negative (0: off)");
  if (!(anomalies.hotMaxLuminanceRatio >= 0)) fail("anomalies.hot_max_luminance_ratio", "must not be negative (0: off)");
  if (!(anomalies.lineDeltaK >= 0)) fail("anomalies.line_delta_k", "must not be negative");
  if (!(anomalies.lineBelowK >= 0)) fail("anomalies.line_below_k", "must not be negative");
  if (!(anomalies.lineMaxLuminanceRatio > 0)) fail("anomalies.line_max_luminance_ratio", "must be positive");
  if (!(anomalies.lineMinLengthM >= 0)) fail("anomalies.line_min_length_m", "must not be negative (0: no lines)");
  if (!(radiometry.emissivity > 0 && radiometry.emissivity <= 1)) fail("radiometry.emissivity", "must be in (0, 1]");
  if (radiometry.reflectedC && !(std::isfinite(*radiometry.reflectedC) && *radiometry.reflectedC > -273.15))
    fail("radiometry.reflected_temperature", "must be above -273.15 degrees C (or auto)");
  fusion.validate();
}

int PipelineConfig::mapVoxelsEveryOn(gpu::DeviceType device) const {
  if (mapVoxelsEvery != kMapVoxelsAuto) return mapVoxelsEvery;
  return device == gpu::DeviceType::Cpu ? kAutoMapVoxelsEveryCpu : kAutoMapVoxelsEvery;
}

PipelineConfig parsePipelineYaml(const std::string& text, const std::string& source) {
  PipelineConfig c;
  c.fusion.colormap = colormapLut(parseColormap(c.colormap));
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": not valid YAML: " + e.what());
  }
  if (!root || root.IsNull()) return c;
  Section top(root, "", source);
  if (top.has("map")) readMapSection(top.child("map"), c);
  if (top.has("fusion")) readFusionSection(top.child("fusion"), c);
  if (top.has("colourise")) readColouriseSection(top.child("colourise"), c);
  if (top.has("frames")) readFramesSection(top.child("frames"), c);
  if (top.has("anomalies")) readAnomaliesSection(top.child("anomalies"), c.anomalies);
  if (top.has("radiometry")) readRadiometrySection(top.child("radiometry"), c.radiometry);
  if (top.has("evidence")) readEvidenceSection(top.child("evidence"), c.evidence);
  top.finish();
  try {
    c.validate();
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
  return c;
}

PipelineConfig readPipelineYaml(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open the pipeline config");
  std::stringstream text;
  text << in.rdbuf();
  return parsePipelineYaml(text.str(), path.string());
}

}  // namespace thermomap::host
