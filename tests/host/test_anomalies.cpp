// The semantic layer on hand-made voxel maps: clusters, their statistics, the filters.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "host/anomalies.hpp"
#include "host/map_export.hpp"

namespace thermomap::host {
namespace {

constexpr double kVoxel = 0.05;

// A voxel at integer coordinates with `samples` thermal samples of `celsius`, `hot` of them hot.
gpu::VoxelRecord voxel(glm::ivec3 c, double celsius, std::uint32_t samples, std::uint32_t hot) {
  gpu::VoxelRecord v;
  v.key = gpu::packVoxelKey(c);
  v.geo = glm::uvec4(1, 512, 512, 512);  // one point at the voxel centre
  const std::int64_t centi = std::llround(celsius * 100);
  const std::uint64_t sum = std::uint64_t(centi * std::int64_t(samples));
  const std::uint64_t sq = std::uint64_t(centi * centi) * samples;
  v.temp = glm::uvec4(samples, std::uint32_t(sum), std::uint32_t(sq), std::uint32_t(sq >> 32));
  const std::uint32_t key = std::uint32_t(centi) ^ 0x80000000u;
  v.extra = glm::uvec4(~key, key, hot, samples);
  v.time = glm::uvec2(1000, ~2000u);
  return v;
}

// A wall (the plane y = 0) at 20 C with a 4x4 hot patch, a single hot voxel, and a cold patch.
std::vector<gpu::VoxelRecord> wall() {
  std::vector<gpu::VoxelRecord> v;
  for (int z = 0; z < 60; ++z)
    for (int x = 0; x < 60; ++x) {
      const bool hotPatch = x >= 10 && x < 14 && z >= 10 && z < 14;
      const bool lonely = x == 40 && z == 40;
      const bool coldPatch = x >= 30 && x < 36 && z >= 20 && z < 26;
      const double t = hotPatch ? 45.0 : lonely ? 60.0 : coldPatch ? 15.0 : 20.0;
      v.push_back(voxel({x, 0, z}, t, 10, hotPatch || lonely ? 9 : 0));
    }
  return v;
}

TEST(Anomalies, HotAndColdClustersWithTheirStatistics) {
  AnomalyConfig c;
  const std::vector<Anomaly> found = findAnomalies(wall(), kVoxel, c);
  ASSERT_EQ(found.size(), 2u);  // the lonely hot voxel is below min_voxels
  const Anomaly& hot = found[0];
  EXPECT_EQ(hot.kind, "hot");
  EXPECT_EQ(hot.id, 1);
  EXPECT_EQ(hot.voxels, 16);
  EXPECT_NEAR(hot.areaM2, 16 * kVoxel * kVoxel, 1e-12);
  EXPECT_NEAR(hot.centroid.x(), 12 * kVoxel, 1e-4);  // centres of voxels 10..13 average to 12.0 * 0.05
  EXPECT_NEAR(hot.centroid.z(), 12 * kVoxel, 1e-4);
  EXPECT_NEAR(hot.meanC, 45.0, 1e-9);
  EXPECT_NEAR(hot.maxC, 45.0, 1e-9);
  EXPECT_EQ(hot.views, 10);
  EXPECT_NEAR(hot.firstSeenS, 1.0, 1e-9);
  EXPECT_NEAR(hot.lastSeenS, 2.0, 1e-9);
  const Anomaly& cold = found[1];
  EXPECT_EQ(cold.kind, "cold");
  EXPECT_EQ(cold.voxels, 36);
  EXPECT_NEAR(cold.meanC, 15.0, 1e-9);
  EXPECT_NEAR(cold.surroundingC, 20.0, 1e-6);  // the median: the patch does not pull it down
}

TEST(Anomalies, EveryVoxelKnowsItsAnomaly) {
  const std::vector<MapPoint> points = compactMap(wall(), kVoxel);
  std::vector<int> anomalyOf;
  const std::vector<Anomaly> found = findAnomalies(points, localSurfaces(points, kVoxel), kVoxel, AnomalyConfig{}, &anomalyOf);
  ASSERT_EQ(found.size(), 2u);
  ASSERT_EQ(anomalyOf.size(), points.size());
  std::vector<int> members(3, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ++members[std::size_t(anomalyOf[i])];
    if (anomalyOf[i] == 1) {
      EXPECT_NEAR(points[i].temperature, 45.0f, 1e-4f);  // the hot patch
    } else if (anomalyOf[i] == 2) {
      EXPECT_NEAR(points[i].temperature, 15.0f, 1e-4f);  // the cold patch
    }
  }
  EXPECT_EQ(members[1], found[0].voxels);
  EXPECT_EQ(members[2], found[1].voxels);
  EXPECT_EQ(members[0], int(points.size()) - 16 - 36);
}

TEST(Anomalies, ThresholdsDecide) {
  AnomalyConfig c;
  c.minVoxels = 1;
  EXPECT_EQ(findAnomalies(wall(), kVoxel, c).size(), 3u);  // now the lonely voxel counts
  c.minObservations = 11;                                  // more than any voxel has
  EXPECT_TRUE(findAnomalies(wall(), kVoxel, c).empty());
  // A uniformly warm surface that the frame-relative threshold labels hot everywhere (a sunlit
  // floor) is no anomaly: it is not warmer than its surroundings.
  std::vector<gpu::VoxelRecord> floor;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) floor.push_back(voxel({x, y, 0}, 38.0, 10, 9));
  EXPECT_TRUE(findAnomalies(floor, kVoxel, AnomalyConfig{}).empty());
  c = AnomalyConfig{};
  c.hotDeltaK = 30.0;  // the patch is 25 K above its surroundings (the strong rule needs as much)
  EXPECT_EQ(findAnomalies(wall(), kVoxel, c).size(), 1u);
  c = AnomalyConfig{};
  c.coldDeltaK = 6.0;  // the cold patch is only 5 K below
  const auto found = findAnomalies(wall(), kVoxel, c);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].kind, "hot");
}

