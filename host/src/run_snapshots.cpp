#include "host/run_snapshots.hpp"

#include <algorithm>
#include <cmath>

#include "host/snapshot.hpp"

namespace thermomap::host {
namespace {

std::vector<SnapshotMarker> markersOf(const std::vector<Anomaly>& anomalies) {
  std::vector<SnapshotMarker> m;
  for (const Anomaly& a : anomalies) m.push_back({a.id, a.boxMin, a.boxMax, a.kind == "hot"});
  return m;
}

// The close-up of one anomaly: from along its normal (iso where it has none), at a distance that
// frames its box with a metre of context, or half its size where that is more.
SnapshotOptions closeUp(const std::vector<MapPoint>& points, const Anomaly& a, const RunSnapshotOptions& r) {
  SnapshotOptions o;
  o.mode = RenderMode::Temperature;
  o.width = r.closeUpWidth;
  o.height = r.closeUpHeight;
  o.fovDegrees = 40;
  const Eigen::Vector3d extent = a.boxMax - a.boxMin;
  const double context = std::max(1.0, 0.5 * extent.maxCoeff());
  const double half = 0.5 * extent.norm() + context;
  const Eigen::Vector3d n = a.normal.norm() > 0.5 ? a.normal.normalized() : Eigen::Vector3d(1, -1, 0.8).normalized();
  const double aspect = double(o.width) / double(o.height);
  const double distance = half / std::tan(0.5 * o.fovDegrees * M_PI / 180.0) / std::min(1.0, aspect) * 1.1;
  o.target = a.centroid;
  o.eye = a.centroid + n * distance;
  o.up = std::abs(n.z()) > 0.9 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(0, 0, 1);
  o.orthographic = false;
  // Keep what lies behind a plane 0.6 m in front of the surface: n . p <= n . c + 0.6.
  o.sections.push_back(Eigen::Vector4d(-n.x(), -n.y(), -n.z(), n.dot(a.centroid) + 0.6));
  // The colour range of what the view frames (2nd..98th percentile), the anomaly's extremes in it.
  std::vector<float> t;
  for (const MapPoint& p : points) {
    const Eigen::Vector3d q(p.position.x, p.position.y, p.position.z);
    if (std::isfinite(p.temperature) && (q - a.centroid).norm() <= half) t.push_back(p.temperature);
  }
  if (t.size() >= 10) {
    std::sort(t.begin(), t.end());
    float lo = t[std::size_t(0.02 * double(t.size() - 1))], hi = t[std::size_t(0.98 * double(t.size() - 1))];
    if (std::isfinite(a.maxC)) {
      lo = std::min(lo, float(a.maxC));
      hi = std::max(hi, float(a.maxC));
    }
    if (hi > lo) o.range = std::make_pair(lo, hi);
  }
  o.markers = {{a.id, a.boxMin, a.boxMax, a.kind == "hot"}};
  return o;
}

}  // namespace

std::string closeUpName(int id) { return "anomaly_" + std::to_string(id) + "_3d.png"; }

std::vector<std::string> writeRunSnapshots(gpu::Context& context, const std::filesystem::path& dir,
                                           const std::vector<MapPoint>& points, const std::vector<int>& anomalyOf,
                                           const std::vector<Anomaly>& anomalies, const RunSnapshotOptions& r) {
  std::filesystem::create_directories(dir);
  const std::string folder = dir.filename().string();
  std::vector<std::string> files;
  std::vector<std::int8_t> semantic(anomalyOf.size(), 0);
  for (std::size_t i = 0; i < anomalyOf.size(); ++i)
    for (const Anomaly& a : anomalies)
      if (a.id == anomalyOf[i]) semantic[i] = a.kind == "hot" ? 1 : -1;
  struct Shot {
    const char* name;
    RenderMode mode;
    const char* view;
    bool section;
  };
  const Shot shots[] = {{"overview_rgb.png", RenderMode::Rgb, "iso", false},
                        {"overview_temperature.png", RenderMode::Temperature, "iso", false},
                        {"overview_fused.png", RenderMode::Fused, "iso", false},
                        {"overview_semantic.png", RenderMode::Semantic, "iso", false},
                        {"section_temperature.png", RenderMode::Temperature, "top", true}};
  double zLo = 1e300;
  for (const MapPoint& p : points) zLo = std::min(zLo, double(p.position.z));
  for (const Shot& s : shots) {
    SnapshotOptions so;
    so.mode = s.mode;
    so.view = s.view;
    so.width = r.width;
    so.height = r.height;
    so.frameStructure = true;
    so.wHot = r.wHot;
    so.wBase = r.wBase;
    so.fusedColormap = r.fusedColormap;
    so.markers = markersOf(anomalies);
    if (s.mode == RenderMode::Semantic) so.semantic = semantic;
    if (s.section) so.sections.push_back(Eigen::Vector4d(0, 0, -1, zLo + 1.5));
    writePng(dir / s.name, renderSnapshot(context, points, so, r.voxelSize));
    files.push_back(folder + "/" + s.name);
  }
  for (const Anomaly& a : anomalies) {
    writePng(dir / closeUpName(a.id), renderSnapshot(context, points, closeUp(points, a, r), r.voxelSize));
    files.push_back(folder + "/" + closeUpName(a.id));
  }
  return files;
}

}  // namespace thermomap::host
