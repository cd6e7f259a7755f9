#pragma once
// The mapper: sensor messages in, a coloured thermal voxel map out. IMU and scans go to the pose
// source (odometry or a given trajectory); every deskewed scan's geometry goes into the GPU voxel
// map; every camera frame, once the poses cover its time, is fused (RGB + thermal pair) and
// colours the latest scan through both cameras: RGB through the visible camera, temperature and
// the hot mask through the thermal camera's own grid (no parallax). A frame without its partner
// still colours (RGB only, or thermal only), so the map goes on when a camera fails.
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.hpp"
#include "core/trajectory.hpp"
#include "drivers/recorded_thermal_status.hpp"
#include "drivers/sensor_message.hpp"
#include "drivers/sensor_sync.hpp"
#include "gpu/voxel_map.hpp"
#include "gpu/voxel_store.hpp"
#include "host/pipeline_config.hpp"
#include "host/pose_source.hpp"

namespace thermomap::gpu {
class Context;
}

namespace thermomap::host {

class EvidenceKeeper;

struct StageTiming {
  double cpuMs = 0, gpuMs = 0;  // totals
  std::uint64_t calls = 0;
};

struct PipelineCounters {
  std::uint64_t imuSamples = 0, scans = 0, scansMapped = 0, degenerateScans = 0;
  std::uint64_t rgbFrames = 0, thermalFrames = 0;            // received
  std::uint64_t fusedPairs = 0, rgbOnlyFrames = 0, thermalOnlyFrames = 0;
  std::uint64_t framesWithoutPose = 0, framesWithoutScan = 0;  // dropped, counted
  std::uint64_t mapVoxelPasses = 0, mapVoxelsColoured = 0;     // colourise.map_voxels_every: passes, centroids sent
  std::uint64_t scanOnlySubmissions = 0;  // a scan's geometry in a submission of its own (no frame took it)
  // Active-region updates again with a smaller radius: the table at map.gpu_budget_mb was nearly full.
  std::uint64_t activeRegionShrinks = 0;
  // Thermal frames skipped as repeats during a flat-field correction: flagged by the camera's
  // recorded status, or (without one) found identical to the previous frame.
  std::uint64_t ffcFramesSkipped = 0, frozenFramesDetected = 0;
  std::map<std::string, std::uint64_t> skipped;                // reason -> count (sources included)
};

// The GPU queue's work from the pipeline's start to the end of finish(): submissions, and CPU
// waits on the GPU by why. hostWaits are those inside the frame loop other than the two below
// (DESIGN: none); frameWaits wait for the one frame in flight before the next touches its buffers;
// regionWaits are the active region's streaming when voxels leave or come back (a rehash).
struct PipelineQueue {
  std::uint64_t submissions = 0, hostWaits = 0, frameWaits = 0, regionWaits = 0;
};

// The voxel map's memory: every GPU buffer of its table, its slots, the voxels on the GPU (as of
// the last sync) and in the store; the most GPU memory the table took (after a frame) and the
// most RAM the store's voxels took (gpu::VoxelStore::peakBytes).
struct MapMemory {
  std::size_t gpuBytes = 0, slots = 0, gpuVoxels = 0, hostStoreVoxels = 0;
  std::size_t peakGpuBytes = 0, peakHostBytes = 0;
};

class MappingPipeline {
 public:
  // The voxels outside the active region go to `store` (default: RAM).
  MappingPipeline(gpu::Context& context, const Rig& rig, const PipelineConfig& config,
                  std::unique_ptr<PoseSource> poses, std::unique_ptr<gpu::VoxelStore> store = nullptr);
  ~MappingPipeline();
  MappingPipeline(const MappingPipeline&) = delete;
  MappingPipeline& operator=(const MappingPipeline&) = delete;

  // Messages on the rig's topics (others are counted and ignored), in recorded-stamp order up to
  // the sync's latency bound. Taken by value: move a message in to spare the copy of its image.
  void push(drivers::SensorMessage message);
  void finish();  // processes what is still buffered
  // A frame's GPU work runs on while push() returns (the next scan's odometry overlaps it) and is
  // waited for when the pipeline next needs the GPU; settle() waits for it now.
  void settle();
  // The thermal camera's recorded flat-field correction states, before the first message: the
  // frames they flag are skipped. Without them (or with none recorded) a frame that repeats the
  // previous one is (host/src/pipeline/frozen_frames.hpp).
  void setThermalStatus(drivers::RecordedThermalStatus status);
  bool thermalStatusRecorded() const;

  const PipelineCounters& counters() const;
  gpu::VoxelMapCounters mapCounters() const;
  MapMemory mapMemory() const;
  PipelineQueue queue() const;
  // The one merger every message goes through: a live input declares its streams on it
  // (drivers::SensorSync::setLiveStreams) before its first message.
  drivers::SensorSync& sync();
  const drivers::SensorSync& sync() const;
  const std::map<std::string, StageTiming>& stages() const;
  const Trajectory& trajectory() const;  // T_W_I per mapped scan
  std::size_t framesProcessed() const;   // camera frame events (pairs count once)
  std::vector<gpu::VoxelRecord> downloadMap() const;
  // After finish(): every voxel on the GPU goes to the store, which commits (a tile store then
  // holds the whole map); mapMemory() keeps what it was before (the store's peak aside).
  void flushMapToStore();
  Nanoseconds mapEpoch() const;  // the voxel map's time base (its first message)
  // Before the first message, to continue a killed run's store: the same input is given again
  // from its start; the first `jobs` GPU submissions only rebuild the odometry's and the
  // fusion's state (their map work is in the store), then the store's copy of the GPU's voxels
  // (`resident`) goes back to the GPU and the mapping goes on from there. Each active-region
  // update notes the submissions made so far (the store's checkpoint_jobs) for the next resume.
  // `epoch`: the store's map epoch; an input whose first stamp differs is an InputError.
  void resumeAt(std::uint64_t jobs, std::vector<gpu::VoxelRecord> resident, std::optional<Nanoseconds> epoch);
  const PipelineConfig& config() const;
  const std::string& poseSourceName() const;
  Eigen::Matrix3d levelling() const;  // the pose source's R_G_W (PoseSource::levelling)
  int mapVoxelsEvery() const;  // colourise.map_voxels_every as this device runs it (0: no map passes)
  // The camera views kept of anomaly candidates (host/camera_evidence.hpp); null with evidence.every 0.
  const EvidenceKeeper* evidence() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::host
