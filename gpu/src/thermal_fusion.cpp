#include "gpu/thermal_fusion.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "fusion_types.hpp"
#include "gpu/context.hpp"
#include "gpu/image_stats.hpp"
#include "gpu/kernel.hpp"
#include "gpu/stream.hpp"
#include "gpu/visible_format.hpp"

namespace thermomap::gpu {

namespace {

constexpr std::uint32_t kGroup = 256;

struct DecodePush {
  std::uint32_t width, height, stride, format;
};
struct RadiometricPush {
  std::uint32_t width, height, stride, bytesPerPixel;
};
struct FlagPush {
  std::uint32_t flag;
};
struct CountPush {
  std::uint32_t count;
};

KernelDesc desc(const char* shader, std::vector<Access> bindings, std::uint32_t push, std::uint32_t local = kGroup) {
  return {shader, std::move(bindings), push, local, {}};
}

std::size_t words(std::size_t bytes) { return (bytes + 3) / 4; }

// shaders/fusion_histogram.comp: with DeviceFeatures::privateSharedRows, 8 invocations a group,
// each counting into a shared row of its own (kRows: 8 x 1024 bins, 32 KiB); elsewhere the shared
// atomics of a wide group.
KernelDesc histogramDesc(Context& c) {
  constexpr std::uint32_t kRows = 8;
  std::vector<Access> b = {Access::Read, Access::Read, Access::Read, Access::ReadWrite};
  if (c.device().features.privateSharedRows)
    return {"fusion_histogram", std::move(b), sizeof(CountPush), kRows, {kRows}};
  return desc("fusion_histogram", std::move(b), sizeof(CountPush));
}

KernelDesc withVisibleTexels(KernelDesc d, std::size_t binding, bool rgb8) {
  d.bindings[binding] = rgb8 ? Access::ReadTexelsRgb8 : Access::ReadTexels;
  d.specialization.resize(2, 0u);
  d.specialization[1] = rgb8 ? 1u : 0u;  // kVisibleRgb8 (constant_id 2)
  return d;
}

// A kernel that samples the visible frame (shaders/fusion_visible.glsl) from the texels at
// `binding`: the decoded RGBA8 frame, or the raw rgb8/bgr8 bytes where the device has 3-byte
// texels.
struct VisibleSampler {
  Kernel decoded;
  std::optional<Kernel> rgb8;
  VisibleSampler(Context& c, const KernelDesc& d, std::size_t binding, bool rgb8Texels)
      : decoded(c, withVisibleTexels(d, binding, false)),
        rgb8(rgb8Texels ? std::optional<Kernel>(std::in_place, c, withVisibleTexels(d, binding, true)) : std::nullopt) {}
  const Kernel& operator()(bool raw) const { return raw ? *rgb8 : decoded; }
};
// Visible-grid buffers that the four-pixel kernels access as vec4/uvec4.
std::size_t quadPadded(std::size_t pixels) { return (pixels + 3) / 4 * 4; }

void requireSize(const Image& img, int w, int h, const char* what) {
  if (img.width != w || img.height != h)
    throw InputError(std::string("fusion: ") + what + " image is " + std::to_string(img.width) + "x" +
                     std::to_string(img.height) + ", expected " + std::to_string(w) + "x" + std::to_string(h));
  if (img.stride < static_cast<std::size_t>(w) * bytesPerPixel(img.format) || img.data.size() < img.stride * static_cast<std::size_t>(h))
    throw InputError(std::string("fusion: ") + what + " image data is shorter than its size and stride");
}

void requireCameraSize(const CameraModel& camera, int w, int h, const char* which) {
  if (camera.width != w || camera.height != h)
    throw InputError(std::string("fusion: the ") + which + " camera file describes " + std::to_string(camera.width) + "x" +
                     std::to_string(camera.height) + " images, the frames are " + std::to_string(w) + "x" +
                     std::to_string(h));
}

float planckSignal(const Radiometry& r, double celsius) {
  return static_cast<float>(r.R1 / (r.R2 * (std::exp(r.B / (celsius + 273.15)) - r.F)) - r.O);
}

}  // namespace

void FusionConfig::validate() const {
  auto require = [](bool ok, const char* field, const std::string& why) {
    if (!ok) throw InputError(std::string("fusion config: ") + field + " " + why);
  };
  require(std::isfinite(k), "k", "must be finite");
  require(alpha > 0.0f && alpha <= 1.0f, "alpha", "must be in (0, 1]");
  require(pLow >= 0.0f && pHigh <= 1.0f && pLow < pHigh, "percentiles", "need 0 <= low < high <= 1");
  require(std::isfinite(fixedMin) && std::isfinite(fixedMax), "fixed range", "must be finite");
  // Percentile mode ignores the fixed range; a fixed one with no width would normalise nothing.
  require(percentileRange || fixedMin < fixedMax, "fixed range",
          "needs T_min < T_max (got " + std::to_string(fixedMin) + ", " + std::to_string(fixedMax) + ")");
  for (float w : {wHot, wBase, wGlobal}) require(w >= 0.0f && w <= 1.0f, "blend weight", "must be in [0, 1]");
  require(maxRegions > 0 && maxRegions <= 65536, "max regions", "must be in 1..65536");
  require(std::isfinite(sceneDepth) && sceneDepth > 0.0f, "scene depth", "must be positive");
  require(resetGapNs > 0, "reset gap", "must be positive");
  if (radiometry.model == RadiometricModel::Linear)
    require(std::isfinite(radiometry.gain) && radiometry.gain != 0.0 && std::isfinite(radiometry.offset),
            "radiometric gain/offset", "must be finite with a non-zero gain");
  if (radiometry.model == RadiometricModel::Planck)
    require(radiometry.R1 > 0 && radiometry.R2 > 0 && radiometry.B > 0 && radiometry.emissivity > 0 &&
                radiometry.emissivity <= 1,
            "Planck R1/R2/B/emissivity", "must be positive (emissivity at most 1)");
}

struct ThermalFusion::Impl {
  Context& ctx;
  int vw, vh, tw, th;
  FusionConfig config;
  bool geometric;
  bool full;          // visible-grid products (registration, regions, blend) are computed
  std::size_t vgrid;  // pixels of each visible-grid buffer (0 in mapping mode)
  GpuFusionParams params{};
  bool first = true, resetRequested = false, lastReset = false;
  bool rawVisible = false;  // the last frame is sampled from its raw bytes (visibleRgba not decoded)
  bool mapsFromSceneDepth = false;  // the maps hold the scene-depth warp (reused until a depth image)
  std::int64_t lastStamp = 0;

