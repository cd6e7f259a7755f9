// The mapping pipeline on short simulated walks, with the true trajectory as the pose source so
// these tests judge the mapping itself (the odometry has its own tests and the end-to-end CLI
// test runs it): geometry against the scene mesh, apparent temperature against what the thermal
// camera sees, colour, counters, and the redundancy cases (a camera failing mid-run).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "drivers/sim/playback.hpp"
#include "drivers/sim/recorder.hpp"
#include "host/anomalies.hpp"
#include "host/map_eval.hpp"
#include "host/map_export.hpp"
#include "host/mapping_pipeline.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::host {
namespace {

namespace fs = std::filesystem;
using drivers::sim::Sensor;

struct MappedRun {
  PipelineCounters counters;
  std::vector<MapPoint> points;
  std::vector<gpu::VoxelRecord> voxels;
  Accuracy accuracy;
  std::size_t frames = 0;
  PipelineQueue queue;
  gpu::VoxelMapCounters mapCounters;
};

Trajectory truthTrajectory(const drivers::sim::Simulator& sim) {
  std::vector<StampedPose> poses;
  for (int k = 0; k < sim.frameCount(Sensor::Imu); ++k) {
    const double t = sim.frameTime(Sensor::Imu, k);
    poses.push_back({sim.recordedStamp(Sensor::Imu, t), sim.T_W_I(t)});
  }
  return Trajectory(std::move(poses));
}

class MappingPipelineTest : public test::GpuTest {
 protected:
  MappedRun map(drivers::sim::SimOptions o, const std::string& name, const PipelineConfig& config = {},
                bool settleEach = false) {
    const drivers::sim::Simulator sim(o);
    const fs::path truth = fs::path(::testing::TempDir()) / ("thermomap_pipeline_" + name);
    fs::create_directories(truth);
    drivers::sim::writeGroundTruthTum(sim, (truth / "groundtruth.tum").string());
    drivers::sim::writeScenePly(sim, (truth / "scene.ply").string());
    drivers::sim::writeAnomaliesJson(sim, (truth / "anomalies_truth.json").string());
    MappingPipeline pipeline(context(), sim.rig(), config, makeGivenPoses(truthTrajectory(sim), sim.rig()));
    drivers::sim::playSequence(sim, [&](const drivers::SensorMessage& m) {
      pipeline.push(m);
      if (settleEach) pipeline.settle();
      return true;
    });
    pipeline.finish();
    MappedRun r;
    r.counters = pipeline.counters();
    r.frames = pipeline.framesProcessed();
    r.queue = pipeline.queue();
    r.mapCounters = pipeline.mapCounters();
    r.voxels = pipeline.downloadMap();
    r.points = compactMap(r.voxels, config.map.voxelSize);
    const auto anomalies = findAnomalies(r.voxels, config.map.voxelSize, config.anomalies);
    r.accuracy = evaluate(r.points, anomalies, &pipeline.trajectory(), truth);
    return r;
  }

