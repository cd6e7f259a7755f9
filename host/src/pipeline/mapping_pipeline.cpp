#include "host/mapping_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include "core/error.hpp"
#include "gpu/colouriser.hpp"
#include "gpu/context.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_deblur.hpp"
#include "gpu/thermal_fusion.hpp"
#include "gpu/visible_format.hpp"
#include "drivers/sensor_sync.hpp"

namespace thermomap::host {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

// A camera that has sent nothing for this long is taken as failed: frames of the other camera
// stop waiting for a partner.
constexpr Nanoseconds kPartnerTimeout = 500'000'000;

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
  std::size_t scanCount = 0;
  Nanoseconds scanStamp = 0;
  bool insertPending = false;  // the latest scan's geometry rides along with the next frame's submission
  bool haveScan = false;
  gpu::Buffer<std::uint32_t> rgbOnly;
  gpu::Buffer<float> thermalOnly;
  std::vector<float> temperatureScratch;
  std::vector<glm::vec4> pointScratch;

  drivers::SensorSync sync;  // clock offsets, time order, frames held until the poses cover them
  std::deque<Image> rgbQ, thermalQ;
  Nanoseconds firstStamp = 0, lastStamp = 0, lastRgb = -1, lastThermal = -1;

  PipelineCounters counters;
  std::map<std::string, StageTiming> stages;
  Trajectory trajectory;
  std::size_t frames = 0, scansSinceRegion = 0;
  struct InFlightFrame {
    double recordMs;    // CPU time to record it
    const char* stage;  // its stage name
  };
  std::optional<InFlightFrame> inFlight;  // a frame submitted and not yet waited for