TEST(Anomalies, SunAndShadeAreNoAnomalies) {
  // A wall half in sun (35 C, labelled hot by the frame-relative threshold) and half in shade
  // (20 C), standing on a sunlit floor at 38 C. Against the mean of everything near, the shade
  // by the edge would be cold, the sun by the edge hot, and the wall's foot cold next to the floor.
  std::vector<gpu::VoxelRecord> v;
  for (int z = 0; z < 60; ++z)
    for (int x = 0; x < 80; ++x) {
      const bool sun = x >= 45;  // not on a cell boundary
      v.push_back(voxel({x, 0, z}, sun ? 35.0 : 20.0, 10, sun ? 9 : 0));
    }
  for (int y = -40; y < 0; ++y)
    for (int x = 0; x < 80; ++x) v.push_back(voxel({x, y, -1}, 38.0, 10, 9));
  EXPECT_TRUE(findAnomalies(v, kVoxel, AnomalyConfig{}).empty());
  // A damp patch 3 K below the shaded wall right at the edge is still found.
  for (gpu::VoxelRecord& r : v) {
    const glm::ivec3 c = gpu::unpackVoxelKey(r.key);
    if (c.y == 0 && c.x >= 30 && c.x < 38 && c.z >= 2 && c.z < 10) r = voxel(c, 17.0, 10, 0);
  }
  const std::vector<Anomaly> found = findAnomalies(v, kVoxel, AnomalyConfig{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].kind, "cold");
  EXPECT_EQ(found[0].voxels, 64);
  EXPECT_NEAR(found[0].surroundingC, 20.0, 1e-6);
}

// Grey RGB of this value (one sample of weight 1).
gpu::VoxelRecord grey(gpu::VoxelRecord v, std::uint32_t value) {
  v.colour = glm::uvec4(value, value, value, 1);
  return v;
}

