// thermomap colourise: one LiDAR scan + one RGB image (+ optionally a thermal image) into a
// coloured voxel map file, with an optional snapshot.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include "core/error.hpp"
#include "gpu/context.hpp"
#include "host/colourise.hpp"
#include "cli/commands.hpp"
#include "host/map_export.hpp"
#include "host/snapshot.hpp"

namespace thermomap::host {

namespace {

struct ColouriseArgs {
  ColouriseFiles files;
  double voxel = 0.05;
  gpu::ColouriseSettings settings;
  std::string out, snapshot, snapshotMode = "rgb", snapshotSize = "1920x1080", snapshotView = "iso";
  double thermalScale = 1, thermalOffset = 0, hotThreshold = 0;
  CLI::Option *thermalScaleGiven = nullptr, *thermalOffsetGiven = nullptr, *hotThresholdGiven = nullptr;
};

// A value only where its option was given: the defaults depend on the thermal image's depth.
std::optional<double> given(const CLI::Option* option, double value) {
  return option->count() > 0 ? std::optional<double>(value) : std::nullopt;
}

}  // namespace

Command addColouriseCommand(CLI::App& app, const GlobalOptions& options) {
  auto args = std::make_shared<ColouriseArgs>();
  Command c;
  c.app = app.add_subcommand("colourise", "Colour one LiDAR cloud from one image (and a thermal image) into a voxel map");
  CLI::App& s = *c.app;
  s.add_option("--cloud", args->files.cloud, "LiDAR cloud: .pcd (ascii/binary/binary_compressed), .ply, .bin (KITTI)")
      ->required();
  s.add_option("--image", args->files.image, "RGB image (.png, .jpg)")->required();
  s.add_option("--camera", args->files.camera, "camera YAML (OpenCV FileStorage or ROS camera_info)")->required();
  s.add_option("--extrinsic", args->files.extrinsic, "YAML with T_camera_lidar (4x4)")->required();
  s.add_option("--thermal", args->files.thermal, "thermal image (8- or 16-bit grey)");
  s.add_option("--thermal-camera", args->files.thermalCamera, "thermal camera YAML");
  s.add_option("--thermal-extrinsic", args->files.thermalExtrinsic, "YAML with T_camera_lidar of the thermal camera");
  args->thermalScaleGiven = s.add_option("--thermal-scale", args->thermalScale,
                                         "temperature = scale * value + offset (default: 8-bit 1, 16-bit 0.01)");
  args->thermalOffsetGiven =
      s.add_option("--thermal-offset", args->thermalOffset, "see --thermal-scale (default: 8-bit 0, 16-bit -273.15)");
  args->hotThresholdGiven =
      s.add_option("--hot-threshold", args->hotThreshold, "label voxels hot where the temperature >= this (C)");
  s.add_option("--voxel", args->voxel, "voxel size in metres")->capture_default_str()->check(CLI::Range(0.001, 100.0));
  s.add_option("--min-range", args->settings.minRange, "metres")->capture_default_str();
  s.add_option("--max-range", args->settings.maxRange, "metres")->capture_default_str();
  s.add_option("--depth-tolerance", args->settings.depthTolerance, "relative depth tolerance of the visibility test")
      ->capture_default_str();
  s.add_option("--neighbourhood", args->settings.neighbourhood, "visibility window radius in pixels")
      ->capture_default_str();
  s.add_option("--margin", args->settings.borderMargin, "image border margin in pixels")->capture_default_str();
  s.add_option("--out", args->out, "map file: .ply, .pcd or .vtp")->required();
  s.add_option("--snapshot", args->snapshot, "also render the map to this PNG");
  s.add_option("--snapshot-mode", args->snapshotMode, "rgb, temperature, fused, semantic")->capture_default_str();
  s.add_option("--snapshot-view", args->snapshotView, "front, top, side, iso, camera (the RGB camera's view)")
      ->capture_default_str();
  s.add_option("--snapshot-size", args->snapshotSize, "WIDTHxHEIGHT")->capture_default_str();
  c.run = [&options, args] {
    ColouriseArgs& a = *args;
    a.files.thermalScale = given(a.thermalScaleGiven, a.thermalScale);
    a.files.thermalOffset = given(a.thermalOffsetGiven, a.thermalOffset);
    a.files.hotThreshold = given(a.hotThresholdGiven, a.hotThreshold);
    SnapshotOptions snap;
    if (!a.snapshot.empty()) {
      snap.mode = parseRenderMode(a.snapshotMode);
      snap.view = a.snapshotView;
      snap.frameStructure = true;
      std::tie(snap.width, snap.height) = parseSize(a.snapshotSize, "--snapshot-size");
    }
    const ColouriseInputs in = loadColouriseInputs(a.files);
    if (!a.snapshot.empty() && a.snapshotView == "camera") {  // from the RGB camera, with its field of view
      snap.view = "iso";
      snap.eye = in.T_W_C.translation();
      snap.target = in.T_W_C * Eigen::Vector3d(0, 0, 10);
      snap.up = -in.T_W_C.linear().col(1);
      snap.fovDegrees = 2.0 * std::atan(0.5 * in.camera.height / in.camera.fy) * 180.0 / M_PI;
      snap.edl = 0;
    }
    gpu::Context context(options.gpu);
    const ColouriseResult r = colourise(context, in, static_cast<float>(a.voxel), a.settings);
    const auto points = compactMap(r.voxels, a.voxel);
    writeMap(a.out, points);
    std::size_t coloured = 0, warm = 0;
    for (const auto& v : r.voxels) {
      coloured += v.coloured();
      warm += v.hasTemperature();
    }
    const gpu::VoxelMapCounters& k = r.rgbCounters;  // the scan once (the thermal pass counts it again)
    std::cout << "points " << k.points << " (dropped " << k.dropped << "), in the image " << k.projected
              << ", visible " << k.visible << ", occluded " << k.occluded << ", out of range/margin " << k.outOfView
              << "\n";
    if (r.thermalCounters) {
      const gpu::VoxelMapCounters& t = *r.thermalCounters;
      std::cout << "thermal camera: in the image " << t.projected << ", visible " << t.visible << ", occluded "
                << t.occluded << ", out of range/margin " << t.outOfView << ", temperature samples "
                << t.temperatureSamples << ", hot " << t.hotSamples << "\n";
    }
    std::cout.flush();
    std::printf("voxels %zu (%.3f m), coloured %zu, with temperature %zu -> %s\n", points.size(), a.voxel, coloured,
                warm, a.out.c_str());
    for (const auto& st : r.stages) std::printf("  gpu %-20s %8.3f ms\n", st.name.c_str(), st.gpuMs);
    if (!a.snapshot.empty()) {
      writePng(a.snapshot, renderSnapshot(context, points, snap, a.voxel));
      std::printf("snapshot -> %s\n", a.snapshot.c_str());
    }
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
