// Time-of-day comparison: ICP alignment of two sessions' voxel maps, per-voxel
// temperature change, the shared-scale grid and the compare command, on a synthetic box room.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "core/error.hpp"
#include "host/map_compare.hpp"
#include "host/map_export.hpp"
#include "core/trajectory.hpp"
#include "support/gpu_test.hpp"
#include "support/run_cli.hpp"

namespace thermomap::host {
namespace {

constexpr double kVoxel = 0.05;
constexpr double kWarmWallX = 2.0;  // the wall that warms by 3 K in the second session

// Room x in [-2, 2], y in [-1.5, 1.5], z in [0, 2.5] (world = the first session's frame).
double baseTemperature(const Eigen::Vector3d& w) { return 20.0 + 0.4 * w.z() + 0.2 * w.x(); }

// The room as a session with world-to-session transform T_S_W would map it: dense surface
// samples voxelised in the session's own frame (so the two sessions' voxels are different
// samples of the surfaces, not copies). The ceiling has no thermal samples.
std::vector<MapPoint> boxRoom(const Eigen::Isometry3d& T_S_W, double warmWall) {
  struct Acc {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double t = 0;
    int n = 0;
    bool thermal = true;
  };
  std::map<std::tuple<long, long, long>, Acc> voxels;
  const double step = 0.0125;
  const auto add = [&](const Eigen::Vector3d& w, bool thermal) {
    const Eigen::Vector3d s = T_S_W * w;
    const auto key = std::make_tuple(long(std::floor(s.x() / kVoxel)), long(std::floor(s.y() / kVoxel)),
                                     long(std::floor(s.z() / kVoxel)));
    Acc& a = voxels[key];
    a.sum += s;
    a.t += baseTemperature(w) + (std::abs(w.x() - kWarmWallX) < 1e-9 ? warmWall : 0.0);
    a.thermal = a.thermal && thermal;
    ++a.n;
  };
  for (double u = -2; u <= 2 + 1e-9; u += step)
    for (double v = -1.5; v <= 1.5 + 1e-9; v += step) add({u, v, 0}, true), add({u, v, 2.5}, false);
  for (double u = -2; u <= 2 + 1e-9; u += step)
    for (double z = step; z < 2.5 - 1e-9; z += step) add({u, -1.5, z}, true), add({u, 1.5, z}, true);
  for (double v = -1.5 + step; v < 1.5 - 1e-9; v += step)
    for (double z = step; z < 2.5 - 1e-9; z += step) add({-2, v, z}, true), add({2, v, z}, true);
  std::vector<MapPoint> out;
  for (const auto& [key, a] : voxels) {
    MapPoint m;
    const Eigen::Vector3d c = a.sum / a.n;
    m.position = {float(c.x()), float(c.y()), float(c.z())};
    m.rgb = {200, 180, 150};
    m.observations = 3;
    m.points = std::uint32_t(a.n);
    m.temperature = a.thermal ? float(a.t / a.n) : std::numeric_limits<float>::quiet_NaN();
    out.push_back(m);
  }
  return out;
}

Eigen::Isometry3d knownMotion() {  // T_A_B: 2 deg yaw and 10 cm
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.06, -0.05, 0.06);  // |t| = 0.0985 m
  return T;
}

struct Sessions {
  std::vector<MapPoint> a, b;
};

const Sessions& sessions() {
  static const Sessions s{boxRoom(Eigen::Isometry3d::Identity(), 0.0), boxRoom(knownMotion().inverse(), 3.0)};
  return s;
}

AlignOptions alignOptions() {
  AlignOptions o;
  o.voxelSize = kVoxel;
  o.maxDistance = 6 * kVoxel;
  o.finalDistance = 2 * kVoxel;
  return o;
}

TEST(MapCompare, AlignmentRecoversTheKnownMotion) {
  const Sessions& s = sessions();
  ASSERT_GT(s.a.size(), 15000u);
  const Alignment al = alignMaps(s.a, s.b, Eigen::Isometry3d::Identity(), alignOptions());
  const Eigen::Isometry3d err = knownMotion().inverse() * al.T_ref_map;
  const double angleDeg = Eigen::AngleAxisd(err.rotation()).angle() * 180.0 / M_PI;
  std::printf("%zu / %zu voxels: rotation error %.4f deg, translation error %.2f mm, rms %.2f mm, overlap %.1f%%, %d iterations\n",
              s.a.size(), s.b.size(), angleDeg, 1e3 * err.translation().norm(), 1e3 * al.rms, 100 * al.overlap,
              al.iterations);
  EXPECT_LT(angleDeg, 0.2);
  EXPECT_LT(err.translation().norm(), 0.01);
  EXPECT_LT(al.rms, 0.01);
  EXPECT_GT(al.overlap, 0.9);
}

TEST(MapCompare, ChangeMapReadsTheWarmedWall) {
  const Sessions& s = sessions();
  const Alignment al = alignMaps(s.a, s.b, Eigen::Isometry3d::Identity(), alignOptions());
  const std::vector<MapPoint> b = transformMap(s.b, al.T_ref_map);
  const TemperatureChange c = temperatureChange(s.a, b, kVoxel);
  ASSERT_EQ(c.change.size(), b.size());
  EXPECT_GT(c.matched, 0.95);
  std::vector<float> wall, rest;
  std::size_t ceilingNaN = 0, ceiling = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const glm::vec3 p = b[i].position;
    if (p.z > 2.45f) {  // the ceiling has no thermal samples
      ++ceiling;
      ceilingNaN += std::isnan(c.change[i]);
      continue;
    }
    if (!std::isfinite(c.change[i])) continue;
    const bool interior = std::abs(p.y) < 1.35f && p.z > 0.15f && p.z < 2.35f;
    if (std::abs(p.x - float(kWarmWallX)) < 0.02f && interior) wall.push_back(c.change[i]);
    else if (p.x < float(kWarmWallX) - 0.15f) rest.push_back(std::abs(c.change[i]));
  }
  ASSERT_GT(wall.size(), 2000u);
  ASSERT_GT(rest.size(), 10000u);
  EXPECT_GT(ceiling, 1000u);
  EXPECT_EQ(ceilingNaN, ceiling);
  std::sort(wall.begin(), wall.end());
  std::sort(rest.begin(), rest.end());
  std::printf("warmed wall: median %.3f K (p5 %.3f, p95 %.3f); elsewhere |change| median %.3f K, p95 %.3f K\n",
              double(wall[wall.size() / 2]), double(wall[wall.size() / 20]), double(wall[wall.size() * 19 / 20]),
              double(rest[rest.size() / 2]), double(rest[rest.size() * 19 / 20]));
  EXPECT_NEAR(wall[wall.size() / 2], 3.0f, 0.05f);
  EXPECT_NEAR(wall[wall.size() / 20], 3.0f, 0.1f);       // 5th percentile
  EXPECT_NEAR(wall[wall.size() * 19 / 20], 3.0f, 0.1f);  // 95th
  EXPECT_LT(rest[rest.size() / 2], 0.03f);
  EXPECT_LT(rest[rest.size() * 19 / 20], 0.08f);
  // The summary: a fifth or so of the compared voxels changed by 3 K, the rest by ~0.
  EXPECT_GT(c.compared, 15000u);
  EXPECT_GT(c.mean, 0.2);
  EXPECT_LT(c.mean, 1.0);
  EXPECT_LT(c.medianAbs, 0.05);
  EXPECT_NEAR(c.p95Abs, 3.0, 0.1);
}

