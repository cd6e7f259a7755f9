// thermomap compare: maps of the same place from sessions at different times of day, aligned onto
// the first, rendered side by side on one temperature scale, with per-voxel change maps.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "gpu/context.hpp"
#include "cli/commands.hpp"
#include "host/map_compare.hpp"
#include "host/map_export.hpp"
#include "host/snapshot.hpp"

namespace thermomap::host {

namespace {

struct CompareArgs {
  std::vector<std::string> dirs, views{"iso", "front"};
  std::string out, size = "640x480", range;
  double voxel = 0.05, maxDistance = 0, minOverlap = 0.3;
  int iterations = 30;
  bool noImages = false;
};

nlohmann::json matrixJson(const Eigen::Isometry3d& T) {
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T.matrix()(r, c));
    m.push_back(row);
  }
  return m;
}

nlohmann::json numberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

AlignOptions alignOptions(const CompareArgs& a) {
  AlignOptions ao;
  ao.voxelSize = a.voxel;
  ao.finalDistance = 2 * a.voxel;
  ao.maxDistance = a.maxDistance > 0 ? a.maxDistance : 6 * a.voxel;
  ao.iterations = a.iterations;
  ao.minOverlap = a.minOverlap;
  return ao;
}

// The sessions' maps in the first one's frame, with each one's alignment onto it (the first: identity).
struct AlignedSessions {
  std::vector<Alignment> alignments;
  std::vector<std::vector<MapPoint>> maps;
};

AlignedSessions alignSessions(const std::vector<SessionMap>& sessions, const AlignOptions& ao) {
  // Every session's world frame is its first IMU pose: identity is the start, ICP the refinement.
  AlignedSessions r;
  r.alignments.resize(sessions.size());
  r.maps.resize(sessions.size());
  std::vector<Alignment>& alignments = r.alignments;
  r.maps[0] = sessions[0].points;
  for (std::size_t k = 1; k < sessions.size(); ++k) {
    try {
      alignments[k] = alignMaps(sessions[0].points, sessions[k].points, Eigen::Isometry3d::Identity(), ao);
    } catch (const InputError& e) {
      throw InputError("'" + sessions[k].dir.string() + "' onto '" + sessions[0].dir.string() + "': " + e.what());
    }
    r.maps[k] = transformMap(sessions[k].points, alignments[k].T_ref_map);
    const Eigen::AngleAxisd aa(alignments[k].T_ref_map.rotation());
    std::printf("%s -> %s: %.3f deg, %.3f m, ICP rms %.4f m, overlap %.1f%% (%d iterations)\n",
                sessions[k].name.c_str(), sessions[0].name.c_str(), aa.angle() * 180 / M_PI,
                alignments[k].T_ref_map.translation().norm(), alignments[k].rms, 100 * alignments[k].overlap,
                alignments[k].iterations);
  }
  alignments[0].overlap = 1;
  return r;
}

// The shared temperature scale: --range, else the 2nd..98th percentile of all maps.
std::pair<float, float> temperatureScale(const std::vector<std::vector<MapPoint>>& maps, const std::string& rangeText) {
  std::vector<const std::vector<MapPoint>*> all;
  for (const auto& m : maps) all.push_back(&m);
  std::pair<float, float> range{temperatureQuantile(all, 0.02), temperatureQuantile(all, 0.98)};
  if (!rangeText.empty()) {
    const Eigen::Vector4d r4 = parseVector4(rangeText + ",0,0", "--range");
    if (!(r4.y() > r4.x())) throw UsageError("--range: lo must be below hi");
    range = {float(r4.x()), float(r4.y())};
  }
  if (!std::isfinite(range.first)) range = {0.0f, 1.0f};  // no thermal samples in any map
  if (!(range.second > range.first)) range.second = range.first + 1.0f;
  return range;
}

// The temperature and RGB grids of all sessions, written to out and named in files.
void writeGrids(const CompareArgs& a, const GlobalOptions& options, const std::vector<SessionMap>& sessions,
                const std::vector<std::vector<MapPoint>>& aligned, std::pair<float, float> range,
                const std::filesystem::path& out, nlohmann::json& files) {
  GridOptions go;
  go.views = a.views;
  std::tie(go.cellWidth, go.cellHeight) = parseSize(a.size, "--size");
  go.range = range;
  go.voxelSize = a.voxel;
  std::vector<GridSession> grid;
  for (std::size_t k = 0; k < sessions.size(); ++k) grid.push_back({sessions[k].name, &aligned[k]});
  gpu::Context context(options.gpu);
  go.mode = RenderMode::Temperature;
  writePng(out / "compare_temperature.png", renderCompareGrid(context, grid, go));
  go.mode = RenderMode::Rgb;
  writePng(out / "compare_rgb.png", renderCompareGrid(context, grid, go));
  files.push_back("compare_temperature.png");
  files.push_back("compare_rgb.png");
}

nlohmann::json sessionsJson(const std::vector<SessionMap>& sessions, const std::vector<Alignment>& alignments) {
  nlohmann::json sj = nlohmann::json::array();
  for (std::size_t k = 0; k < sessions.size(); ++k) {
    std::size_t withT = 0;
    for (const MapPoint& p : sessions[k].points) withT += std::isfinite(p.temperature);
    const std::vector<const std::vector<MapPoint>*> one{&sessions[k].points};
    sj.push_back({{"name", sessions[k].name},
                  {"dir", sessions[k].dir.string()},
                  {"voxels", sessions[k].points.size()},
                  {"voxels_with_temperature", withT},
                  {"trajectory_length_m", sessions[k].trajectoryLength},
                  {"temperature_range", {{"p02", numberOrNull(temperatureQuantile(one, 0.02))},
                                         {"p98", numberOrNull(temperatureQuantile(one, 0.98))},
                                         {"min", numberOrNull(temperatureQuantile(one, 0.0))},
                                         {"max", numberOrNull(temperatureQuantile(one, 1.0))}}},
                  {"T_ref_session", matrixJson(alignments[k].T_ref_map)},
                  {"icp_rms_m", alignments[k].rms},
                  {"overlap", alignments[k].overlap},
                  {"icp_iterations", alignments[k].iterations}});
  }
  return sj;
}

