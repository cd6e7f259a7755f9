#include "host/mapping_pipeline.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <optional>

#include "core/error.hpp"
#include "gpu/colouriser.hpp"
#include "gpu/context.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_deblur.hpp"
#include "gpu/thermal_fusion.hpp"
#include "gpu/visible_format.hpp"
#include "gpu/voxel_store.hpp"
#include "host/camera_evidence.hpp"
#include "drivers/sensor_sync.hpp"
#include "frame_pairer.hpp"
#include "frozen_frames.hpp"

namespace thermomap::host {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

// A camera that has sent nothing for this long is taken as failed: frames of the other camera
// stop waiting for a partner.
constexpr Nanoseconds kPartnerTimeout = 500'000'000;

// map.gpu_budget_mb as the table's largest capacity: the table (at most 84 bytes a slot, the
// 32-bit insertion path's) and the copy beside it while it grows or streams out (a CPU device
// keeps that copy for the next update) fit in the budget.
gpu::VoxelMapConfig withinGpuBudget(const PipelineConfig& config) {
  gpu::VoxelMapConfig c = config.map;
  if (config.store.gpuBudgetMb <= 0) return c;
  constexpr double kBytesPerSlotAndCopy = 2 * 84;
  const auto slots = static_cast<std::size_t>(config.store.gpuBudgetMb * 1048576.0 / kBytesPerSlotAndCopy);
  c.maxCapacity = std::bit_floor(std::max<std::size_t>(slots, 64));
  if (c.maxCapacity < c.initialCapacity) c.initialCapacity = c.maxCapacity;
  return c;
}

gpu::FusionConfig fusionFor(const Rig& rig, gpu::FusionConfig c) {
  // The mapper samples only the raw RGB frame and the thermal-grid products: no registration
  // into the visible grid, and the threshold's statistics over the whole thermal view.
  c.visibleGridProducts = false;
  if (rig.thermal.encoding == PixelFormat::Gray16) {
    c.radiometry.model = gpu::RadiometricModel::Linear;
    c.radiometry.gain = rig.radiometry.gain;
    c.radiometry.offset = rig.radiometry.offset;
  } else {
    c.radiometry.model = gpu::RadiometricModel::Identity;
  }
  return c;
}

gpu::ColouriseSettings samplesOnly(gpu::ColouriseSettings s, std::vector<float> temperatureKernel) {
  s.insertGeometry = false;
  s.temperatureKernel = std::move(temperatureKernel);
  return s;
}

gpu::ColouriseSettings withGeometry(gpu::ColouriseSettings s) {
  s.insertGeometry = true;
  return s;
}

// A map pass's settings: a camera's, with the incidence limit and the passes' depth tolerance; with
// the limit, the voxels' normals are deferred (GpuVoxelMap::CentreNormals::Deferred: computed
// for those a camera sees, on the depth pass that recordVisible made) and required.
gpu::ColouriseSettings mapPass(gpu::ColouriseSettings s, const PipelineConfig& config) {
  s.maxIncidenceDeg = float(config.mapMaxIncidenceDeg);
  s.depthTolerance = config.mapDepthTolerance;
  s.requireNormal = s.reuseDepthPass = config.mapMaxIncidenceDeg < 90.0;
  s.stagePrefix = "map ";
  return s;
}

}  // namespace