TEST(Anomalies, AColdPatchMustStandOutOfItsRingAndNotBeBrighterThanIt) {
  // The wall's cold patch, darker than the wall (as wet plaster is): found.
  const auto painted = [](std::uint32_t patch) {
    std::vector<gpu::VoxelRecord> v = wall();
    for (gpu::VoxelRecord& r : v) {
      const glm::ivec3 c = gpu::unpackVoxelKey(r.key);
      const bool inPatch = c.x >= 30 && c.x < 36 && c.z >= 20 && c.z < 26;
      r = grey(r, inPatch ? patch : 100);
    }
    return v;
  };
  const auto cold = [](const std::vector<Anomaly>& found) {
    return std::count_if(found.begin(), found.end(), [](const Anomaly& a) { return a.kind == "cold"; });
  };
  AnomalyConfig c;
  EXPECT_EQ(cold(findAnomalies(painted(80), kVoxel, c)), 1);
  EXPECT_EQ(cold(findAnomalies(painted(100), kVoxel, c)), 1);  // as bright as its ring: still
  // Brighter than its ring: a shadow that has moved on (or the cold sky reflected), not damp.
  EXPECT_EQ(cold(findAnomalies(painted(110), kVoxel, c)), 0);
  c.coldMaxLuminanceRatio = 1.2;
  EXPECT_EQ(cold(findAnomalies(painted(110), kVoxel, c)), 1);
  c.coldMaxLuminanceRatio = 0;  // no RGB test
  EXPECT_EQ(cold(findAnomalies(painted(200), kVoxel, c)), 1);
  // The patch is 5 K below its ring: a ring contrast of 6 K rejects it.
  c = AnomalyConfig{};
  c.coldRingDeltaK = 6.0;
  EXPECT_EQ(cold(findAnomalies(painted(80), kVoxel, c)), 0);
  c.coldRingDeltaK = 4.0;
  EXPECT_EQ(cold(findAnomalies(painted(80), kVoxel, c)), 1);
}

TEST(Anomalies, AHotPatchMustStandOutOfItsRing) {
  const auto hot = [](const std::vector<Anomaly>& found) {
    return std::count_if(found.begin(), found.end(), [](const Anomaly& a) { return a.kind == "hot"; });
  };
  AnomalyConfig c;
  EXPECT_EQ(hot(findAnomalies(wall(), kVoxel, c)), 1);
  c.hotRingDeltaK = 30.0;  // the patch is 25 K above its ring
  EXPECT_EQ(hot(findAnomalies(wall(), kVoxel, c)), 0);
  c.hotRingDeltaK = 20.0;
  EXPECT_EQ(hot(findAnomalies(wall(), kVoxel, c)), 1);
  // In RGB: a sunlit patch at the edge of the thermal view, its thermally observed ring (right of
  // it) in shade and the larger, sunlit rest of it never seen by the thermal camera, is solar
  // loading, not an anomaly. The same patch with the unseen part in shade as well (a sunlit pipe
  // on a shaded wall) is hot.
  const auto lit = [](std::uint32_t patch, std::uint32_t unseen, int unseenBelowX = 14) {
    std::vector<gpu::VoxelRecord> v = wall();
    for (gpu::VoxelRecord& r : v) {
      const glm::ivec3 k = gpu::unpackVoxelKey(r.key);
      const bool inPatch = k.x >= 10 && k.x < 14 && k.z >= 10 && k.z < 14;
      const bool unseenPart = !inPatch && k.x < unseenBelowX && k.z < 30;
      if (unseenPart) {  // seen in RGB only: no thermal samples
        r = voxel(k, 0.0, 0, 0);
        r.extra.w = 1;
      }
      r = grey(r, inPatch ? patch : unseenPart ? unseen : 100);
    }
    return v;
  };
  c = AnomalyConfig{};
  EXPECT_EQ(hot(findAnomalies(lit(100, 100), kVoxel, c)), 1);
  EXPECT_EQ(hot(findAnomalies(lit(200, 100), kVoxel, c)), 1);  // the sunlit pipe
  EXPECT_EQ(hot(findAnomalies(lit(150, 150), kVoxel, c)), 1);  // below hot_max_luminance_ratio 1.6
  EXPECT_EQ(hot(findAnomalies(lit(200, 200), kVoxel, c)), 0);  // solar loading
  // Only a small part of the ring unseen (a sunlit box's own faces outside the thermal view): hot.
  EXPECT_EQ(hot(findAnomalies(lit(200, 200, 6), kVoxel, c)), 1);
  EXPECT_EQ(hot(findAnomalies(lit(40, 40), kVoxel, c)), 1);    // darker: a shaded hot box is still hot
  c.hotMaxLuminanceRatio = 2.5;
  EXPECT_EQ(hot(findAnomalies(lit(200, 200), kVoxel, c)), 1);
  c.hotMaxLuminanceRatio = 0;  // no RGB test
  EXPECT_EQ(hot(findAnomalies(lit(250, 250), kVoxel, c)), 1);
}