  Impl(gpu::Context& c, const Rig& r, const PipelineConfig& config, std::unique_ptr<PoseSource> p)
      : ctx(c), rig(r), cfg(config), poses(std::move(p)), poseName(poses->name()),
        T_I_C(r.lidar.T_I_L * r.rgb.T_cam_L.inverse()), T_I_T(r.lidar.T_I_L * r.thermal.T_cam_L.inverse()),
        voxelMap(c, config.map),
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
        thermalOnly(c, std::size_t(r.thermal.model.width) * r.thermal.model.height, "thermal-only frame") {
    drivers::setRigTimeOffsets(sync, r);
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
    epochSet = true;
    firstStamp = stamp;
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

  void mapScan(const PosedScan& s) {
    settleFrame();  // the scan buffer (and the map) may be in use by the frame in flight
    StageTiming& odo = stages["odometry"];
    odo.cpuMs += s.cpuMs;
    ++odo.calls;
    ++counters.scansMapped;
    if (s.degenerate) ++counters.degenerateScans;
    trajectory.append(s.stamp, s.T_W_I);
    const auto start = Clock::now();
    flushInsert();  // a scan that no frame took along gets its own submission
    ensureCapacity(s.pointsW.size());
    pointScratch.resize(s.pointsW.size());
    for (std::size_t i = 0; i < s.pointsW.size(); ++i)
      pointScratch[i] = glm::vec4(s.pointsW[i].x(), s.pointsW[i].y(), s.pointsW[i].z(), 1.0f);
    scanBuf->upload(std::span<const glm::vec4>(pointScratch));
    scanCount = pointScratch.size();
    scanStamp = s.stamp;
    insertPending = scanCount > 0;
    haveScan = scanCount > 0;
    StageTiming& prep = stages["scan_upload"];
    prep.cpuMs += msSince(start);
    ++prep.calls;
    if (++scansSinceRegion >= std::size_t(cfg.activeRegionEvery)) {
      scansSinceRegion = 0;
      flushInsert();
      const auto regionStart = Clock::now();
      voxelMap.updateActiveRegion(s.T_W_I.translation(), cfg.activeRadius, cfg.evictMinShare);
      StageTiming& region = stages["active_region"];
      region.cpuMs += msSince(regionStart);
      ++region.calls;
    }
    processFrames(false);
  }

  void flushInsert() {
    settleFrame();
    if (!insertPending) return;
    const auto start = Clock::now();
    stream.begin();
    voxelMap.recordInsert(stream, *scanBuf, scanCount, scanStamp);
    insertPending = false;
    stream.run();
    voxelMap.sync();
    addStageTimes(msSince(start), "map_insert");
  }

  // Frames wait until the poses cover their time and, for a pair, until the partner came or
  // cannot come any more.
  void processFrames(bool flushing) {
    const Nanoseconds tol = Nanoseconds(cfg.pairToleranceS * 1e9);
    const Nanoseconds covered = poses->coveredUntil();
    while (!rgbQ.empty() || !thermalQ.empty()) {
      const bool rgbFirst = !rgbQ.empty() && (thermalQ.empty() || rgbQ.front().stamp <= thermalQ.front().stamp);
      std::deque<Image>& headQ = rgbFirst ? rgbQ : thermalQ;
      std::deque<Image>& otherQ = rgbFirst ? thermalQ : rgbQ;
      const Nanoseconds t = headQ.front().stamp;
      const Nanoseconds lastOther = rgbFirst ? lastThermal : lastRgb;
      const Image* partner = nullptr;
      if (!otherQ.empty() && std::llabs(otherQ.front().stamp - t) <= tol) partner = &otherQ.front();
      const bool partnerPossible = !partner && otherQ.empty() && lastOther < t + tol &&
                                   lastStamp - (lastOther >= 0 ? lastOther : firstStamp) < kPartnerTimeout;
      if (!flushing && (t > covered || partnerPossible)) return;
      const Image* rgb = rgbFirst ? &headQ.front() : partner;
      const Image* thermal = rgbFirst ? partner : &headQ.front();
      colourFrame(rgb, thermal);
      headQ.pop_front();
      if (partner) otherQ.pop_front();
    }
  }

  void colourFrame(const Image* rgb, const Image* thermal) {
    const Nanoseconds t = rgb ? rgb->stamp : thermal->stamp;
    const std::optional<Eigen::Isometry3d> T_W_I = poses->poseAt(t);
    if (!T_W_I) {
      ++counters.framesWithoutPose;
      return;
    }
    if (!haveScan) {
      ++counters.framesWithoutScan;
      return;
    }
    settleFrame();
    const auto start = Clock::now();
    // The n-th, 2n-th, ... frame: not the first, whose map holds little more than the scan it colours.
    const std::size_t centres =
        mapPassEvery > 0 && (frames + 1) % std::size_t(mapPassEvery) == 0 ? mapCentres(viewCone(*T_W_I)) : 0;
    stream.begin();
    // The latest scan's geometry, if not inserted yet, goes in with the first camera's samples;
    // its voxels then carry the frame's time (within the pairing tolerance of the scan's).
    const bool scanGoesWithFrame = insertPending;
    gpu::ColouriseImages visible, thermalImages;
    if (rgb && thermal) {
      fusion.record(stream, *rgb, *thermal);
      visible.rgb = &fusion.visibleRawGpu();
      visible.rgbRaw = gpu::ColouriseImages::Raw{fusion.visibleRawFormat(), fusion.visibleRawStride()};
      thermalImages.temperature = &fusion.thermalTemperatureGpu();
      thermalImages.hotLabel = &fusion.thermalHotGpu();
      ++counters.fusedPairs;
    } else if (rgb) {
      // The frame as it came: the colouriser decodes it where points sample it.
      if (!gpu::visibleFormatCode(rgb->format))
        throw InputError(std::string("visible frame: unsupported encoding ") + encodingName(rgb->format) + " (" +
                         gpu::kVisibleFormats + ")");
      const std::size_t bytes = rgb->stride * std::size_t(rgb->height);
      if (rgb->width != rig.rgb.model.width || rgb->height != rig.rgb.model.height || bytes > rgbOnly.bytes())
        throw InputError("visible frame: " + std::to_string(rgb->width) + "x" + std::to_string(rgb->height) +
                         " with rows " + std::to_string(rgb->stride) + " bytes apart, the rig's camera is " +
                         std::to_string(rig.rgb.model.width) + "x" + std::to_string(rig.rgb.model.height));
      rgbOnly.upload(rgb->data.data(), bytes);
      visible.rgb = &rgbOnly;
      visible.rgbRaw = gpu::ColouriseImages::Raw{rgb->format, rgb->stride};
      ++counters.rgbOnlyFrames;
    } else {
      temperatureScratch.resize(std::size_t(thermal->width) * std::size_t(thermal->height));
      const bool sixteen = thermal->format == PixelFormat::Gray16;
      for (int y = 0; y < thermal->height; ++y)
        for (int x = 0; x < thermal->width; ++x) {
          const double v = sixteen ? thermal->row<std::uint16_t>(y)[x] : thermal->row<std::uint8_t>(y)[x];
          temperatureScratch[std::size_t(y) * std::size_t(thermal->width) + std::size_t(x)] =
              float(sixteen ? rig.radiometry.toCelsius(v) : v);
        }
      thermalOnly.upload(std::span<const float>(temperatureScratch));
      thermalImages.temperature = &thermalOnly;
      ++counters.thermalOnlyFrames;
    }
    if (rgb)
      visibleCol->record(stream, voxelMap, *scanBuf, scanCount, *T_W_I * T_I_C, visible, t,
                         scanGoesWithFrame ? visibleWithScan : visibleSamples);
    if (thermal)
      thermalCol->record(stream, voxelMap, *scanBuf, scanCount, *T_W_I * T_I_T, thermalImages, t,
                         scanGoesWithFrame && !rgb ? thermalWithScan : thermalSamples);
    insertPending = false;
    if (centres > 0) {
      if (visibleMapSamples.reuseDepthPass) {
        if (rgb) visibleMapCol->recordVisible(stream, voxelMap, *centresBuf, centres, *T_W_I * T_I_C, visibleMapSamples);
        if (thermal)
          thermalMapCol->recordVisible(stream, voxelMap, *centresBuf, centres, *T_W_I * T_I_T, thermalMapSamples);
        voxelMap.recordDeferredNormals(stream, *centresBuf, centres);
      }
      if (rgb) visibleMapCol->record(stream, voxelMap, *centresBuf, centres, *T_W_I * T_I_C, visible, t, visibleMapSamples);
      if (thermal)
        thermalMapCol->record(stream, voxelMap, *centresBuf, centres, *T_W_I * T_I_T, thermalImages, t, thermalMapSamples);
    }
    // CPU and GPU overlap: the frame runs on the GPU while the pipeline goes on with the next
    // messages (the odometry of the next scan); whatever touches the GPU's buffers settles it first.
    stream.submit();
    inFlight = InFlightFrame{msSince(start), rgb && thermal ? "frame_fused" : "frame_single_camera"};
  }

  // Waits for the frame in flight, if any, and books it.
  void settleFrame() {
    if (!inFlight) return;
    const auto start = Clock::now();
    const InFlightFrame f = *inFlight;
    inFlight.reset();
    stream.wait();
    voxelMap.sync();
    ++frames;
    addStageTimes(f.recordMs + msSince(start), f.stage);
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

  // The map's centroids in view into centresBuf (its own submission: the colourisers need the
  // count); the buffer and its colourisers grow with the map, so they are made again only when it
  // has doubled.
  std::size_t mapCentres(const gpu::ViewCone& cone) {
    flushInsert();
    const std::size_t need = std::max<std::size_t>(voxelMap.size(), 1);
    if (!centresBuf || centresBuf->size() < need) {
      const std::size_t n = std::max(need * 2, centresBuf ? centresBuf->size() * 2 : std::size_t(1) << 16);
      centresBuf.emplace(ctx, n, "map centroids");
      visibleMapCol.emplace(ctx, rig.rgb.model, n);
      thermalMapCol.emplace(ctx, rig.thermal.model, n);
    }
    const auto start = Clock::now();
    stream.begin();
    voxelMap.recordCentres(stream, *centresBuf, cone,
                        cfg.mapVoxels == "all" ? gpu::GpuVoxelMap::CentreFilter::All
                                               : gpu::GpuVoxelMap::CentreFilter::Unobserved,
                        visibleMapSamples.reuseDepthPass ? gpu::GpuVoxelMap::CentreNormals::Deferred
                                                         : gpu::GpuVoxelMap::CentreNormals::Off);
    stream.run();
    const std::size_t n = voxelMap.centreCount();
    addStageTimes(msSince(start), "map_centroids");
    ++counters.mapVoxelPasses;
    counters.mapVoxelsColoured += n;
    return n;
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
    processFrames(false);
  }

  void finish() {
    sync.flush();
    release();
    drainPoses();
    sync.setStateWatermark(poses->coveredUntil());
    while (std::optional<drivers::SensorMessage> m = sync.pop()) dispatch(*m);
    processFrames(true);
    flushInsert();
    settleFrame();
    const std::size_t never = sync.discardHeld();
    counters.framesWithoutPose += never;
    for (const auto& [topic, c] : sync.counters()) {
      if (c.late) counters.skipped[topic + ": late (beyond the sync's latency bound)"] = c.late;
      if (c.duplicate) counters.skipped[topic + ": duplicate stamp"] = c.duplicate;
      if (c.stateLag) counters.skipped[topic + ": frame dropped, the poses fell behind"] = c.stateLag;
    }
  }

  void dispatch(drivers::SensorMessage& m) {  // images are moved out into the frame queues
    if (m.topic == rig.imu.topic) {
      if (const auto* imu = std::get_if<ImuSample>(&m.data)) {
        ++counters.imuSamples;
        lastStamp = std::max(lastStamp, imu->stamp);
        poses->addImu(*imu);
        drainPoses();
        return;
      }
    } else if (m.topic == rig.lidar.topic) {
      if (const auto* scan = std::get_if<PointCloud>(&m.data)) {
        ++counters.scans;
        lastStamp = std::max(lastStamp, scan->stamp);
        poses->addScan(*scan);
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
        lastStamp = std::max(lastStamp, image->stamp);
        (isRgb ? rgbQ : thermalQ).push_back(std::move(*image));
        return;
      }
    } else if (m.topic == rig.rgb.infoTopic || m.topic == rig.thermal.infoTopic) {
      return;  // the rig YAML is the calibration the mapper uses
    }
    ++counters.skipped[m.topic + ": not a topic of the rig"];
  }
};

MappingPipeline::MappingPipeline(gpu::Context& context, const Rig& rig, const PipelineConfig& config,
                                 std::unique_ptr<PoseSource> poses) {
  rig.validate();
  config.validate();
  if (!poses) throw UsageError("mapping pipeline: no pose source");
  impl_ = std::make_unique<Impl>(context, rig, config, std::move(poses));
}

MappingPipeline::~MappingPipeline() = default;

void MappingPipeline::push(drivers::SensorMessage message) { impl_->push(std::move(message)); }

void MappingPipeline::finish() { impl_->finish(); }
void MappingPipeline::settle() { impl_->settleFrame(); }

const PipelineCounters& MappingPipeline::counters() const {
  PipelineCounters& c = impl_->counters;
  for (const auto& [reason, n] : impl_->poses->skipped()) c.skipped[reason] = n;
  return c;
}
gpu::VoxelMapCounters MappingPipeline::mapCounters() const {
  return impl_->voxelMap.counters();
}
MapMemory MappingPipeline::mapMemory() const {
  const gpu::GpuVoxelMap& m = impl_->voxelMap;
  return {m.gpuBytes(), m.capacity(), m.size(), m.hostStoreSize()};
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
int MappingPipeline::mapVoxelsEvery() const { return impl_->mapPassEvery; }

}  // namespace thermomap::host