struct MappingPipeline::Impl {
  gpu::Context& ctx;
  Rig rig;
  PipelineConfig cfg;
  std::unique_ptr<PoseSource> poses;
  std::string poseName;
  Eigen::Isometry3d T_I_C, T_I_T;  // cameras in the IMU frame
  // Made with the pipeline (its table's first touch costs a quarter of a second on lavapipe, which
  // a live run must not spend on its first message); its epoch becomes the first message's stamp.
  gpu::GpuVoxelMap voxelMap;
  bool epochSet = false;
  gpu::Stream stream;
  gpu::ThermalFusion fusion;
  // The cameras' sample settings (set once: no allocation per frame): no geometry, and the thermal
  // samples through the deblur kernel; the ...WithScan ones also insert the scan's geometry (the
  // frame's first camera call carries it: one hash lookup per point instead of two); the map
  // passes' add the incidence limit and their own depth tolerance.
  gpu::ColouriseSettings visibleSamples, thermalSamples, visibleWithScan, thermalWithScan;
  int mapPassEvery;  // colourise.map_voxels_every on this device ("auto" resolved)
  gpu::ColouriseSettings visibleMapSamples, thermalMapSamples;
  std::size_t maxPoints;
  std::optional<gpu::Colouriser> visibleCol, thermalCol;
  // colourise.map_voxels_every: the map's centroids and colourisers of their capacity (grown with the map).
  std::optional<gpu::Buffer<glm::vec4>> centresBuf;
  std::optional<gpu::Colouriser> visibleMapCol, thermalMapCol;
  std::optional<gpu::Buffer<glm::vec4>> scanBuf;
  // The latest posed scan in scanBuf, and whether its geometry is in the map yet.
  struct LatestScan {
    std::size_t count = 0;
    Nanoseconds stamp = 0;
    bool inMap = true;
  } scan;
  bool haveScan = false;
  gpu::Buffer<std::uint32_t> rgbOnly;
  std::vector<glm::vec4> pointScratch;

  drivers::SensorSync sync;  // clock offsets, time order, frames held until the poses cover them
  FramePairer pairer;
  Nanoseconds lastRgb = -1, lastThermal = -1;
  FrozenFrameFilter frozen;  // thermal frames repeated during a flat-field correction
  std::optional<EvidenceKeeper> evidence;  // the best views of anomaly candidates (evidence.*)

  PipelineCounters counters;
  std::map<std::string, StageTiming> stages;
  Trajectory trajectory;
  std::size_t frames = 0, scansSinceRegion = 0;
  std::optional<Eigen::Vector3d> regionDue;  // the active region's centre, counted in the next submission
  double activeRadius;  // map.active_radius, smaller while the table at its largest is nearly full
  struct InFlightFrame {
    double recordMs;    // CPU time to record it
    const char* stage;  // its stage name
    bool frame;         // a camera frame (else a scan's geometry alone)
    bool mapPass;       // it counted the map's centroids in view
    std::optional<Eigen::Vector3d> regionCentre;  // it counted the voxels outside this active region
  };
  std::optional<InFlightFrame> inFlight;  // a submission not yet waited for
  // The queue's counters when the pipeline was made, and the waits that are not inside a frame:
  // for the one frame in flight, and the active region's streaming when voxels leave or return.
  gpu::QueueCounters queueAtStart;
  std::uint64_t frameWaits = 0, regionWaits = 0;
  std::size_t peakGpuBytes = 0;             // the map's, after each frame
  std::uint64_t jobs = 0;                   // GPU submissions made
  std::optional<std::uint64_t> resumeJobs;  // resumeAt: the submissions whose map work is in the store
  std::vector<gpu::VoxelRecord> resumeResident;
  std::optional<Nanoseconds> resumeEpoch;  // the store's map epoch: the input's first stamp must give it
  std::optional<MapMemory> memoryAtFlush;   // as it was before flushMapToStore emptied the GPU
  std::optional<PipelineQueue> queueAtFinish;

  PipelineQueue queue() const {
    if (queueAtFinish) return *queueAtFinish;
    const gpu::QueueCounters now = ctx.queueCounters();
    const std::uint64_t waits = now.hostWaits - queueAtStart.hostWaits;
    return {now.submissions - queueAtStart.submissions, waits - frameWaits - regionWaits, frameWaits, regionWaits};
  }