// The hot faces of one object that gaps split into fragments below min_voxels (a box's side faces
// seen obliquely) are not the patch's surroundings: with them, over a third of its ring would be
// as hot as the patch.
TEST(Anomalies, HotFragmentsAreNotTheRing) {
  std::vector<gpu::VoxelRecord> v = wall();
  std::size_t fragments = 0;
  for (gpu::VoxelRecord& r : v) {
    const glm::ivec3 k = gpu::unpackVoxelKey(r.key);
    const double d = std::hypot(k.x - 11.5, k.z - 11.5);
    if (d > 4.0 && d <= 13.0 && k.x % 4 != 3 && k.z % 2 == 0) {  // rows of three, a voxel apart
      r = voxel(k, 45.0, 10, 9);
      ++fragments;
    }
  }
  ASSERT_GT(fragments, 80u);
  std::vector<Anomaly> found = findAnomalies(v, kVoxel, AnomalyConfig{});
  const auto hot = std::find_if(found.begin(), found.end(), [](const Anomaly& a) { return a.kind == "hot"; });
  ASSERT_NE(hot, found.end());
  EXPECT_EQ(hot->voxels, 16);  // the patch alone: the fragments are below min_voxels
  EXPECT_EQ(std::count_if(found.begin(), found.end(), [](const Anomaly& a) { return a.kind == "hot"; }), 1);
}

// A hot box at the foot of a shaded wall: the sunlit ground in front of it lies inside the ring's
// slab but across the wall's plane, and is not the box's surroundings.
TEST(Anomalies, TheRingIsTheClustersOwnPlane) {
  std::vector<gpu::VoxelRecord> v;
  for (int z = 0; z < 10; ++z)  // a low wall, 0.5 m
    for (int x = 0; x < 60; ++x) {
      const bool patch = x >= 10 && x < 14 && z >= 2 && z < 6;
      v.push_back(voxel({x, 0, z}, patch ? 45.0 : 20.0, 10, patch ? 9 : 0));
    }
  for (int z = -2; z <= -1; ++z)  // rough ground, two voxels deep
    for (int y = 1; y <= 20; ++y)
      for (int x = 0; x < 60; ++x) v.push_back(voxel({x, y, z}, 50.0, 10, 0));
  const std::vector<Anomaly> found = findAnomalies(v, kVoxel, AnomalyConfig{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].kind, "hot");
  EXPECT_EQ(found[0].voxels, 16);
}

TEST(Anomalies, FragmentsOfOneRegionAreOneAnomaly) {
  // The wall's cold patch split by two columns that missed the threshold (19 C, above the 18 C
  // limit), two cold voxels beside it (below min_voxels on their own: noise, not joined), and a
  // second patch 0.5 m away.
  std::vector<gpu::VoxelRecord> v;
  for (int z = 0; z < 60; ++z)
    for (int x = 0; x < 60; ++x) {
      const bool patch = x >= 20 && x < 32 && z >= 20 && z < 26;
      const bool seam = x == 25 || x == 26;
      const bool speck = x == 20 && (z == 28 || z == 29);
      const bool far = x >= 42 && x < 46 && z >= 20 && z < 26;
      v.push_back(voxel({x, 0, z}, patch ? (seam ? 19.0 : 15.0) : far || speck ? 15.0 : 20.0, 10, 0));
    }
  AnomalyConfig c;
  std::vector<Anomaly> found = findAnomalies(v, kVoxel, c);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].voxels, 60);  // the two halves of the split patch, without the speck
  EXPECT_EQ(found[1].voxels, 24);  // the far patch stays apart
  c.mergeGap = 0;
  EXPECT_EQ(findAnomalies(v, kVoxel, c).size(), 3u);
}

TEST(Anomalies, StrongContrastIsHotWithoutTheFrameThreshold) {
  // A pipe on a shaded wall that no frame labelled hot (sunlit paving set the threshold).
  const auto wallWithPatch = [](double celsius) {
    std::vector<gpu::VoxelRecord> v;
    for (int z = 0; z < 60; ++z)
      for (int x = 0; x < 60; ++x) {
        const bool patch = x >= 20 && x < 24 && z >= 10 && z < 40;
        v.push_back(voxel({x, 0, z}, patch ? celsius : 20.0, 10, 0));
      }
    return v;
  };
  const std::vector<Anomaly> strong = findAnomalies(wallWithPatch(30.0), kVoxel, AnomalyConfig{});
  ASSERT_EQ(strong.size(), 1u);
  EXPECT_EQ(strong[0].kind, "hot");
  EXPECT_EQ(strong[0].voxels, 120);
  EXPECT_TRUE(findAnomalies(wallWithPatch(25.0), kVoxel, AnomalyConfig{}).empty());  // 5 K: the frames must agree
}

