// thermomap fuse: the GPU thermal-visible fusion of one image pair, or of two folders of frames
// in name order (then with the temporal smoothing), into fused.png, hot_mask.png,
// temperature.tiff, regions.json and threshold.json.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "gpu/context.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_fusion.hpp"
#include "host/cli_parse.hpp"
#include "host/cloud_io.hpp"
#include "core/colormap.hpp"
#include "cli/commands.hpp"
#include "host/image_io.hpp"

namespace thermomap::host {

namespace fs = std::filesystem;

namespace {

struct FuseArgs {
  std::string thermal, visible, thermalCamera, visibleCamera, extrinsic, out;
  std::string radiometric = "identity";
  std::string colormap = "ironbow";
  std::string fixedRange, percentiles = "0.01,0.99";
  float k = 1.5f, alpha = 0.6f, depth = 10.0f, wHot = 0.7f, wBase = 0.3f;
  std::optional<float> wGlobal;  // set: one weight everywhere instead of w_hot / w_base
  std::uint32_t minArea = 20;
  double period = 0.1;
};

gpu::Radiometry parseRadiometry(const std::string& spec) {
  gpu::Radiometry r;
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::vector<double> v = colon == std::string::npos ? std::vector<double>{} : parseNumbers(spec.substr(colon + 1), "--radiometric");
  if (kind == "identity" && v.empty()) return r;
  if (kind == "linear" && v.size() == 2) {
    r.model = gpu::RadiometricModel::Linear;
    r.gain = v[0];
    r.offset = v[1];
    return r;
  }
  if (kind == "planck" && (v.size() == 5 || v.size() == 7)) {
    r.model = gpu::RadiometricModel::Planck;
    r.R1 = v[0];
    r.R2 = v[1];
    r.B = v[2];
    r.F = v[3];
    r.O = v[4];
    if (v.size() == 7) {
      r.emissivity = v[5];
      r.reflectedC = v[6];
    }
    return r;
  }
  throw UsageError("--radiometric '" + spec +
                   "': expected identity, linear:GAIN,OFFSET or planck:R1,R2,B,F,O[,EMISSIVITY,REFLECTED_C]");
}

void requireWeight(float w, const char* option) {
  if (!(w >= 0.0f && w <= 1.0f)) throw UsageError(std::string(option) + " " + numberText(w) + ": must be in [0, 1]");
}

// The options whose bad values would otherwise pass unnoticed or surface as a config field's
// name: checked here, naming the option.
void validateOptions(const FuseArgs& a) {
  requireWeight(a.wHot, "--w-hot");
  requireWeight(a.wBase, "--w-base");
  if (a.wGlobal) requireWeight(*a.wGlobal, "--w-global");
  if (!(std::isfinite(a.period) && a.period > 0.0))
    throw UsageError("--period " + numberText(a.period) + ": must be a positive, finite number of seconds");
}

gpu::FusionConfig makeConfig(const FuseArgs& a) {
  validateOptions(a);
  gpu::FusionConfig c;
  c.radiometry = parseRadiometry(a.radiometric);
  c.k = a.k;
  c.alpha = a.alpha;
  c.sceneDepth = a.depth;
  c.wHot = a.wHot;
  c.wBase = a.wBase;
  if (a.wGlobal) {
    c.perPixelWeight = false;
    c.wGlobal = *a.wGlobal;
  }
  c.minRegionArea = a.minArea;
  if (!a.fixedRange.empty()) {
    const auto v = parseNumbers(a.fixedRange, "--fixed-range", 2);
    if (!(v[0] < v[1]))
      throw UsageError("--fixed-range '" + a.fixedRange + "': MIN must be below MAX (degrees C)");
    c.percentileRange = false;
    c.fixedMin = float(v[0]);
    c.fixedMax = float(v[1]);
  }
  const auto p = parseNumbers(a.percentiles, "--percentiles", 2);
  c.pLow = float(p[0]);
  c.pHigh = float(p[1]);
  c.colormap = colormapLut(parseColormap(a.colormap));
  c.validate();
  return c;
}

std::optional<gpu::FusionGeometry> makeGeometry(const FuseArgs& a) {
  const int given = int(!a.thermalCamera.empty()) + int(!a.visibleCamera.empty()) + int(!a.extrinsic.empty());
  if (given == 0) return std::nullopt;
  if (given != 3)
    throw UsageError("--thermal-camera, --visible-camera and --extrinsic go together (or none: registered images)");
  gpu::FusionGeometry g;
  g.visible = readCameraYaml(a.visibleCamera);
  g.thermal = readCameraYaml(a.thermalCamera);
  // The extrinsic file holds T_visible_thermal (thermal -> visible) or T_thermal_visible.
  try {
    g.T_T_V = readTransformYaml(a.extrinsic, "T_thermal_visible");
  } catch (const InputError&) {
    g.T_T_V = readTransformYaml(a.extrinsic, "T_visible_thermal").inverse();
  }
  return g;
}

void writeJson(const fs::path& path, const nlohmann::json& j) {
  writeFileAtomically(path.string(), [&](std::ostream& os) { os << j.dump(2) << "\n"; });
}

void writeOutputs(const fs::path& dir, const gpu::ThermalFusion& fusion) {
  fs::create_directories(dir);
  writeImage(dir / "fused.png", fusion.fused());
  writeImage(dir / "hot_mask.png", fusion.hotMask());
  writeImage(dir / "temperature.tiff", fusion.temperature());
  nlohmann::json regions = nlohmann::json::array();
  for (const gpu::HotRegion& r : fusion.regions())
    regions.push_back({{"id", r.id},
                       {"area_px", r.areaPx},
                       {"bbox", {r.x, r.y, r.w, r.h}},
                       {"centroid", {r.cx, r.cy}},
                       {"max_c", r.maxC},
                       {"mean_c", r.meanC}});
  writeJson(dir / "regions.json", regions);
  const gpu::FusionThreshold t = fusion.threshold();
  writeJson(dir / "threshold.json", {{"mu", t.mu},
                                     {"sigma", t.sigma},
                                     {"T_min", t.tMin},
                                     {"T_max", t.tMax},
                                     {"T_adaptive", t.tAdaptive},
                                     {"T_adaptive_smoothed", t.tAdaptiveSmoothed},
                                     {"valid_pixels", t.validPixels},
                                     {"regions", t.regions},
                                     {"regions_before_area_filter", t.rawRegions},
                                     {"regions_over_limit", t.regionOverflow}});
}

std::vector<fs::path> framesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

int runFuse(const FuseArgs& a, const GlobalOptions& options) {
  const fs::path thermalPath(a.thermal), visiblePath(a.visible), out(a.out);
  const bool sequence = fs::is_directory(thermalPath);
  if (sequence != fs::is_directory(visiblePath))
    throw UsageError("--thermal and --visible must both be files or both be folders");
  const gpu::FusionConfig config = makeConfig(a);
  const auto geometry = makeGeometry(a);
  std::vector<fs::path> thermals{thermalPath}, visibles{visiblePath};
  if (sequence) {
    thermals = framesIn(thermalPath);
    visibles = framesIn(visiblePath);
    if (thermals.size() != visibles.size() || thermals.empty())
      throw InputError("sequence: " + thermalPath.string() + " holds " + std::to_string(thermals.size()) + " frames, " +
                       visiblePath.string() + " holds " + std::to_string(visibles.size()) + " (need the same, > 0)");
  }
  gpu::Context context(options.gpu);
  gpu::Stream stream(context);
  std::unique_ptr<gpu::ThermalFusion> fusion;
  for (std::size_t i = 0; i < thermals.size(); ++i) {
    Image visible = readVisibleImage(visibles[i]);
    Image thermal = readThermalImage(thermals[i]);
    visible.stamp = thermal.stamp = static_cast<std::int64_t>(double(i) * a.period * 1e9);
    if (!fusion)
      fusion = std::make_unique<gpu::ThermalFusion>(context, visible.width, visible.height, thermal.width, thermal.height,
                                                    config, geometry);
    stream.begin();
    fusion->record(stream, visible, thermal);
    stream.run();
    const fs::path dir = sequence ? out / visibles[i].stem() : out;
    writeOutputs(dir, *fusion);
    const gpu::FusionThreshold t = fusion->threshold();
    double gpuMs = 0;
    for (const auto& s : stream.stageTimes()) gpuMs += s.gpuMs;
    std::cout << dir.string() << ": T_adaptive " << t.tAdaptiveSmoothed << ", " << t.regions << " hot regions, "
              << gpuMs << " ms GPU\n";
  }
  return 0;
}

}  // namespace

Command addFuseCommand(CLI::App& app, const GlobalOptions& options) {
  auto args = std::make_shared<FuseArgs>();
  Command c;
  c.app = app.add_subcommand("fuse", "Fuse a thermal and a visible image (or two folders of frames) on the GPU");
  CLI::App* s = c.app;
  s->add_option("--thermal", args->thermal, "Thermal image (16-bit counts or 8-bit display PNG/TIFF), or a folder")->required();
  s->add_option("--visible", args->visible, "Visible image (grey or colour), or a folder")->required();
  s->add_option("--thermal-camera", args->thermalCamera, "Thermal camera YAML (OpenCV FileStorage or ROS camera_info)");
  s->add_option("--visible-camera", args->visibleCamera, "Visible camera YAML");
  s->add_option("--extrinsic", args->extrinsic, "YAML with T_thermal_visible or T_visible_thermal (4x4)");
  s->add_option("--radiometric", args->radiometric,
                "identity | linear:GAIN,OFFSET | planck:R1,R2,B,F,O[,EMISSIVITY,REFLECTED_C]")
      ->capture_default_str();
  s->add_option("--k", args->k, "Threshold: T = mu + k sigma")->capture_default_str();
  s->add_option("--alpha", args->alpha, "Temporal smoothing weight of the current frame")->capture_default_str();
  s->add_option("--colormap", args->colormap, "ironbow | inferno | jet | grey")->capture_default_str();
  s->add_option("--percentiles", args->percentiles, "T_min,T_max percentiles as fractions")->capture_default_str();
  s->add_option("--fixed-range", args->fixedRange, "MIN,MAX degrees C instead of percentiles");
  s->add_option("--min-area", args->minArea, "Smallest hot region kept, pixels")->capture_default_str();
  s->add_option("--depth", args->depth, "Scene depth (m) for the thermal-to-visible warp")->capture_default_str();
  s->add_option("--w-hot", args->wHot, "Thermal weight inside hot regions")->capture_default_str();
  s->add_option("--w-base", args->wBase, "Thermal weight elsewhere")->capture_default_str();
  s->add_option("--w-global", args->wGlobal, "One thermal weight everywhere (instead of --w-hot/--w-base)");
  s->add_option("--period", args->period, "Sequence mode: seconds between frames")->capture_default_str();
  s->add_option("--out", args->out, "Output folder")->required();
  c.run = [args, &options] { return runFuse(*args, options); };
  return c;
}

}  // namespace thermomap::host