  Impl(gpu::Context& c, const Rig& r, const PipelineConfig& config, std::unique_ptr<PoseSource> p,
       std::unique_ptr<gpu::VoxelStore> store)
      : ctx(c), rig(r), cfg(config), poses(std::move(p)), poseName(poses->name()),
        T_I_C(r.lidar.T_I_L * r.rgb.T_cam_L.inverse()), T_I_T(r.lidar.T_I_L * r.thermal.T_cam_L.inverse()),
        voxelMap(c, withinGpuBudget(config), store ? std::move(store) : std::make_unique<gpu::MemoryVoxelStore>(config.map.voxelSize)),
        stream(c, 48),
        fusion(c, r.rgb.model.width, r.rgb.model.height, r.thermal.model.width, r.thermal.model.height,
               fusionFor(r, config.fusion),
               gpu::FusionGeometry{r.rgb.model, r.thermal.model, r.thermal.T_cam_L * r.rgb.T_cam_L.inverse()}),
        visibleSamples(samplesOnly(config.colourise, {})),
        thermalSamples(samplesOnly(config.colourise, gpu::thermalDeblurKernel(r.thermal.blurSigmaPx, config.deblurIterations))),
        visibleWithScan(withGeometry(visibleSamples)),
        thermalWithScan(withGeometry(thermalSamples)),
        mapPassEvery(config.mapVoxelsEveryOn(c.device().type)),
        visibleMapSamples(mapPass(visibleSamples, config)),
        thermalMapSamples(mapPass(thermalSamples, config)),
        maxPoints(0),
        rgbOnly(c, (gpu::visibleFrameBytes(r.rgb.model.width, r.rgb.model.height) + 3) / 4, "rgb-only frame"),
        pairer(Nanoseconds(config.pairToleranceS * 1e9), kPartnerTimeout),
        frozen(r.thermal.timeOffset, r.radiometry.gain),
        activeRadius(config.activeRadius),
        queueAtStart(c.queueCounters()) {
    drivers::setRigTimeOffsets(sync, r);
    if (config.evidence.every > 0 && config.evidence.maxCandidates > 0) evidence.emplace(r, config.evidence);
    ensureCapacity(std::size_t(std::max(1.0, r.lidar.pointsPerSecond / r.lidar.rateHz * 1.25)));
  }

  ~Impl() {
    // The buffers must outlive the frame in flight (an exception left it running).
    if (!inFlight) return;
    try {
      stream.wait();
    } catch (const std::exception&) {  // a lost device: nothing left to wait for
    }
  }

  void setEpoch(Nanoseconds stamp) {
    if (epochSet) return;
    if (resumeEpoch && *resumeEpoch != stamp)
      throw InputError("resume: the input begins at " + std::to_string(stamp) + " ns, the store's map at " +
                       std::to_string(*resumeEpoch) + " ns: not the input the store was made from");
    epochSet = true;
    pairer.setStart(stamp);
    voxelMap.setEpoch(stamp);
  }

  void ensureCapacity(std::size_t points) {
    if (points <= maxPoints) return;
    maxPoints = std::max(points, maxPoints * 2);
    scanBuf.emplace(ctx, maxPoints, "scan");
    visibleCol.emplace(ctx, rig.rgb.model, maxPoints);
    thermalCol.emplace(ctx, rig.thermal.model, maxPoints);
    haveScan = false;
  }

  void addStageTimes(double cpuMs, const char* cpuStage) {
    StageTiming& t = stages[cpuStage];
    t.cpuMs += cpuMs;
    ++t.calls;
    for (const gpu::StageTime& s : stream.stageTimes()) {
      if (!std::isfinite(s.gpuMs)) continue;
      StageTiming& g = stages[s.name];
      g.gpuMs += s.gpuMs;
      ++g.calls;
    }
  }

  void drainPoses() {
    while (std::optional<PosedScan> s = poses->next()) mapScan(*s);
  }

  // A posed scan goes to the GPU; its geometry enters the map with the next frame's submission,
  // or with a submission of its own when the next scan comes first.
  void mapScan(const PosedScan& s) {
    StageTiming& odo = stages["odometry"];
    odo.cpuMs += s.cpuMs;
    ++odo.calls;
    ++counters.scansMapped;
    if (s.degenerate) ++counters.degenerateScans;
    trajectory.append(s.stamp, s.T_W_I);
    if (!scan.inMap) submitJob(nullptr, nullptr);
    settleFrame();  // the scan buffer (and the map) may be in use by the frame in flight
    const auto start = Clock::now();
    ensureCapacity(s.pointsW.size());
    pointScratch.resize(s.pointsW.size());
    for (std::size_t i = 0; i < s.pointsW.size(); ++i)
      pointScratch[i] = glm::vec4(s.pointsW[i].x(), s.pointsW[i].y(), s.pointsW[i].z(), 1.0f);
    scanBuf->upload(std::span<const glm::vec4>(pointScratch));
    scan = LatestScan{pointScratch.size(), s.stamp, pointScratch.empty()};
    haveScan = !pointScratch.empty();
    StageTiming& prep = stages["scan_upload"];
    prep.cpuMs += msSince(start);
    ++prep.calls;
    if (++scansSinceRegion >= std::size_t(cfg.activeRegionEvery) || tableNearlyFull(pointScratch.size())) {
      scansSinceRegion = 0;
      regionDue = s.T_W_I.translation();
    }
    pumpFrames(false);
  }