TEST(Anomalies, JsonAndCsvRoundTrip) {
  std::vector<Anomaly> found = findAnomalies(wall(), kVoxel, AnomalyConfig{});
  ASSERT_FALSE(found.empty());
  // The wall's normal (the plane y = 0), turned towards a viewpoint in front of it.
  EXPECT_NEAR(std::abs(found[0].normal.y()), 1.0, 1e-3);
  orientNormals(found, {Eigen::Vector3d(0, -5, 0)});
  EXPECT_NEAR(found[0].normal.y(), -1.0, 1e-3);
  found[0].bestView = AnomalyView{42, 4.2, Eigen::Vector3d(1, -5, 2), Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5), 5.5, 3.0, 61.5};
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "thermomap_anomalies";
  std::filesystem::create_directories(dir);
  writeAnomaliesJson(dir / "anomalies.json", found);
  writeAnomaliesCsv(dir / "anomalies.csv", found);
  const std::vector<Anomaly> back = readAnomaliesJson(dir / "anomalies.json");
  ASSERT_EQ(back.size(), found.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].kind, found[i].kind);
    EXPECT_EQ(back[i].voxels, found[i].voxels);
    EXPECT_EQ(back[i].shape, found[i].shape);
    EXPECT_LT((back[i].centroid - found[i].centroid).norm(), 1e-9);
    EXPECT_LT((back[i].normal - found[i].normal).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(back[i].maxC, found[i].maxC);
    EXPECT_EQ(back[i].views, found[i].views);
    EXPECT_EQ(back[i].bestView.has_value(), i == 0);
  }
  const AnomalyView& v = *back[0].bestView;
  EXPECT_EQ(v.frame, 42u);
  EXPECT_DOUBLE_EQ(v.timeS, 4.2);
  EXPECT_LT((v.eye - Eigen::Vector3d(1, -5, 2)).norm(), 1e-12);
  EXPECT_NEAR(v.orientation.angularDistance(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5)), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(v.spotC, 61.5);
  std::ifstream csv(dir / "anomalies.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("id,kind,x,y,z,", 0), 0u);
  EXPECT_EQ(header.substr(header.size() - 6), ",shape");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
}


// A grey wall (the plane y = 0, 20 C, luminance 150) with a profile across x = 30 painted on it
// over z in [z0, z1): `cold` (K below the wall) and `grey` per column offset |x - 30| = 0, 1, ...
// (a crack: the gap is dark, the band either side of it cools a little).
std::vector<gpu::VoxelRecord> wallWithLine(const std::vector<double>& cold, const std::vector<std::uint32_t>& greyLevel,
                                           int z0 = 10, int z1 = 40) {
  std::vector<gpu::VoxelRecord> v;
  for (int z = 0; z < 60; ++z)
    for (int x = 0; x < 60; ++x) {
      const std::size_t off = std::size_t(std::abs(x - 30));
      const bool on = z >= z0 && z < z1;
      const double t = 20.0 - (on && off < cold.size() ? cold[off] : 0.0);
      v.push_back(grey(voxel({x, 0, z}, t, 10, 0), on && off < greyLevel.size() ? greyLevel[off] : 150));
    }
  return v;
}

TEST(Anomalies, ACrackIsAColdLine) {
  const std::vector<Anomaly> found = findAnomalies(wallWithLine({0.4, 0.2}, {120}), kVoxel, AnomalyConfig{});
  ASSERT_EQ(found.size(), 1u);  // far too faint for the cold-region rule (2 K)
  EXPECT_EQ(found[0].kind, "cold");
  EXPECT_EQ(found[0].shape, "line");
  // The dark column only (its neighbours are no darker than the wall), without the last two
  // voxels at either end, where the wall along the line is warm on one side.
  EXPECT_EQ(found[0].voxels, 26);
  EXPECT_NEAR(found[0].boxMin.z(), 12.5 * kVoxel, 1e-4);  // voxel centres
  EXPECT_NEAR(found[0].boxMax.z(), 37.5 * kVoxel, 1e-4);
  EXPECT_NEAR(found[0].meanC, 19.6, 1e-6);
  EXPECT_NEAR(found[0].surroundingC, 20.0, 1e-6);
  AnomalyConfig off;
  off.lineMinLengthM = 0;
  EXPECT_TRUE(findAnomalies(wallWithLine({0.4, 0.2}, {120}), kVoxel, off).empty());
}

