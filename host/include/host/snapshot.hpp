#pragma once
// Off-screen snapshots of a map (gpu::SplatRenderer) written as PNG. Colour modes:
//   rgb          the voxel's mean colour; voxels without an RGB sample (MapPoint::coloured(), e.g.
//                seen only by the thermal camera) in a neutral grey, kUncolouredGrey
//   temperature  the inferno colour map (host/colormap.hpp) over [range], a colour bar with degree ticks
//   fused        the fusion's blend (gpu::FusionConfig, the paper's I_fused = w I_thermal +
//                (1 - w) I_visible): I_thermal the fusion's colour map (fusedColormap) of the
//                temperature over [range], w = wHot for hot voxels (hot probability >= 0.5), wBase
//                elsewhere; I_visible the mean colour, kUncolouredGrey without an RGB sample; the
//                mean colour alone without a temperature
//   semantic     grey geometry; with `semantic` labels the voxels of hot anomalies red and of
//                cold ones blue, without them (a bare PLY) voxels of hot probability >= 0.5 red
// Views: front (looking +y), side (looking -x), top (looking down -z), iso, or eye/target.
// front/side/top are orthographic unless perspective is asked for; iso and eye/target are
// perspective unless orthographic is asked for.
// Framing (frameStructure): the named views frame the structure, not every return. The points
// (the camera-observed ones where there are at least 100) are counted in 0.5 m cells; a point
// belongs to the structure when its cell holds at least a quarter of the count-weighted median
// cell count (far sparse returns, one voxel here and there, do not), and the view fits the 1st..99th
// percentile box of those points into the image. Points outside that box grown by a fifth of its
// size are drawn faded towards the background.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/colormap.hpp"
#include "host/map_point.hpp"

namespace thermomap::gpu {
class Context;
}

namespace thermomap::host {

// Packed RGBA8 (R in the low byte): grey (110, 110, 110), apart from the background (32) and the
// semantic mode's geometry (160).
inline constexpr std::uint32_t kUncolouredGrey = 0xff6e6e6eu;

enum class RenderMode { Rgb, Temperature, Fused, Semantic };
RenderMode parseRenderMode(const std::string& name);  // UsageError for unknown names

// A numbered box drawn over the image (an anomaly: its id, box and kind).
struct SnapshotMarker {
  int id = 0;
  Eigen::Vector3d boxMin = Eigen::Vector3d::Zero(), boxMax = Eigen::Vector3d::Zero();
  bool hot = true;
};

struct SnapshotOptions {
  RenderMode mode = RenderMode::Rgb;
  std::string view = "iso";
  std::optional<Eigen::Vector3d> eye, target, up;  // up: default world +z (+y for top)
  std::optional<bool> orthographic;  // default by view (see above)
  std::vector<Eigen::Vector4d> sections;
  int width = 1920, height = 1080;
  double fovDegrees = 50;
  double splatSize = 0;  // metres; 0: 1.5 x the median spacing (voxel size)
  float edl = 0.3f;
  std::optional<std::pair<float, float>> range;  // temperature colour range; default 2nd..98th percentile
  bool frameStructure = false;  // frame the view on the structure (above), else on every point
  std::vector<std::int8_t> semantic;  // per point: +1 in a hot anomaly, -1 in a cold one, 0 neither
  // Fused mode: the fusion's weights and colour map (gpu::FusionConfig's w_hot, w_base; the
  // `thermomap fuse` / fusion.colormap default).
  float wHot = 0.7f, wBase = 0.3f;
  Colormap fusedColormap = Colormap::Ironbow;
  std::vector<SnapshotMarker> markers;  // each an outline of its projected box with its number
};

struct Snapshot {
  int width = 0, height = 0;
  std::vector<std::uint32_t> rgba;  // RGBA8 rows, R in the low byte
  float rangeLo = 0, rangeHi = 0;   // temperature range used (temperature and fused modes)
  // Where each marker was drawn (its id and outline's pixel box), in the options' order.
  struct Drawn {
    int id = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  std::vector<Drawn> markers;
};

// The structure's box as frameStructure frames it (see above), and which points belong to it.
struct StructureBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  std::vector<char> member;  // per point
};
StructureBox structureBox(const std::vector<MapPoint>& points);
// The share of the structure's voxels that have a temperature (the thermal camera's coverage), 0..1.
double thermalCoverage(const std::vector<MapPoint>& points);

Snapshot renderSnapshot(gpu::Context& context, const std::vector<MapPoint>& points, const SnapshotOptions& options,
                        double voxelSize);
void writePng(const std::filesystem::path& path, const Snapshot& snapshot);  // atomic (temp file + rename)

// Parses "x,y,z" / "nx,ny,nz,d" / "WxH"; UsageError naming the option.
Eigen::Vector3d parseVector3(const std::string& text, const std::string& option);
Eigen::Vector4d parseVector4(const std::string& text, const std::string& option);
std::pair<int, int> parseSize(const std::string& text, const std::string& option);

}  // namespace thermomap::host