  void pumpFrames(bool flushing) {
    while (std::optional<FramePair> frame = pairer.next(flushing)) mapFrame(*frame);
  }

  void mapFrame(const FramePair& frame) {
    const std::optional<Eigen::Isometry3d> T_W_I = poses->poseAt(frame.stamp());
    if (!T_W_I) {
      ++counters.framesWithoutPose;
      return;
    }
    if (!haveScan) {
      ++counters.framesWithoutScan;
      return;
    }
    if (evidence && frame.thermal) {
      const auto start = Clock::now();
      evidence->observe(frame.thermal->stamp, *frame.thermal, frame.rgb ? &*frame.rgb : nullptr, *T_W_I,
                        std::span<const glm::vec4>(pointScratch.data(), scan.count));
      StageTiming& t = stages["evidence"];
      t.cpuMs += msSince(start);
      ++t.calls;
    }
    submitJob(&frame, &*T_W_I);
  }

  // One submission: the latest scan's geometry if it is not in the map yet, then with a frame the
  // fusion and both cameras' samples, every n-th frame a pass over the map's centroids in view,
  // and when due the active region's count. Nothing in it waits for the GPU: counts that decide
  // later work stay there, and what the host needs of them is read once the frame has completed.
  void submitJob(const FramePair* frame, const Eigen::Isometry3d* T_W_I) {
    settleFrame();
    const auto start = Clock::now();
    if (resumeJobs && jobs == *resumeJobs) {  // the killed run's map is back: map from here on
      voxelMap.loadRecords(resumeResident);
      resumeResident = {};
      resumeJobs.reset();
    }
    const bool mapping = !resumeJobs;
    ++jobs;
    // The n-th, 2n-th, ... frame: not the first, whose map holds little more than the scan it colours.
    const bool mapPass = mapping && frame && mapPassEvery > 0 && (frames + 1) % std::size_t(mapPassEvery) == 0;
    stream.begin();
    // The scan's geometry rides with the frame's first camera (one hash lookup per point instead of
    // two; its voxels then carry the frame's time, within the pairing tolerance of the scan's), but
    // goes first on its own where the map's centroids are taken before the cameras sample.
    const bool insertWithCamera = mapping && !scan.inMap && frame && !mapPass;
    if (mapping && !scan.inMap && !insertWithCamera) {
      voxelMap.recordInsert(stream, *scanBuf, scan.count, scan.stamp);
      if (!frame) ++counters.scanOnlySubmissions;
    }
    const std::size_t mapVoxelsBound = voxelMap.size() + (scan.inMap ? 0 : scan.count);
    scan.inMap = true;
    if (mapPass) recordCentres(viewCone(*T_W_I), mapVoxelsBound);
    if (frame) recordCameras(*frame, *T_W_I, insertWithCamera, mapPass, mapping);
    if (!mapping) regionDue.reset();  // the store holds the region's streaming up to the resume
    if (regionDue) voxelMap.recordOutsideCount(stream, *regionDue, activeRadius);
    // CPU and GPU overlap: the submission runs while the pipeline goes on with the next messages
    // (the odometry of the next scan); whatever touches the GPU's buffers settles it first.
    stream.submit();
    const char* stage = !frame                        ? "map_insert"
                        : frame->rgb && frame->thermal ? "frame_fused"
                                                       : "frame_single_camera";
    inFlight = InFlightFrame{msSince(start), stage, frame != nullptr, mapPass, regionDue};
    regionDue.reset();
  }