TEST(Anomalies, ASlantedCrackIsAColdLine) {
  // x = 10 + z / 2 for z in [10, 50): 63 deg from the horizontal, between the profile's directions.
  std::vector<gpu::VoxelRecord> v;
  int onLine = 0;
  for (int z = 0; z < 60; ++z)
    for (int x = 0; x < 60; ++x) {
      const double off = std::abs(x - (10 + 0.5 * z)) / std::sqrt(1.25);  // voxels from the line
      const bool on = z >= 10 && z < 50 && off < 0.45, band = z >= 10 && z < 50 && off < 1.5;
      onLine += on;
      v.push_back(grey(voxel({x, 0, z}, on ? 19.6 : band ? 19.8 : 20.0, 10, 0), on ? 120 : 150));
    }
  const std::vector<Anomaly> found = findAnomalies(v, kVoxel, AnomalyConfig{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].shape, "line");
  EXPECT_GE(found[0].voxels, onLine * 3 / 4);
  EXPECT_LE(found[0].voxels, onLine);
}

TEST(Anomalies, WhatIsNotACrack) {
  const AnomalyConfig c;
  // Cold but not darker (a cool seam of the structure, a thermal bridge: not a crack)...
  EXPECT_TRUE(findAnomalies(wallWithLine({0.4, 0.2}, {}), kVoxel, c).empty());
  // ...dark but not colder (a painted line, a joint)...
  EXPECT_TRUE(findAnomalies(wallWithLine({}, {120}), kVoxel, c).empty());
  // ...too short (0.2 m)...
  EXPECT_TRUE(findAnomalies(wallWithLine({0.4, 0.2}, {120}, 20, 24), kVoxel, c).empty());
  // ...a band as wide as the profile's sides (a shadow 0.3 m wide), dark and 0.4 K cooler...
  EXPECT_TRUE(findAnomalies(wallWithLine(std::vector<double>(4, 0.4), std::vector<std::uint32_t>(4, 120)), kVoxel, c).empty());
  // ...or a step: the wall 0.4 K cooler and darker from x = 30 on (a shade line).
  std::vector<gpu::VoxelRecord> step;
  for (int z = 0; z < 60; ++z)
    for (int x = 0; x < 60; ++x) step.push_back(grey(voxel({x, 0, z}, x >= 30 ? 19.6 : 20.0, 10, 0), x >= 30 ? 120 : 150));
  EXPECT_TRUE(findAnomalies(step, kVoxel, c).empty());
  // The thresholds decide: the crack is 0.4 K below the wall, 0.2 K below its sides' band.
  AnomalyConfig deep;
  deep.lineDeltaK = 0.5;
  EXPECT_TRUE(findAnomalies(wallWithLine({0.4, 0.2}, {120}), kVoxel, deep).empty());
  AnomalyConfig bright;
  bright.lineMaxLuminanceRatio = 0.75;  // the crack is 0.8 of the wall's luminance
  EXPECT_TRUE(findAnomalies(wallWithLine({0.4, 0.2}, {120}), kVoxel, bright).empty());
}

TEST(Anomalies, ALineThroughAColdRegionIsPartOfIt) {
  std::vector<gpu::VoxelRecord> v = wallWithLine({0.4, 0.2}, {120});
  for (gpu::VoxelRecord& r : v) {
    const glm::ivec3 c = gpu::unpackVoxelKey(r.key);
    if (c.x >= 31 && c.x < 37 && c.z >= 38 && c.z < 44) r = grey(voxel(c, 15.0, 10, 0), 100);  // damp at the line's end
  }
  const std::vector<Anomaly> found = findAnomalies(v, kVoxel, AnomalyConfig{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].shape, "region");
  EXPECT_EQ(found[0].voxels, 36);
}

}  // namespace
}  // namespace thermomap::host
