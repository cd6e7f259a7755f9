// thermomap render: an off-screen snapshot of a map file.
#include <cstdio>

#include "core/error.hpp"
#include "gpu/context.hpp"
#include "host/cloud_io.hpp"
#include "cli/commands.hpp"
#include "host/map_export.hpp"
#include "host/snapshot.hpp"

namespace thermomap::host {

namespace {

struct RenderArgs {
  std::string map, mode = "rgb", view = "iso", eye, target, size = "1920x1080", range, out;
  std::vector<std::string> sections;
  bool ortho = false, perspective = false;
  double fov = 50, splat = 0, voxel = 0.05;
  float edl = 0.3f;
  const CLI::Option* viewGiven = nullptr;
};

}  // namespace

Command addRenderCommand(CLI::App& app, const GlobalOptions& options) {
  auto args = std::make_shared<RenderArgs>();
  Command c;
  c.app = app.add_subcommand("render", "Render a map (.ply) off-screen to a PNG");
  CLI::App& s = *c.app;
  s.add_option("map", args->map, "map file (.ply as thermomap writes it)")->required();
  s.add_option("--mode", args->mode, "rgb, temperature, fused, semantic")->capture_default_str();
  args->viewGiven = s.add_option("--view", args->view, "front, top, side, iso (or --eye with --target)")
                        ->capture_default_str();
  s.add_option("--eye", args->eye, "camera position x,y,z (with --target; instead of --view)");
  s.add_option("--target", args->target, "look-at point x,y,z (with --eye)");
  s.add_option("--section", args->sections, "clip plane \"nx,ny,nz,d\": keep n.p + d >= 0 (up to 4)");
  s.add_option("--size", args->size, "WIDTHxHEIGHT")->capture_default_str();
  s.add_flag("--ortho", args->ortho, "orthographic projection");
  s.add_flag("--perspective", args->perspective, "perspective projection");
  s.add_option("--fov", args->fov, "vertical field of view, degrees")->capture_default_str()->check(CLI::Range(1.0, 170.0));
  s.add_option("--splat", args->splat, "splat size in metres (default 1.5 x --voxel)");
  s.add_option("--voxel", args->voxel, "the map's voxel size in metres")->capture_default_str();
  s.add_option("--edl", args->edl, "eye-dome lighting strength (0 = off)")->capture_default_str();
  s.add_option("--range", args->range, "temperature colour range lo,hi (C)");
  s.add_option("--out", args->out, "PNG file")->required();
  c.run = [&options, args] {
    const RenderArgs& a = *args;
    SnapshotOptions o;
    o.mode = parseRenderMode(a.mode);
    o.view = a.view;
    if (a.ortho && a.perspective) throw UsageError("--ortho and --perspective exclude each other");
    if (a.ortho || a.perspective) o.orthographic = a.ortho;
    if (a.eye.empty() != a.target.empty())
      throw UsageError(a.eye.empty() ? "--target needs --eye (the camera position)"
                                     : "--eye needs --target (the look-at point)");
    if (!a.eye.empty() && a.viewGiven->count() > 0)
      throw UsageError("--view and --eye/--target are alternatives: give one or the other");
    if (!a.eye.empty()) {
      o.eye = parseVector3(a.eye, "--eye");
      o.target = parseVector3(a.target, "--target");
    }
    if (a.sections.size() > 4) throw UsageError("--section: at most 4 planes");
    for (const auto& sec : a.sections) o.sections.push_back(parseVector4(sec, "--section"));
    std::tie(o.width, o.height) = parseSize(a.size, "--size");
    o.fovDegrees = a.fov;
    o.splatSize = a.splat;
    o.edl = a.edl;
    if (!a.range.empty()) {
      const Eigen::Vector4d r4 = parseVector4(a.range + ",0,0", "--range");
      if (!(r4.y() > r4.x())) throw UsageError("--range: lo must be below hi");
      o.range = std::make_pair(float(r4.x()), float(r4.y()));
    }
    const auto points = readMapPly(a.map);
    gpu::Context context(options.gpu);
    const Snapshot snap = renderSnapshot(context, points, o, a.voxel);
    writePng(a.out, snap);
    std::printf("%zu points, %dx%d, mode %s -> %s\n", points.size(), snap.width, snap.height, a.mode.c_str(),
                a.out.c_str());
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