  // The frame's camera work: the fusion of a pair, or a single frame as it came, and each camera's
  // samples of the latest scan (and of the map's centroids on a map pass).
  // Without `mapping` (a resumed run's replay), only the fusion's state is rebuilt.
  void recordCameras(const FramePair& frame, const Eigen::Isometry3d& T_W_I, bool insertWithCamera, bool mapPass,
                     bool mapping) {
    const Image* rgb = frame.rgb ? &*frame.rgb : nullptr;
    const Image* thermal = frame.thermal ? &*frame.thermal : nullptr;
    const Nanoseconds t = frame.stamp();
    gpu::ColouriseImages visible, thermalImages;
    if (rgb && thermal) {
      fusion.record(stream, *rgb, *thermal);
      visible.rgb = &fusion.visibleRawGpu();
      visible.rgbRaw = gpu::ColouriseImages::Raw{fusion.visibleRawFormat(), fusion.visibleRawStride()};
      thermalImages.temperature = &fusion.thermalTemperatureGpu();
      thermalImages.hotLabel = &fusion.thermalHotGpu();
      ++counters.fusedPairs;
    } else if (rgb) {
      visible = uploadVisibleOnly(*rgb);
      ++counters.rgbOnlyFrames;
    } else {
      thermalImages = recordThermalOnly(*thermal);
      ++counters.thermalOnlyFrames;
    }
    if (!mapping) return;
    const Eigen::Isometry3d T_W_C = T_W_I * T_I_C, T_W_T = T_W_I * T_I_T;
    if (rgb)
      visibleCol->record(stream, voxelMap, *scanBuf, scan.count, T_W_C, visible, t,
                         insertWithCamera ? visibleWithScan : visibleSamples);
    if (thermal)
      thermalCol->record(stream, voxelMap, *scanBuf, scan.count, T_W_T, thermalImages, t,
                         insertWithCamera && !rgb ? thermalWithScan : thermalSamples);
    if (!mapPass) return;
    const gpu::GpuCount centres = voxelMap.centreCountOnGpu();
    if (visibleMapSamples.reuseDepthPass) {
      if (rgb) visibleMapCol->recordVisible(stream, voxelMap, *centresBuf, centres, T_W_C, visibleMapSamples);
      if (thermal) thermalMapCol->recordVisible(stream, voxelMap, *centresBuf, centres, T_W_T, thermalMapSamples);
      voxelMap.recordDeferredNormals(stream, *centresBuf, centres.bound);
    }
    if (rgb) visibleMapCol->record(stream, voxelMap, *centresBuf, centres, T_W_C, visible, t, visibleMapSamples);
    if (thermal) thermalMapCol->record(stream, voxelMap, *centresBuf, centres, T_W_T, thermalImages, t, thermalMapSamples);
  }

  // An RGB frame without its thermal partner, as it came: the colouriser decodes it where points
  // sample it.
  gpu::ColouriseImages uploadVisibleOnly(const Image& rgb) {
    if (!gpu::visibleFormatCode(rgb.format))
      throw InputError(std::string("visible frame: unsupported encoding ") + encodingName(rgb.format) + " (" +
                       gpu::kVisibleFormats + ")");
    const std::size_t bytes = rgb.stride * std::size_t(rgb.height);
    if (rgb.width != rig.rgb.model.width || rgb.height != rig.rgb.model.height || bytes > rgbOnly.bytes())
      throw InputError("visible frame: " + std::to_string(rgb.width) + "x" + std::to_string(rgb.height) +
                       " with rows " + std::to_string(rgb.stride) + " bytes apart, the rig's camera is " +
                       std::to_string(rig.rgb.model.width) + "x" + std::to_string(rig.rgb.model.height));
    rgbOnly.upload(rgb.data.data(), bytes);
    gpu::ColouriseImages images;
    images.rgb = &rgbOnly;
    images.rgbRaw = gpu::ColouriseImages::Raw{rgb.format, rgb.stride};
    return images;
  }

  // A thermal frame without its RGB partner: degrees C by the fusion's radiometric kernel (the
  // rig's radiometry), in the thermal camera's grid.
  gpu::ColouriseImages recordThermalOnly(const Image& thermal) {
    fusion.recordThermal(stream, thermal);
    gpu::ColouriseImages images;
    images.temperature = &fusion.thermalTemperatureGpu();
    return images;
  }

  // Waits for the submission in flight, if any (the one frame in flight the pipeline allows),
  // and books it: the map's counters, a map pass's centroid count, the active region.
  void settleFrame() {
    if (!inFlight) return;
    const auto start = Clock::now();
    const InFlightFrame f = *inFlight;
    inFlight.reset();
    stream.wait();
    ++frameWaits;
    voxelMap.sync();
    if (f.frame) ++frames;
    if (f.mapPass) {
      ++counters.mapVoxelPasses;
      counters.mapVoxelsColoured += voxelMap.centreCount();
    }
    addStageTimes(f.recordMs + msSince(start), f.stage);
    if (f.regionCentre) updateActiveRegion(*f.regionCentre);
    peakGpuBytes = std::max(peakGpuBytes, voxelMap.gpuBytes());
  }