TEST(MapCompare, NonOverlappingMapsAreRefused) {
  const Sessions& s = sessions();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(20, 0, 0);
  const std::vector<MapPoint> elsewhere = transformMap(s.b, far);
  try {
    alignMaps(s.a, elsewhere, Eigen::Isometry3d::Identity(), alignOptions());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("maps do not overlap"), std::string::npos) << e.what();
  }
}

std::filesystem::path tempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("thermomap_compare_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(MapCompare, MissingMapNamesTheFolder) {
  const auto d = tempDir("empty_session");
  try {
    readSession(d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(d.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("map.ply"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readSession(d / "does_not_exist"), InputError);
  std::filesystem::remove_all(d.parent_path());
}

TEST(MapCompare, PlyWithAScalarColumnRoundTrips) {
  std::vector<MapPoint> pts(3);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].position = {float(i), 1.0f, 2.0f};
    pts[i].temperature = 20.0f + float(i);
  }
  const std::vector<float> values{1.5f, std::numeric_limits<float>::quiet_NaN(), -2.25f};
  const auto file = tempDir("ply") / "change.ply";
  writePly(file, pts, "temperature_change", values);
  const auto back = readMapPly(file);  // the usual reader still reads it
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2].position.x, 2.0f);
  EXPECT_EQ(back[1].temperature, 21.0f);
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto end = text.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(text.substr(0, end).find("property float temperature_change\n"), std::string::npos);
  const std::size_t body = end + 11, record = 51;  // the map's 47 bytes (with apparent_temperature) and the column
  ASSERT_EQ(text.size(), body + 3 * record);
  for (std::size_t i = 0; i < 3; ++i) {
    float v;
    std::memcpy(&v, text.data() + body + i * record + 47, 4);
    if (std::isnan(values[i])) EXPECT_TRUE(std::isnan(v));
    else EXPECT_EQ(v, values[i]);
  }
  EXPECT_THROW(writePly(file, pts, "temperature_change", {1.0f}), InputError);
  std::filesystem::remove_all(file.parent_path().parent_path());
}