// Each consecutive pair's change map, written to out and named in files; returns the pairs' report.
nlohmann::json comparePairs(const std::vector<SessionMap>& sessions, const AlignedSessions& r, double voxel,
                            const std::filesystem::path& out, nlohmann::json& files) {
  const std::vector<Alignment>& alignments = r.alignments;
  const std::vector<std::vector<MapPoint>>& aligned = r.maps;
  nlohmann::json pj = nlohmann::json::array();
  for (std::size_t k = 0; k + 1 < sessions.size(); ++k) {
    const TemperatureChange c = temperatureChange(aligned[k], aligned[k + 1], voxel);
    const std::string file = "change_" + std::to_string(k + 1) + "_" + std::to_string(k + 2) + ".ply";
    writePly(out / file, aligned[k + 1], "temperature_change", c.change);
    files.push_back(file);
    pj.push_back({{"from", sessions[k].name},
                  {"to", sessions[k + 1].name},
                  {"file", file},
                  {"T_from_to", matrixJson(alignments[k].T_ref_map.inverse() * alignments[k + 1].T_ref_map)},
                  {"icp_rms_m", alignments[k + 1].rms},
                  {"overlap", alignments[k + 1].overlap},
                  {"matched", c.matched},
                  {"compared_voxels", c.compared},
                  {"mean_change_k", c.mean},
                  {"mean_abs_change_k", c.meanAbs},
                  {"median_abs_change_k", c.medianAbs},
                  {"p95_abs_change_k", c.p95Abs}});
    std::printf("%s -> %s: %zu voxels compared (%.1f%% matched), mean change %+.2f K, |change| median %.2f K, p95 %.2f K -> %s\n",
                sessions[k].name.c_str(), sessions[k + 1].name.c_str(), c.compared, 100 * c.matched, c.mean,
                c.medianAbs, c.p95Abs, (out / file).string().c_str());
  }
  return pj;
}

int runCompare(const CompareArgs& a, const GlobalOptions& options) {
  if (a.dirs.size() < 2) throw UsageError("compare: give at least two map folders");
  if (!(a.voxel > 0)) throw UsageError("--voxel must be positive");
  std::vector<SessionMap> sessions;
  for (const auto& d : a.dirs) sessions.push_back(readSession(d));
  const std::filesystem::path out = a.out;
  std::filesystem::create_directories(out);

  const AlignedSessions aligned = alignSessions(sessions, alignOptions(a));
  const std::pair<float, float> range = temperatureScale(aligned.maps, a.range);
  nlohmann::json files = nlohmann::json::array();
  if (!a.noImages) writeGrids(a, options, sessions, aligned.maps, range, out, files);
  const nlohmann::json sj = sessionsJson(sessions, aligned.alignments);
  const nlohmann::json pj = comparePairs(sessions, aligned, a.voxel, out, files);
  const nlohmann::json report = {{"reference", sessions[0].name},
                                 {"voxel_size", a.voxel},
                                 {"temperature_scale", {range.first, range.second}},
                                 {"sessions", sj},
                                 {"pairs", pj},
                                 {"outputs", files}};
  writeFileAtomically((out / "compare.json").string(), [&](std::ostream& o) { o << report.dump(2) << "\n"; });
  std::printf("temperature scale %.1f..%.1f C; outputs in %s\n", double(range.first), double(range.second),
              out.string().c_str());
  return 0;
}

}  // namespace

Command addCompareCommand(CLI::App& app, const GlobalOptions& options) {
  auto args = std::make_shared<CompareArgs>();
  Command c;
  c.app = app.add_subcommand("compare", "Compare maps of the same place from sessions at different times of day");
  CLI::App& s = *c.app;
  s.add_option("dirs", args->dirs, "output folders of thermomap map (map.ply, trajectory.tum); the first is the reference")
      ->required()
      ->expected(2, 64);
  s.add_option("--out", args->out, "output folder")->required();
  s.add_option("--voxel", args->voxel, "the maps' voxel size in metres (change partners within one voxel)")->capture_default_str();
  s.add_option("--max-distance", args->maxDistance, "ICP correspondence distance of the first iteration, metres (default 6 x --voxel)");
  s.add_option("--iterations", args->iterations, "ICP iterations at most")->capture_default_str()->check(CLI::Range(1, 500));
  s.add_option("--min-overlap", args->minOverlap, "least share of voxels with a partner after alignment")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  s.add_option("--views", args->views, "grid rows: iso, front, side, top")->delimiter(',')->capture_default_str();
  s.add_option("--size", args->size, "size of one grid cell, WIDTHxHEIGHT")->capture_default_str();
  s.add_option("--range", args->range, "temperature scale lo,hi (C; default the 2nd..98th percentile of all maps)");
  s.add_flag("--no-images", args->noImages, "skip the grids (no GPU needed)");
  c.run = [&options, args] { return runCompare(*args, options); };
  return c;
}

}  // namespace thermomap::host