  // The voxels outside the active region were counted in the frame that just completed; they
  // leave (a rehash of the table, synchronous) only when they are enough of the map to pay for it.
  void updateActiveRegion(const Eigen::Vector3d& centre) {
    const auto start = Clock::now();
    const gpu::QueueCounters before = ctx.queueCounters();
    // The submissions whose map work this update's checkpoint holds: where a resume starts.
    voxelMap.store().noteProgress("checkpoint_jobs", std::to_string(jobs));
    voxelMap.store().noteProgress("epoch_ns", std::to_string(voxelMap.config().epoch));
    voxelMap.updateActiveRegion(centre, activeRadius, cfg.evictMinShare, voxelMap.outsideCount());
    keepWithinGpuBudget(centre);
    regionWaits += ctx.queueCounters().hostWaits - before.hostWaits;
    StageTiming& region = stages["active_region"];
    region.cpuMs += msSince(start);
    ++region.calls;
  }

  // The table at its largest (map.gpu_budget_mb) is nearly full when the points of about two
  // scans more could pass map.max_load: the active region is then due at once.
  bool tableNearlyFull(std::size_t scanPoints) const {
    return voxelMap.capacity() == voxelMap.maxCapacity() &&
           double(voxelMap.size() + 2 * scanPoints) > cfg.map.maxLoad * double(voxelMap.maxCapacity());
  }

  // At its largest the table keeps room: the active region shrinks (by 0.7, to at least
  // kMinActiveRadius) until its voxels fill at most half of what the table may hold, and grows
  // back (by 1.25, to map.active_radius) while they fill less than a quarter.
  static constexpr double kMinActiveRadius = 2.0;
  void keepWithinGpuBudget(const Eigen::Vector3d& centre) {
    if (voxelMap.capacity() != voxelMap.maxCapacity()) return;
    const double limit = cfg.map.maxLoad * double(voxelMap.maxCapacity());
    while (double(voxelMap.size()) > 0.5 * limit && activeRadius > kMinActiveRadius) {
      activeRadius = std::max(kMinActiveRadius, activeRadius * 0.7);
      voxelMap.updateActiveRegion(centre, activeRadius);
      ++counters.activeRegionShrinks;
    }
    if (double(voxelMap.size()) < 0.25 * limit) activeRadius = std::min(cfg.activeRadius, activeRadius * 1.25);
  }

  // What both cameras may see from the rig at T_W_I: a cone around the RGB camera's axis wide
  // enough for either camera's corners (plus 5 deg for the distortion), out to the colouriser's
  // maximum range.
  gpu::ViewCone viewCone(const Eigen::Isometry3d& T_W_I) const {
    const auto halfDiagonal = [](const CameraModel& m) {
      return std::atan(std::hypot(std::max(m.cx, m.width - m.cx) / m.fx, std::max(m.cy, m.height - m.cy) / m.fy));
    };
    const Eigen::Isometry3d T_W_C = T_W_I * T_I_C, T_W_T = T_W_I * T_I_T;
    gpu::ViewCone cone;
    cone.apex = T_W_C.translation();
    cone.axis = T_W_C.linear().col(2);
    const double between = std::acos(std::clamp(cone.axis.dot(T_W_T.linear().col(2)), -1.0, 1.0));
    const double half = std::max(halfDiagonal(rig.rgb.model), halfDiagonal(rig.thermal.model) + between) + 5 * M_PI / 180;
    cone.halfAngleRad = half >= M_PI / 2 ? M_PI : half;  // wider than a hemisphere: everything
    cone.maxRange = double(cfg.colourise.maxRange) + (T_W_T.translation() - cone.apex).norm();
    return cone;
  }