TEST(MapCompare, SharedScaleAndEmptyMaps) {
  std::vector<MapPoint> a(51), b(51);
  for (int i = 0; i <= 50; ++i) a[std::size_t(i)].temperature = float(2 * i), b[std::size_t(i)].temperature = float(2 * i + 1);
  b[7].temperature = std::numeric_limits<float>::quiet_NaN();  // 15 is missing: 101 values less one
  EXPECT_EQ(temperatureQuantile({&a, &b}, 0.0), 0.0f);
  EXPECT_EQ(temperatureQuantile({&a, &b}, 1.0), 101.0f);
  EXPECT_EQ(temperatureQuantile({&a, &b}, 0.5), 51.0f);  // 100 values 0..101 without 15: index 50
  const std::vector<MapPoint> none(3, MapPoint{});
  std::vector<MapPoint> cold = none;
  for (auto& p : cold) p.temperature = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isnan(temperatureQuantile({&cold}, 0.5)));
  const TemperatureChange c = temperatureChange({}, a, kVoxel);
  ASSERT_EQ(c.change.size(), a.size());
  EXPECT_EQ(c.matched, 0.0);
  EXPECT_EQ(c.compared, 0u);
  EXPECT_TRUE(std::isnan(c.change[0]));
}

class CompareGridTest : public test::GpuTest {};

