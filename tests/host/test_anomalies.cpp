// The semantic layer on hand-made voxel maps: clusters, their statistics, the filters.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "host/anomalies.hpp"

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
  const std::vector<Anomaly> found = findAnomalies(wall(), kVoxel, AnomalyConfig{});
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "thermomap_anomalies";
  std::filesystem::create_directories(dir);
  writeAnomaliesJson(dir / "anomalies.json", found);
  writeAnomaliesCsv(dir / "anomalies.csv", found);
  const std::vector<Anomaly> back = readAnomaliesJson(dir / "anomalies.json");
  ASSERT_EQ(back.size(), found.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].kind, found[i].kind);
    EXPECT_EQ(back[i].voxels, found[i].voxels);
    EXPECT_LT((back[i].centroid - found[i].centroid).norm(), 1e-9);
  }
  std::ifstream csv(dir / "anomalies.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("id,kind,x,y,z,", 0), 0u);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
}

}  // namespace
}  // namespace thermomap::host