  // The map's centroids in view into centresBuf; their count stays on the GPU for the passes over
  // them. The buffer and its colourisers grow with the map (mapVoxels: at least the voxels the map
  // can hold in this submission), so they are made again only when it has doubled.
  void recordCentres(const gpu::ViewCone& cone, std::size_t mapVoxels) {
    const std::size_t need = std::max<std::size_t>(mapVoxels, 1);
    if (!centresBuf || centresBuf->size() < need) {
      const std::size_t n = std::max(need * 2, centresBuf ? centresBuf->size() * 2 : std::size_t(1) << 16);
      centresBuf.emplace(ctx, n, "map centroids");
      visibleMapCol.emplace(ctx, rig.rgb.model, n);
      thermalMapCol.emplace(ctx, rig.thermal.model, n);
    }
    voxelMap.recordCentres(stream, *centresBuf, cone,
                           cfg.mapVoxels == "all" ? gpu::GpuVoxelMap::CentreFilter::All
                                                  : gpu::GpuVoxelMap::CentreFilter::Unobserved,
                           visibleMapSamples.reuseDepthPass ? gpu::GpuVoxelMap::CentreNormals::Deferred
                                                            : gpu::GpuVoxelMap::CentreNormals::Off);
  }

  bool checkFrame(const Image& image, const RigCamera& cam, const std::string& topic) {
    if (image.width != cam.model.width || image.height != cam.model.height) {
      ++counters.skipped[topic + ": image size differs from the rig's camera"];
      return false;
    }
    if (image.data.size() < image.stride * std::size_t(image.height) || image.stride < std::size_t(image.width) * bytesPerPixel(image.format)) {
      ++counters.skipped[topic + ": truncated image"];
      return false;
    }
    return true;
  }

  void push(drivers::SensorMessage m) {
    setEpoch(drivers::stampOf(m));
    sync.push(std::move(m));
    release();
  }

  void release() {
    while (std::optional<drivers::SensorMessage> m = sync.pop()) {
      dispatch(*m);
      sync.setStateWatermark(poses->coveredUntil());
    }
    pumpFrames(false);
  }

  void finish() {
    sync.flush();
    release();
    drainPoses();
    sync.setStateWatermark(poses->coveredUntil());
    while (std::optional<drivers::SensorMessage> m = sync.pop()) dispatch(*m);
    pumpFrames(true);
    if (!scan.inMap) submitJob(nullptr, nullptr);
    settleFrame();
    queueAtFinish = queue();
    const std::size_t never = sync.discardHeld();
    counters.framesWithoutPose += never;
    for (const auto& [topic, c] : sync.counters()) {
      if (c.late) counters.skipped[topic + ": late (beyond the sync's latency bound)"] = c.late;
      if (c.duplicate) counters.skipped[topic + ": duplicate stamp"] = c.duplicate;
      if (c.stateLag) counters.skipped[topic + ": frame dropped, the poses fell behind"] = c.stateLag;
    }
  }

  // A thermal frame that repeats an earlier one during a flat-field correction is counted, not mapped.
  bool skipFrozen(const Image& thermal) {
    switch (frozen.check(thermal)) {
      case FrozenFrameFilter::Verdict::Flagged: ++counters.ffcFramesSkipped; return true;
      case FrozenFrameFilter::Verdict::Repeated: ++counters.frozenFramesDetected; return true;
      case FrozenFrameFilter::Verdict::Live: return false;
    }
    return false;
  }

  void dispatch(drivers::SensorMessage& m) {  // images are moved out into the frame queues
    if (m.topic == rig.imu.topic) {
      if (const auto* imu = std::get_if<ImuSample>(&m.data)) {
        ++counters.imuSamples;
        pairer.noteStamp(imu->stamp);
        poses->addImu(*imu);
        drainPoses();
        return;
      }
    } else if (m.topic == rig.lidar.topic) {
      if (const auto* cloud = std::get_if<PointCloud>(&m.data)) {
        ++counters.scans;
        pairer.noteStamp(cloud->stamp);
        poses->addScan(*cloud);
        drainPoses();
        return;
      }
    } else if (m.topic == rig.rgb.imageTopic || m.topic == rig.thermal.imageTopic) {
      if (auto* image = std::get_if<Image>(&m.data)) {
        const bool isRgb = m.topic == rig.rgb.imageTopic;
        const RigCamera& cam = isRgb ? rig.rgb : rig.thermal;
        (isRgb ? counters.rgbFrames : counters.thermalFrames)++;
        if (!checkFrame(*image, cam, m.topic)) return;
        Nanoseconds& last = isRgb ? lastRgb : lastThermal;
        if (image->stamp <= last) {
          ++counters.skipped[m.topic + ": frame stamp not after the previous frame"];
          return;
        }
        last = image->stamp;
        if (!isRgb && skipFrozen(*image)) return;
        pairer.push(std::move(*image), isRgb);
        return;
      }
    } else if (m.topic == rig.rgb.infoTopic || m.topic == rig.thermal.infoTopic) {
      return;  // the rig YAML is the calibration the mapper uses
    }
    ++counters.skipped[m.topic + ": not a topic of the rig"];
  }
};