TEST_F(CompareGridTest, SameCameraAndScaleInEveryColumn) {
  const Sessions& s = sessions();
  const Alignment al = alignMaps(s.a, s.b, Eigen::Isometry3d::Identity(), alignOptions());
  const std::vector<MapPoint> b = transformMap(s.b, al.T_ref_map);
  GridOptions o;
  o.cellWidth = 160;
  o.cellHeight = 120;
  o.range = {19.0f, 25.0f};
  const auto cell = [&](const Snapshot& g, int col, int row) {
    std::vector<std::uint32_t> c;
    for (int y = row * o.cellHeight + 40; y < (row + 1) * o.cellHeight; ++y)  // below the label
      for (int x = col * o.cellWidth; x < (col + 1) * o.cellWidth; ++x) c.push_back(g.rgba[std::size_t(y) * std::size_t(g.width) + std::size_t(x)]);
    return c;
  };
  const Snapshot same = renderCompareGrid(context(), {{"A", &s.a}, {"A", &s.a}}, o);
  ASSERT_EQ(same.width, 320);
  ASSERT_EQ(same.height, 240);
  EXPECT_EQ(cell(same, 0, 0), cell(same, 1, 0));
  EXPECT_EQ(cell(same, 0, 1), cell(same, 1, 1));
  EXPECT_NE(cell(same, 0, 0), cell(same, 0, 1));  // iso and front differ
  // The aligned, partly warmed second session under the same camera and scale: the warmed wall
  // changes colour, the rest of the view hardly does.
  const Snapshot diff = renderCompareGrid(context(), {{"A", &s.a}, {"A", &b}}, o);
  const auto a0 = cell(diff, 0, 0), b0 = cell(diff, 1, 0);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < a0.size(); ++i) changed += a0[i] != b0[i];
  EXPECT_GT(changed, a0.size() / 50);
  EXPECT_LT(changed, a0.size() * 3 / 4);
}

TEST(CompareCli, WritesGridsChangeMapsAndReport) {
  const Sessions& s = sessions();
  const auto root = tempDir("cli");
  const auto d1 = root / "09-26", d2 = root / "14-12", out = root / "out";
  std::filesystem::create_directories(d1);
  std::filesystem::create_directories(d2);
  writePly(d1 / "map.ply", s.a);
  writePly(d2 / "map.ply", s.b);
  Trajectory t;
  t.append(0, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translation().x() = 1.5;
  t.append(1000000000, step);
  t.writeTum(d1 / "trajectory.tum");
  const auto r = test::runThermomap("compare " + d1.string() + " " + d2.string() + " --out " + out.string() +
                                    " --size 160x120");
  ASSERT_EQ(r.code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  for (const char* f : {"compare_temperature.png", "compare_rgb.png", "change_1_2.ply", "compare.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  std::ifstream in(out / "compare.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["sessions"].size(), 2u);
  EXPECT_EQ(j["sessions"][0]["name"], "09-26");
  EXPECT_NEAR(j["sessions"][0]["trajectory_length_m"].get<double>(), 1.5, 1e-9);
  ASSERT_EQ(j["pairs"].size(), 1u);
  const auto& p = j["pairs"][0];
  EXPECT_NEAR(p["T_from_to"][0][3].get<double>(), 0.06, 0.01);
  EXPECT_NEAR(p["T_from_to"][1][0].get<double>(), std::sin(2.0 * M_PI / 180.0), 0.0035);
  EXPECT_LT(p["icp_rms_m"].get<double>(), 0.01);
  EXPECT_GT(p["overlap"].get<double>(), 0.9);
  EXPECT_NEAR(p["p95_abs_change_k"].get<double>(), 3.0, 0.1);
  EXPECT_LT(p["median_abs_change_k"].get<double>(), 0.05);
  const auto change = readMapPly(out / "change_1_2.ply");
  EXPECT_EQ(change.size(), s.b.size());

  const auto one = test::runThermomap("compare " + d1.string() + " --out " + out.string());
  EXPECT_EQ(one.code, 2) << one.output;
  const auto missing = test::runThermomap("compare " + d1.string() + " " + (root / "nope").string() + " --out " +
                                          out.string() + " --no-images");
  EXPECT_EQ(missing.code, 1) << missing.output;
  EXPECT_NE(missing.output.find((root / "nope").string()), std::string::npos) << missing.output;
  if (!std::getenv("THERMOMAP_KEEP_TEST_OUTPUT")) std::filesystem::remove_all(root.parent_path());
}

}  // namespace
}  // namespace thermomap::host