  // Before the kernels: the radiometric and registration kernels reduce the temperatures they write
  // into its partials, in the variant its path needs.
  ImageStatsReducer stats;
  Kernel decode, radiometric, maps, registerK, histogram, thresholdK;
  VisibleSampler mask;
  Kernel merge, regionStats, finalize;
  VisibleSampler blend, visible;  // blend: the hot pixels; visible: visibleUndistorted() on request
  Kernel thermalMask;

  Buffer<GpuFusionParams> paramsBuf;
  Buffer<std::uint32_t> visibleRaw, thermalRaw;
  PixelFormat visibleFormat = PixelFormat::Rgb8;  // of the last frame in visibleRaw
  std::size_t visibleStride = 0;
  Buffer<float> depth;
  Buffer<std::uint32_t> visibleRgba, visibleUndist;
  Buffer<std::uint32_t> thermalMap;  // packed (shaders/fusion.glsl)
  Buffer<float> thermalT, temperature, smoothed;
  Buffer<std::uint32_t> histogramBuf;
  Buffer<GpuThreshold> state;
  Buffer<std::uint32_t> labels, hotList, regionOf;
  Buffer<GpuRegion> regionsBuf;
  Buffer<std::uint32_t> lut, fused, hotLabel, thermalHot;

  Impl(Context& c, int vw_, int vh_, int tw_, int th_, const FusionConfig& cfg, bool geo)
      : ctx(c), vw(vw_), vh(vh_), tw(tw_), th(th_), config(cfg), geometric(geo), full(cfg.visibleGridProducts),
        vgrid(full ? std::size_t(vw_) * std::size_t(vh_) : 0),
        stats(c),
        decode(c, desc("fusion_decode_visible", {Access::Read, Access::Write}, sizeof(DecodePush))),
        // With the statistics' partials in mapping mode, whose threshold is that of the thermal grid.
        radiometric(c, KernelDesc{stats.subgroups() ? "fusion_radiometric_subgroup" : "fusion_radiometric",
                                  {Access::Read, Access::Read, Access::Write, Access::Write, Access::Write},
                                  sizeof(RadiometricPush), kGroup, {full ? 0u : 1u}}),
        maps(c, desc("fusion_maps", {Access::Read, Access::Read, Access::Write}, sizeof(FlagPush))),
        registerK(c, desc(stats.subgroups() ? "fusion_register_subgroup" : "fusion_register",
                          {Access::Read, Access::ReadTexels, Access::Read, Access::Write, Access::Write}, 0)),
        histogram(c, histogramDesc(c)),
        thresholdK(c, desc("fusion_threshold", {Access::Read, Access::Read, Access::Read, Access::ReadWrite},
                           sizeof(FlagPush), 1)),
        mask(c,
             KernelDesc{"fusion_mask",
                        {Access::Read, Access::Read, Access::ReadWrite, Access::ReadWrite, Access::Write, Access::Write,
                         Access::ReadTexels, Access::Write, Access::ReadTexels},
                        sizeof(FlagPush), kGroup, {cfg.blend ? 1u : 0u}},
             8, full && c.device().features.rgb8TexelBuffers),
        merge(c, desc("fusion_cc_merge", {Access::Read, Access::ReadWrite, Access::Read, Access::Read, Access::Read}, 0)),
        regionStats(c, desc("fusion_region_stats",
                            {Access::Read, Access::ReadWrite, Access::ReadWrite, Access::ReadWrite, Access::Read,
                             Access::ReadWrite, Access::Read},
                            0)),
        finalize(c, desc("fusion_region_finalize", {Access::Read, Access::ReadWrite, Access::ReadWrite}, 0)),
        blend(c,
              desc("fusion_blend",
                   {Access::Read, Access::ReadTexels, Access::Read, Access::Read, Access::Read, Access::Read, Access::Read,
                    Access::ReadWrite, Access::ReadWrite, Access::Read, Access::Read},
                   0),
              1, full && c.device().features.rgb8TexelBuffers),
        visible(c, desc("fusion_visible", {Access::Read, Access::ReadTexels, Access::Write}, 0), 1,
                full && c.device().features.rgb8TexelBuffers),
        thermalMask(c, desc("fusion_thermal_mask", {Access::Read, Access::Read, Access::Read, Access::Write}, 0)),
        paramsBuf(c, 1, "fusion params"),
        visibleRaw(c, words(visibleFrameBytes(vw, vh)), "visible raw"),
        thermalRaw(c, words(std::size_t(tw) * th * 2), "thermal raw"),
        depth(c, vgrid, "depth"),
        visibleRgba(c, full ? std::size_t(vw) * vh : 1, "visible rgba"),
        visibleUndist(c, quadPadded(vgrid), "visible undistorted"),
        thermalMap(c, geo ? quadPadded(vgrid) : 0, "thermal registration map"),
        thermalT(c, quadPadded(std::size_t(tw) * std::size_t(th)), "thermal temperature"),
        temperature(c, quadPadded(vgrid), "registered temperature"),
        smoothed(c, quadPadded(vgrid), "smoothed normalised temperature"),
        histogramBuf(c, kHistogramBins, "temperature histogram"),
        state(c, 1, "threshold state"),
        labels(c, quadPadded(vgrid), "labels"),
        hotList(c, vgrid, "hot pixels"),
        regionOf(c, vgrid, "region of root"),
        regionsBuf(c, full ? cfg.maxRegions : 0, "regions"),
        lut(c, 256, "colour map"),
        fused(c, quadPadded(vgrid), "fused"),
        hotLabel(c, quadPadded(vgrid), "hot labels"),
        thermalHot(c, quadPadded(std::size_t(tw) * std::size_t(th)), "thermal-grid hot mask") {}
};

ThermalFusion::ThermalFusion(Context& context, int visibleWidth, int visibleHeight, int thermalWidth,
                             int thermalHeight, const FusionConfig& config, std::optional<FusionGeometry> geometry) {
  if (visibleWidth <= 0 || visibleHeight <= 0 || thermalWidth <= 0 || thermalHeight <= 0)
    throw InputError("fusion: image sizes must be positive (visible " + std::to_string(visibleWidth) + "x" +
                     std::to_string(visibleHeight) + ", thermal " + std::to_string(thermalWidth) + "x" +
                     std::to_string(thermalHeight) + ")");
  config.validate();
  if (!geometry && (visibleWidth != thermalWidth || visibleHeight != thermalHeight))
    throw InputError("fusion: without camera files the images must be registered and of one size (visible " +
                     std::to_string(visibleWidth) + "x" + std::to_string(visibleHeight) + ", thermal " +
                     std::to_string(thermalWidth) + "x" + std::to_string(thermalHeight) + ")");
  if (geometry) {
    geometry->visible.validate();
    geometry->thermal.validate();
    requireCameraSize(geometry->visible, visibleWidth, visibleHeight, "visible");
    requireCameraSize(geometry->thermal, thermalWidth, thermalHeight, "thermal");
    if (config.visibleGridProducts && (thermalWidth > 2044 || thermalHeight > 2044))
      throw InputError("fusion: thermal images of more than 2044 pixels a side are not supported for registration (" +
                       std::to_string(thermalWidth) + "x" + std::to_string(thermalHeight) + ")");
  }
  impl_ = std::make_unique<Impl>(context, visibleWidth, visibleHeight, thermalWidth, thermalHeight, config,
                                 geometry.has_value());
  GpuFusionParams& p = impl_->params;
  if (geometry) {
    p.visible = toGpuCamera(geometry->visible, Eigen::Isometry3d::Identity(), 1e-6f, 1e30f);
    p.thermal = toGpuCamera(geometry->thermal, geometry->T_T_V, 1e-6f, 1e30f);
  } else {
    CameraModel same{visibleWidth, visibleHeight, 1, 1, 0, 0, 0, 0, 0, 0, 0};
    p.visible = p.thermal = toGpuCamera(same, Eigen::Isometry3d::Identity());
  }
  p.T_T_V = p.thermal.T_C_W;
  const Radiometry& r = config.radiometry;
  if (r.model == RadiometricModel::Linear) p.radiometric = {float(r.gain), float(r.offset), 0, 0};
  if (r.model == RadiometricModel::Planck) {
    p.radiometric = {float(r.R1), float(r.R2), float(r.B), float(r.F)};
    p.radiometric2 = {float(r.O), float(r.emissivity), planckSignal(r, r.reflectedC), 0};
  }
  p.threshold = {config.k, config.alpha, config.fixedMin, config.fixedMax};
  p.percentiles = {config.pLow, config.pHigh, 0, 0};
  p.blend = {config.wHot, config.wBase, config.wGlobal, config.sceneDepth};
  p.mode = {static_cast<std::uint32_t>(r.model), config.percentileRange ? 1u : 0u, config.perPixelWeight ? 1u : 0u,
            geometry ? 1u : 0u};
  p.sizes = {config.minRegionArea, config.maxRegions, kHistogramBins, 0};
  impl_->lut.upload(std::span<const std::uint32_t>(config.colormap));
  const std::vector<GpuThreshold> zero(1, GpuThreshold{});
  impl_->state.upload(zero);
}

ThermalFusion::~ThermalFusion() = default;

void ThermalFusion::requestReset() { impl_->resetRequested = true; }

namespace {

// Histogram (for the percentiles) and the one-thread threshold, over the grid the statistics saw.
void recordThreshold(ThermalFusion::Impl& f, Stream& s, const Buffer<float>& temperature, std::uint32_t pixels,
                     std::uint32_t resetFlag) {
  s.stage("fusion_threshold");
  if (f.config.percentileRange) {
    s.fill(f.histogramBuf, 0);
    s.dispatch(f.histogram, f.histogram.groupsFor(pixels / 16 + 1),  // 4 quads per thread
               {&f.paramsBuf, &temperature, &f.stats.resultGpu(), &f.histogramBuf}, CountPush{pixels});
  }
  s.dispatch(f.thresholdK, 1, {&f.paramsBuf, &f.stats.resultGpu(), &f.histogramBuf, &f.state}, FlagPush{resetFlag});
}

// The steps of ThermalFusion::record, in its order.

void requireThermalFrame(const ThermalFusion::Impl& f, const Image& thermal) {
  requireSize(thermal, f.tw, f.th, "thermal");
  if (thermal.format != PixelFormat::Gray16 && thermal.format != PixelFormat::Gray8)
    throw InputError(std::string("fusion: thermal image encoding ") + encodingName(thermal.format) +
                     " is not supported (mono16 counts, mono8 display values)");
  if (thermal.stride * std::size_t(f.th) > f.thermalRaw.bytes())
    throw InputError("fusion: image rows are padded beyond what this fusion was sized for");
}

// Checks the frames against the fusion's sizes and the encodings it reads; returns the visible
// format's code for the decode and mask kernels.
std::uint32_t requireFrames(const ThermalFusion::Impl& f, const Image& visible, const Image& thermal,
                            const Image* depthImage) {
  requireSize(visible, f.vw, f.vh, "visible");
  requireThermalFrame(f, thermal);
  const std::optional<std::uint32_t> vcode = visibleFormatCode(visible.format);
  if (!vcode)
    throw InputError(std::string("fusion: visible image encoding ") + encodingName(visible.format) +
                     " is not supported (" + kVisibleFormats + ")");
  if (depthImage) {
    requireSize(*depthImage, f.vw, f.vh, "depth");
    if (depthImage->format != PixelFormat::Float32) throw InputError("fusion: the depth image must be 32FC1 (metres)");
    if (!f.geometric) throw InputError("fusion: a depth image needs the camera geometry");
    if (!f.full) throw InputError("fusion: a depth image needs the visible-grid products (mapping mode has no registration)");
  }
  if (visible.stride * std::size_t(f.vh) > f.visibleRaw.bytes())
    throw InputError("fusion: image rows are padded beyond what this fusion was sized for");
  return *vcode;
}

// The temporal state restarts on the first frame, on request, and when the stamps step back or
// leave a gap. Returns the reset flag the threshold and mask kernels take.
std::uint32_t startFrame(ThermalFusion::Impl& f, const Image& visible, std::uint32_t vformat) {
  const bool reset = f.first || f.resetRequested || visible.stamp < f.lastStamp ||
                     visible.stamp - f.lastStamp > f.config.resetGapNs;
  f.first = f.resetRequested = false;
  f.lastStamp = visible.stamp;
  f.lastReset = reset;
  f.params.sizes.w = vformat;
  return reset ? 1u : 0u;
}

void uploadFrames(ThermalFusion::Impl& f, const Image& visible, const Image& thermal, const Image* depthImage) {
  f.visibleRaw.upload(visible.data.data(), visible.stride * std::size_t(f.vh));
  f.thermalRaw.upload(thermal.data.data(), thermal.stride * std::size_t(f.th));
  if (depthImage) {
    for (int y = 0; y < f.vh; ++y)
      f.depth.upload(std::span<const float>(depthImage->row<float>(y), std::size_t(f.vw)), std::size_t(y) * f.vw);
  }
}

// Where the kernels sample the visible frame from. rgb8 and bgr8 rows without padding are
// sampled from their raw bytes where the device has 3-byte texels: the decode pass, a seventh of
// the chain on lavapipe, is not needed.
void chooseVisibleSource(ThermalFusion::Impl& f, const Image& visible) {
  f.visibleFormat = visible.format;
  f.visibleStride = visible.stride;
  f.rawVisible = f.mask.rgb8 && (visible.format == PixelFormat::Rgb8 || visible.format == PixelFormat::Bgr8) &&
                 visible.stride == 3 * std::size_t(f.vw);
}

void recordDecode(ThermalFusion::Impl& f, Stream& s, const Image& visible, std::uint32_t vformat) {
  s.stage("fusion_decode");
  s.dispatch(f.decode, f.decode.groupsFor(static_cast<std::uint32_t>(f.vw * f.vh)), {&f.visibleRaw, &f.visibleRgba},
             DecodePush{std::uint32_t(f.vw), std::uint32_t(f.vh), std::uint32_t(visible.stride), vformat});
}

// Counts to temperatures on the thermal grid, with the parameters of this frame. Returns the
// number of groups, whose partial statistics the merge then reduces.
std::uint32_t recordRadiometric(ThermalFusion::Impl& f, Stream& s, const Image& thermal) {
  const auto tpix = static_cast<std::uint32_t>(f.tw * f.th);
  s.stage("fusion_radiometric");
  s.update(f.paramsBuf, &f.params, sizeof(f.params));
  // The temperature buffer twice: as floats and as vec4 (four pixels per invocation).
  // (At most as many groups as the statistics take partials: the kernels' loops take any number.)
  const std::uint32_t groups = std::min(f.radiometric.groupsFor(tpix / 4 + 1), ImageStatsReducer::kMaxPartials);
  s.dispatch(f.radiometric, groups, {&f.paramsBuf, &f.thermalRaw, &f.thermalT, &f.thermalT, &f.stats.partials()},
             RadiometricPush{std::uint32_t(f.tw), std::uint32_t(f.th), std::uint32_t(thermal.stride),
                             std::uint32_t(bytesPerPixel(thermal.format))});
  return groups;
}

void recordThermalMask(ThermalFusion::Impl& f, Stream& s) {
  const auto tpix = static_cast<std::uint32_t>(f.tw * f.th);
  s.stage("fusion_thermal_mask");
  s.dispatch(f.thermalMask, f.thermalMask.groupsFor((tpix + 3) / 4), {&f.paramsBuf, &f.thermalT, &f.state, &f.thermalHot},
             nullptr, 0);
}

// The temperatures warped onto the visible grid. With the geometry the maps are recomputed for
// each depth image, and for the scene-depth warp only when they do not hold it already. Returns
// the register kernel's groups, whose partial statistics the merge then reduces.
std::uint32_t recordRegistration(ThermalFusion::Impl& f, Stream& s, const Image* depthImage) {
  const auto vpix = static_cast<std::uint32_t>(f.vw * f.vh);
  s.stage("fusion_register");
  if (f.geometric && (depthImage || !f.mapsFromSceneDepth)) {
    s.dispatch(f.maps, f.maps.groupsFor(vpix), {&f.paramsBuf, &f.depth, &f.thermalMap}, FlagPush{depthImage ? 1u : 0u});
    f.mapsFromSceneDepth = depthImage == nullptr;
  }
  const std::uint32_t groups = std::min(f.registerK.groupsFor((vpix + 3) / 4), ImageStatsReducer::kMaxPartials);
  s.dispatch(f.registerK, groups, {&f.paramsBuf, &f.thermalT, &f.thermalMap, &f.temperature, &f.stats.partials()},
             nullptr, 0);
  return groups;
}

// The hot mask with its connected components and their statistics; the mask pass also blends
// every pixel as outside the hot regions.
void recordHotRegions(ThermalFusion::Impl& f, Stream& s, std::uint32_t resetFlag) {
  const auto vpix = static_cast<std::uint32_t>(f.vw * f.vh);
  s.stage("fusion_mask");
  // The hot labels start as none (a fill is a memset on CPU devices, far cheaper than a shader's stores).
  if (f.config.blend) s.fill(f.hotLabel, 0);
  const Buffer<std::uint32_t>& visibleTexels = f.rawVisible ? f.visibleRaw : f.visibleRgba;
  const Kernel& mask = f.mask(f.rawVisible);
  s.dispatch(mask, mask.groupsFor((vpix + 3) / 4),
             {&f.paramsBuf, &f.temperature, &f.state, &f.smoothed, &f.labels, &f.hotList, &f.lut, &f.fused,
              &visibleTexels},
             FlagPush{resetFlag});
  s.stage("fusion_cc_merge");
  s.dispatch(f.merge, f.merge.groupsFor(vpix), {&f.paramsBuf, &f.labels, &f.hotList, &f.state, &f.smoothed}, nullptr, 0);
  s.stage("fusion_region_stats");
  s.fill(f.regionOf, kNoLabel);
  s.fill(f.regionsBuf, 0);
  s.dispatch(f.regionStats, f.regionStats.groupsFor(vpix / 16 + 1),
             {&f.paramsBuf, &f.labels, &f.regionOf, &f.regionsBuf, &f.temperature, &f.state, &f.hotList}, nullptr, 0);
  s.dispatch(f.finalize, 1, {&f.paramsBuf, &f.regionsBuf, &f.state}, nullptr, 0);
}

// The mask pass blended every pixel as outside the regions; the kept regions' hot pixels here.
void recordBlend(ThermalFusion::Impl& f, Stream& s) {
  const auto vpix = static_cast<std::uint32_t>(f.vw * f.vh);
  s.stage("fusion_blend");
  const Buffer<std::uint32_t>& visibleTexels = f.rawVisible ? f.visibleRaw : f.visibleRgba;
  const Kernel& blend = f.blend(f.rawVisible);
  s.dispatch(blend, blend.groupsFor(vpix),
             {&f.paramsBuf, &visibleTexels, &f.smoothed, &f.labels, &f.regionOf, &f.regionsBuf, &f.lut, &f.fused,
              &f.hotLabel, &f.hotList, &f.state},
             nullptr, 0);
}

}  // namespace

void ThermalFusion::record(Stream& s, const Image& visible, const Image& thermal, const Image* depthImage) {
  Impl& f = *impl_;
  const std::uint32_t vformat = requireFrames(f, visible, thermal, depthImage);
  const std::uint32_t resetFlag = startFrame(f, visible, vformat);
  uploadFrames(f, visible, thermal, depthImage);
  chooseVisibleSource(f, visible);
  if (f.full && !f.rawVisible) recordDecode(f, s, visible, vformat);
  const std::uint32_t radiometricGroups = recordRadiometric(f, s, thermal);
  if (!f.full) {
    // Mapping mode: the threshold from the thermal grid itself (its statistics from the
    // radiometric kernel's partials), and its hot mask; the colouriser samples the raw visible
    // frame (no decode pass).
    f.stats.recordMerge(s, radiometricGroups);
    recordThreshold(f, s, f.thermalT, static_cast<std::uint32_t>(f.tw * f.th), resetFlag);
    recordThermalMask(f, s);
    return;
  }
  const std::uint32_t registerGroups = recordRegistration(f, s, depthImage);
  f.stats.recordMerge(s, registerGroups);
  recordThreshold(f, s, f.temperature, static_cast<std::uint32_t>(f.vw * f.vh), resetFlag);
  recordHotRegions(f, s, resetFlag);
  if (f.config.blend) recordBlend(f, s);
  recordThermalMask(f, s);
}

void ThermalFusion::recordThermal(Stream& s, const Image& thermal) {
  Impl& f = *impl_;
  requireThermalFrame(f, thermal);
  f.thermalRaw.upload(thermal.data.data(), thermal.stride * std::size_t(f.th));
  recordRadiometric(f, s, thermal);
}

namespace {

const ThermalFusion::Impl& visibleGrid(const ThermalFusion::Impl& f, const char* what) {
  if (!f.full)
    throw std::logic_error(std::string("ThermalFusion::") + what +
                           ": this fusion computes no visible-grid products (FusionConfig::visibleGridProducts is off)");
  return f;
}

}  // namespace

FusionThreshold ThermalFusion::threshold() const {
  const GpuThreshold g = impl_->state.download().at(0);
  return {g.mu, g.sigma, g.tMin, g.tMax, g.tAdaptive, g.tAdaptiveSmoothed, g.validPixels, g.regionCount,
          g.rawRegions, g.regionOverflow, impl_->lastReset};
}

std::vector<HotRegion> ThermalFusion::regions() const {
  const Impl& f = visibleGrid(*impl_, "regions()");
  const GpuThreshold t = f.state.download().at(0);
  const std::uint32_t n = std::min(t.slots, f.config.maxRegions);
  std::vector<GpuRegion> raw(n);
  f.regionsBuf.download(std::span<GpuRegion>(raw));
  std::vector<HotRegion> out(t.regionCount);
  for (const GpuRegion& g : raw) {
    if (g.id == 0 || g.id > out.size()) continue;
    HotRegion& r = out[g.id - 1];
    const double area = g.area;
    const auto u64 = [](std::uint32_t lo, std::uint32_t hi) { return (std::uint64_t(hi) << 32) | lo; };
    r.id = g.id;
    r.areaPx = g.area;
    const std::uint32_t minX = ~g.invMinX, minY = ~g.invMinY;
    r.x = int(minX);
    r.y = int(minY);
    r.w = int(g.maxX - minX + 1);
    r.h = int(g.maxY - minY + 1);
    r.cx = double(u64(g.sumXLo, g.sumXHi)) / area;
    r.cy = double(u64(g.sumYLo, g.sumYHi)) / area;
    r.meanC = float(double(u64(g.sumTLo, g.sumTHi)) / area / 1000.0 - 273.15);
    const std::uint32_t key = g.maxTKey;
    r.maxC = std::bit_cast<float>((key & 0x80000000u) ? (key & 0x7fffffffu) : ~key);
  }
  return out;
}

namespace {

Image floatImage(const Buffer<float>& b, int w, int h) {
  Image img(w, h, PixelFormat::Float32);
  b.download(std::span<float>(reinterpret_cast<float*>(img.data.data()), std::size_t(w) * h));
  return img;
}

// The first w*h values (visible-grid buffers are padded to a multiple of 4 pixels).
std::vector<std::uint32_t> downloadPixels(const Buffer<std::uint32_t>& b, int w, int h) {
  std::vector<std::uint32_t> out(std::size_t(w) * std::size_t(h));
  b.download(std::span<std::uint32_t>(out));
  return out;
}

Image rgbImage(const Buffer<std::uint32_t>& b, int w, int h) {
  const auto packed = downloadPixels(b, w, h);
  Image img(w, h, PixelFormat::Rgb8);
  for (std::size_t i = 0; i < packed.size(); ++i)
    for (int c = 0; c < 3; ++c) img.data[3 * i + std::size_t(c)] = std::uint8_t(packed[i] >> (8 * c));
  return img;
}

}  // namespace

Image ThermalFusion::temperature() const {
  const Impl& f = visibleGrid(*impl_, "temperature()");
  return floatImage(f.temperature, f.vw, f.vh);
}
Image ThermalFusion::normalised() const {
  const Impl& f = visibleGrid(*impl_, "normalised()");
  return floatImage(f.smoothed, f.vw, f.vh);
}
Image ThermalFusion::fused() const {
  const Impl& f = visibleGrid(*impl_, "fused()");
  return rgbImage(f.fused, f.vw, f.vh);
}
// Not a per-frame product: the frame's passes sample the visible image where they use it, so it
// is registered here, on request, from the last frame's texels.
Image ThermalFusion::visibleUndistorted() const {
  visibleGrid(*impl_, "visibleUndistorted()");
  Impl& f = *impl_;
  const Kernel& k = f.visible(f.rawVisible);
  Stream s(f.ctx);
  s.begin();
  s.dispatch(k, k.groupsFor((std::uint32_t(f.vw * f.vh) + 3) / 4),
             {&f.paramsBuf, f.rawVisible ? &f.visibleRaw : &f.visibleRgba, &f.visibleUndist}, nullptr, 0);
  s.run();
  return rgbImage(f.visibleUndist, f.vw, f.vh);
}

Image ThermalFusion::hotMask() const {
  // The mask pass's own decision: its list of hot pixels (labels are written at hot pixels only).
  const Impl& f = visibleGrid(*impl_, "hotMask()");
  const std::uint32_t n = f.state.download().at(0).hotPixels;
  std::vector<std::uint32_t> hot(n);
  f.hotList.download(std::span<std::uint32_t>(hot));
  Image img(f.vw, f.vh, PixelFormat::Gray8);
  for (std::uint32_t p : hot)
    if (p < img.data.size()) img.data[p] = 255;
  return img;
}

std::vector<std::uint32_t> ThermalFusion::hotLabels() const {
  return downloadPixels(visibleGrid(*impl_, "hotLabels()").hotLabel, impl_->vw, impl_->vh);
}
Image ThermalFusion::thermalTemperature() const { return floatImage(impl_->thermalT, impl_->tw, impl_->th); }
std::vector<std::uint32_t> ThermalFusion::thermalHotMask() const {
  return downloadPixels(impl_->thermalHot, impl_->tw, impl_->th);
}

const Buffer<float>& ThermalFusion::temperatureGpu() const { return visibleGrid(*impl_, "temperatureGpu()").temperature; }
const Buffer<std::uint32_t>& ThermalFusion::hotLabelGpu() const { return visibleGrid(*impl_, "hotLabelGpu()").hotLabel; }
const Buffer<std::uint32_t>& ThermalFusion::fusedGpu() const { return visibleGrid(*impl_, "fusedGpu()").fused; }
const Buffer<std::uint32_t>& ThermalFusion::visibleDecodedGpu() const {
  const Impl& f = visibleGrid(*impl_, "visibleDecodedGpu()");
  if (f.rawVisible)
    throw std::logic_error("ThermalFusion::visibleDecodedGpu(): the last frame was sampled from its raw rgb8/bgr8 bytes "
                           "and not decoded (DeviceFeatures::rgb8TexelBuffers; THERMOMAP_DISABLE=rgb8-texels decodes it)");
  return f.visibleRgba;
}
const Buffer<std::uint32_t>& ThermalFusion::visibleRawGpu() const { return impl_->visibleRaw; }
PixelFormat ThermalFusion::visibleRawFormat() const { return impl_->visibleFormat; }
std::size_t ThermalFusion::visibleRawStride() const { return impl_->visibleStride; }
const Buffer<float>& ThermalFusion::thermalTemperatureGpu() const { return impl_->thermalT; }
const Buffer<std::uint32_t>& ThermalFusion::thermalHotGpu() const { return impl_->thermalHot; }

}  // namespace thermomap::gpu