MappingPipeline::MappingPipeline(gpu::Context& context, const Rig& rig, const PipelineConfig& config,
                                 std::unique_ptr<PoseSource> poses, std::unique_ptr<gpu::VoxelStore> store) {
  rig.validate();
  config.validate();
  if (!poses) throw UsageError("mapping pipeline: no pose source");
  impl_ = std::make_unique<Impl>(context, rig, config, std::move(poses), std::move(store));
}

MappingPipeline::~MappingPipeline() = default;

void MappingPipeline::push(drivers::SensorMessage message) { impl_->push(std::move(message)); }

void MappingPipeline::finish() { impl_->finish(); }
void MappingPipeline::settle() { impl_->settleFrame(); }
void MappingPipeline::setThermalStatus(drivers::RecordedThermalStatus status) { impl_->frozen.setStatus(std::move(status)); }
bool MappingPipeline::thermalStatusRecorded() const { return impl_->frozen.flagRecorded(); }

const PipelineCounters& MappingPipeline::counters() const {
  PipelineCounters& c = impl_->counters;
  for (const auto& [reason, n] : impl_->poses->skipped()) c.skipped[reason] = n;
  return c;
}
gpu::VoxelMapCounters MappingPipeline::mapCounters() const {
  return impl_->voxelMap.counters();
}
PipelineQueue MappingPipeline::queue() const { return impl_->queue(); }
drivers::SensorSync& MappingPipeline::sync() { return impl_->sync; }
const drivers::SensorSync& MappingPipeline::sync() const { return impl_->sync; }
MapMemory MappingPipeline::mapMemory() const {
  if (impl_->memoryAtFlush) return *impl_->memoryAtFlush;
  gpu::GpuVoxelMap& m = impl_->voxelMap;
  return {m.gpuBytes(), m.capacity(), m.size(), m.hostStoreSize(), std::max(impl_->peakGpuBytes, m.gpuBytes()),
          m.store().peakBytes()};
}
Nanoseconds MappingPipeline::mapEpoch() const { return impl_->voxelMap.config().epoch; }
void MappingPipeline::resumeAt(std::uint64_t jobs, std::vector<gpu::VoxelRecord> resident, std::optional<Nanoseconds> epoch) {
  if (impl_->jobs != 0 || impl_->epochSet) throw std::logic_error("MappingPipeline::resumeAt: after the first message");
  impl_->resumeJobs = jobs;
  impl_->resumeResident = std::move(resident);
  impl_->resumeEpoch = epoch;
}
void MappingPipeline::flushMapToStore() {
  impl_->settleFrame();
  impl_->memoryAtFlush = mapMemory();
  impl_->voxelMap.flushToStore();
  impl_->memoryAtFlush->peakHostBytes = impl_->voxelMap.store().peakBytes();
}
const std::map<std::string, StageTiming>& MappingPipeline::stages() const { return impl_->stages; }
const Trajectory& MappingPipeline::trajectory() const { return impl_->trajectory; }
std::size_t MappingPipeline::framesProcessed() const { return impl_->frames; }
std::vector<gpu::VoxelRecord> MappingPipeline::downloadMap() const {
  impl_->settleFrame();
  return impl_->voxelMap.download();
}
const PipelineConfig& MappingPipeline::config() const { return impl_->cfg; }
const std::string& MappingPipeline::poseSourceName() const { return impl_->poseName; }
Eigen::Matrix3d MappingPipeline::levelling() const { return impl_->poses->levelling(); }
int MappingPipeline::mapVoxelsEvery() const { return impl_->mapPassEvery; }
const EvidenceKeeper* MappingPipeline::evidence() const { return impl_->evidence ? &*impl_->evidence : nullptr; }

}  // namespace thermomap::host
