#pragma once
// The snapshots of a run (`thermomap map` writes them, `thermomap report` renders them where a run
// folder lacks them), in DIR: four overviews (rgb, temperature, fused, semantic; iso, framed on the
// structure, host/snapshot.hpp) with every anomaly's numbered box, a floor-plan section (below
// 1.5 m above the floor, from above), and per anomaly `anomaly_<id>_3d.png`: a close-up along its
// surface normal in temperature mode (the colour range of what it frames), whatever stands more
// than 0.6 m in front of the surface cut away, the anomaly outlined.
#include <filesystem>
#include <string>
#include <vector>

#include "core/colormap.hpp"
#include "host/anomalies.hpp"
#include "host/map_point.hpp"

namespace thermomap::gpu {
class Context;
}

namespace thermomap::host {

struct RunSnapshotOptions {
  int width = 1280, height = 800;     // the overviews'
  int closeUpWidth = 960, closeUpHeight = 720;
  double voxelSize = 0.05;
  // The fused overview blends as the run's fusion does (gpu::FusionConfig, fusion.colormap).
  float wHot = 0.7f, wBase = 0.3f;
  Colormap fusedColormap = Colormap::Ironbow;
};

// anomalyOf: per point, its anomaly's id (0: none; may be empty). Returns the files written, as
// "<DIR's name>/<file>".
std::vector<std::string> writeRunSnapshots(gpu::Context& context, const std::filesystem::path& dir,
                                           const std::vector<MapPoint>& points, const std::vector<int>& anomalyOf,
                                           const std::vector<Anomaly>& anomalies, const RunSnapshotOptions& options);

// The close-up's file name: anomaly_<id>_3d.png.
std::string closeUpName(int id);

}  // namespace thermomap::host