  static drivers::sim::SimOptions shortWalk(double duration) {
    drivers::sim::SimOptions o;
    o.duration = duration;
    o.staticStart = 0.5;
    return o;
  }
};

TEST_F(MappingPipelineTest, MapsGeometryColourAndTemperatureOfAShortWalk) {
  const MappedRun r = map(shortWalk(2.0), "walk");
  EXPECT_EQ(r.counters.scansMapped, r.counters.scans);
  EXPECT_EQ(r.counters.fusedPairs, r.counters.rgbFrames);  // every frame found its partner
  EXPECT_EQ(r.counters.rgbOnlyFrames + r.counters.thermalOnlyFrames, 0u);
  EXPECT_EQ(r.counters.framesWithoutPose + r.counters.framesWithoutScan, 0u);
  EXPECT_GE(r.frames, 15u);
  ASSERT_GT(r.points.size(), 10000u);
  // Geometry: voxel centroids on the mesh (2 cm range noise averages down inside a 5 cm voxel).
  EXPECT_LT(r.accuracy.mapRms, 0.02);
  EXPECT_LT(r.accuracy.mapP95, 0.03);
  // Temperature through the thermal camera's own grid: most observed surface voxels within 1 K
  // of what the camera sees there (compactMap's points keep the camera's reading).
  EXPECT_GT(r.accuracy.temperatureVoxels, 5000u);
  EXPECT_GT(r.accuracy.apparentWithin1K, 0.9);
  // Colour: the map's RGB close to the noise-free levels.
  EXPECT_GT(r.accuracy.rgbVoxels, 5000u);
  EXPECT_LT(r.accuracy.rgbMae, 20.0);
  ASSERT_TRUE(r.accuracy.ateRmse.has_value());
  EXPECT_LT(*r.accuracy.ateRmse, 1e-6);  // the poses are the truth
}

// A frame's GPU work runs on while the pipeline takes the next messages; the map is the one of
// frames waited for one by one, bit for bit.
TEST_F(MappingPipelineTest, OverlappedGpuWorkGivesTheMapOfSettledFrames) {
  const MappedRun overlapped = map(shortWalk(1.5), "overlapped"), settled = map(shortWalk(1.5), "settled", {}, true);
  EXPECT_EQ(overlapped.frames, settled.frames);
  EXPECT_GE(overlapped.frames, 10u);
  ASSERT_EQ(overlapped.voxels.size(), settled.voxels.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < settled.voxels.size(); ++i) {
    const gpu::VoxelRecord &a = overlapped.voxels[i], &b = settled.voxels[i];
    differ += !(a.key == b.key && a.geo == b.geo && a.colour == b.colour && a.temp == b.temp && a.extra == b.extra &&
                a.time == b.time);
  }
  EXPECT_EQ(differ, 0u);
}

// A scan's geometry goes into the map once, whichever way it goes: with the next frame's first
// camera pass, or on its own when no frame takes it (here: both cameras dark all run).
TEST_F(MappingPipelineTest, EveryScanIsInsertedOnceWithOrWithoutFrames) {
  drivers::sim::SimOptions dark = shortWalk(1.5);
  dark.outages.push_back({Sensor::Rgb, 0.0, 10.0});
  dark.outages.push_back({Sensor::Thermal, 0.0, 10.0});
  const MappedRun withFrames = map(shortWalk(1.5), "with_frames"), alone = map(dark, "no_frames");
  EXPECT_GE(withFrames.frames, 10u);
  EXPECT_EQ(alone.frames, 0u);
  EXPECT_EQ(alone.counters.scansMapped, withFrames.counters.scansMapped);
  const auto geometry = [](const std::vector<gpu::VoxelRecord>& voxels) {
    std::map<std::uint64_t, glm::uvec4> g;
    for (const gpu::VoxelRecord& v : voxels) g[v.key] = v.geo;
    return g;
  };
  const auto a = geometry(withFrames.voxels), b = geometry(alone.voxels);
  ASSERT_GT(a.size(), 10000u);
  EXPECT_EQ(a.size(), b.size());
  std::size_t differ = 0;
  for (const auto& [key, geo] : a) {
    const auto it = b.find(key);
    differ += it == b.end() || it->second != geo;
  }
  EXPECT_EQ(differ, 0u);
}

TEST_F(MappingPipelineTest, MapVoxelsInViewAreColouredToo) {
  // The Avia's rosette covers part of the view per scan: with the map's voxels coloured as well,
  // voxels scanned earlier get samples from later frames.
  PipelineConfig every;  // every voxel in view, at any angle, with the scans' depth tolerance
  every.mapVoxelsEvery = 1;
  every.mapMaxIncidenceDeg = 90;
  every.mapDepthTolerance = every.colourise.depthTolerance;
  PipelineConfig none;
  none.mapVoxelsEvery = 0;
  const MappedRun scanOnly = map(shortWalk(2.0), "scan_only", none), withMap = map(shortWalk(2.0), "with_map", every);
  EXPECT_EQ(scanOnly.counters.mapVoxelPasses, 0u);
  EXPECT_EQ(withMap.counters.mapVoxelPasses, withMap.frames);
  EXPECT_GT(withMap.counters.mapVoxelsColoured, withMap.frames * 1000);
  EXPECT_EQ(withMap.voxels.size(), scanOnly.voxels.size());  // centroids add no voxels
  std::uint64_t samplesScan = 0, samplesMap = 0;
  for (const gpu::VoxelRecord& v : scanOnly.voxels) samplesScan += v.extra.w;
  for (const gpu::VoxelRecord& v : withMap.voxels) samplesMap += v.extra.w;
  EXPECT_GT(double(samplesMap), 1.5 * double(samplesScan));
  EXPECT_GT(withMap.accuracy.temperatureVoxels, scanOnly.accuracy.temperatureVoxels);
  EXPECT_GT(withMap.accuracy.apparentWithin1K, 0.9);
  EXPECT_LT(withMap.accuracy.rgbMae, 20.0);
  // The default passes (colourise.map_max_incidence_deg 45, map_depth_tolerance 0.005): only
  // voxels with a normal, not seen too obliquely; the scan passes are untouched (their points
  // carry no normal).
  PipelineConfig frontal;
  frontal.mapVoxelsEvery = 1;
  const MappedRun limited = map(shortWalk(2.0), "with_map_frontal", frontal);
  EXPECT_EQ(limited.counters.mapVoxelPasses, withMap.counters.mapVoxelPasses);
  // (Every centroid in the cone goes in: the normals are computed for those a camera sees, then.)
  EXPECT_EQ(limited.counters.mapVoxelsColoured, withMap.counters.mapVoxelsColoured);
  std::uint64_t samplesLimited = 0;
  for (const gpu::VoxelRecord& v : limited.voxels) samplesLimited += v.extra.w;
  EXPECT_LT(double(samplesLimited), 0.95 * double(samplesMap));
  EXPECT_GT(samplesLimited, samplesScan);
}

// DESIGN's rule, measured: a frame is one submission, whatever it carries (its scan's geometry,
// the fusion, both cameras, a map pass, the active region's count), and the loop waits on the GPU
// only for the one frame in flight. A scan that no frame takes (the cameras dark for a while) is
// a submission of its own; voxels leaving the active region are the one synchronous transfer.
TEST_F(MappingPipelineTest, EachFrameIsOneSubmissionAndTheLoopWaitsOnlyForTheFrameInFlight) {
  drivers::sim::SimOptions walk = shortWalk(2.0);
  walk.outages.push_back({Sensor::Rgb, 1.2, 1.6});
  walk.outages.push_back({Sensor::Thermal, 1.2, 1.6});
  PipelineConfig busy;
  busy.mapVoxelsEvery = 2;
  busy.activeRegionEvery = 3;
  const MappedRun r = map(walk, "submissions", busy);
  ASSERT_GE(r.frames, 10u);
  EXPECT_GE(r.counters.mapVoxelPasses, r.frames / 2);
  EXPECT_GT(r.counters.scanOnlySubmissions, 0u);
  EXPECT_GT(r.mapCounters.evictionsDeferred, 0u);  // the active region was counted, nothing left
  EXPECT_EQ(r.queue.submissions, r.frames + r.counters.scanOnlySubmissions);
  EXPECT_EQ(r.queue.hostWaits, 0u);
  EXPECT_EQ(r.queue.regionWaits, 0u);
  EXPECT_EQ(r.queue.frameWaits, r.queue.submissions);
  // A small active region: voxels leave (a synchronous rehash, counted apart), and still no frame waits.
  PipelineConfig small = busy;
  small.activeRadius = 4.0;
  small.evictMinShare = 0.0;
  const MappedRun e = map(walk, "submissions_evicting", small);
  EXPECT_GT(e.mapCounters.evicted, 0u);
  EXPECT_GT(e.queue.regionWaits, 0u);
  EXPECT_EQ(e.queue.hostWaits, 0u);
}

// colourise.map_voxels_every defaults to "auto": map passes every 10th frame on a GPU, every 20th
// on a CPU device (lavapipe), where each costs more.
TEST_F(MappingPipelineTest, DefaultMapPassesFollowTheDevice) {
  const drivers::sim::Simulator sim(shortWalk(1.0));
  const PipelineConfig defaults;
  ASSERT_EQ(defaults.mapVoxelsEvery, PipelineConfig::kMapVoxelsAuto);
  const MappingPipeline pipeline(context(), sim.rig(), defaults, makeGivenPoses(truthTrajectory(sim), sim.rig()));
  const bool cpu = context().device().type == gpu::DeviceType::Cpu;
  EXPECT_EQ(pipeline.mapVoxelsEvery(), cpu ? PipelineConfig::kAutoMapVoxelsEveryCpu : PipelineConfig::kAutoMapVoxelsEvery)
      << context().device().name;
  PipelineConfig explicitEvery;
  explicitEvery.mapVoxelsEvery = 3;
  const MappingPipeline three(context(), sim.rig(), explicitEvery, makeGivenPoses(truthTrajectory(sim), sim.rig()));
  EXPECT_EQ(three.mapVoxelsEvery(), 3);
}

// Every n-th frame has a map pass: the n-th, 2n-th, ..., not the first (its map holds hardly more
// than the scan that frame colours anyway).
TEST_F(MappingPipelineTest, MapPassesComeWithEveryNthFrame) {
  PipelineConfig third;
  third.mapVoxelsEvery = 3;
  const MappedRun r = map(shortWalk(1.0), "every_third", third);
  ASSERT_GE(r.frames, 4u);
  EXPECT_EQ(r.counters.mapVoxelPasses, r.frames / 3);
  EXPECT_GT(r.counters.mapVoxelsColoured, 0u);
}

TEST_F(MappingPipelineTest, ThermalCameraFailingMidRunLeavesRgbAndGeometry) {
  drivers::sim::SimOptions o = shortWalk(2.0);
  o.outages.push_back({Sensor::Thermal, 1.2, 3.0});
  const MappedRun r = map(o, "thermal_outage");
  EXPECT_GT(r.counters.fusedPairs, 3u);
  EXPECT_GT(r.counters.rgbOnlyFrames, 3u);
  EXPECT_EQ(r.counters.thermalOnlyFrames, 0u);
  // Voxels first seen after the thermal camera died have colour and no temperature; before it,
  // most observed voxels have both. (Times are ms since the first message.)
  std::size_t late = 0, lateWithTemperature = 0, lateColoured = 0, early = 0, earlyWithTemperature = 0;
  for (const gpu::VoxelRecord& v : r.voxels) {
    if (v.firstMs() > 1300) {
      ++late;
      lateWithTemperature += v.hasTemperature();
      lateColoured += v.coloured();
    } else if (v.firstMs() < 1100) {
      ++early;
      earlyWithTemperature += v.hasTemperature();
    }
  }
  EXPECT_GT(late, 500u);
  EXPECT_EQ(lateWithTemperature, 0u);
  EXPECT_GT(lateColoured, late / 3);  // the rest lie outside the RGB camera's view
  EXPECT_GT(earlyWithTemperature, early / 2);
  EXPECT_LT(r.accuracy.mapRms, 0.02);
  EXPECT_GT(r.accuracy.apparentWithin1K, 0.9);
}

TEST_F(MappingPipelineTest, RgbCameraFailingMidRunLeavesThermalAndGeometry) {
  drivers::sim::SimOptions o = shortWalk(2.0);
  o.outages.push_back({Sensor::Rgb, 1.2, 3.0});
  const MappedRun r = map(o, "rgb_outage");
  EXPECT_GT(r.counters.fusedPairs, 3u);
  EXPECT_GT(r.counters.thermalOnlyFrames, 3u);
  EXPECT_EQ(r.counters.rgbOnlyFrames, 0u);
  std::size_t late = 0, lateColoured = 0, lateWithTemperature = 0;
  for (const gpu::VoxelRecord& v : r.voxels)
    if (v.firstMs() != 0xffffffffu && v.firstMs() > 1300) {
      ++late;
      lateColoured += v.coloured();
      lateWithTemperature += v.hasTemperature();
    }
  EXPECT_GT(late, 500u);
  EXPECT_EQ(lateColoured, 0u);
  EXPECT_GT(lateWithTemperature, late / 3);  // the rest lie outside the thermal camera's view
  EXPECT_GT(r.accuracy.apparentWithin1K, 0.9);
  EXPECT_LT(r.accuracy.mapRms, 0.02);
}

}  // namespace
}  // namespace thermomap::host
