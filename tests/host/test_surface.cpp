// Local surfaces of a voxel map: normals and flatness from the neighbours' centroids, and the
// export's centroid refinement onto the local plane.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "core/error.hpp"
#include "host/surface.hpp"

namespace thermomap::host {
namespace {

constexpr double kVoxel = 0.05;

// Raw points -> one centroid per voxel with its point count, as the GPU map accumulates them.
std::vector<MapPoint> voxelise(const std::vector<glm::dvec3>& raw) {
  std::map<std::tuple<int, int, int>, std::pair<glm::dvec3, int>> cells;
  for (const glm::dvec3& p : raw) {
    const glm::ivec3 c(glm::floor(p / kVoxel));
    auto& s = cells[{c.x, c.y, c.z}];
    s.first += p;
    s.second += 1;
  }
  std::vector<MapPoint> out;
  for (const auto& [key, s] : cells) {
    MapPoint m;
    m.position = glm::vec3(s.first / double(s.second));
    m.points = std::uint32_t(s.second);
    out.push_back(m);
  }
  return out;
}

// A 2 m x 2 m plane through (0, 0, 1) tilted about x, two points per voxel on average, noise
// of 1 cm along the normal.
struct NoisyPlane {
  glm::dvec3 normal = glm::normalize(glm::dvec3(0.0, -0.3, 1.0));
  glm::dvec3 origin{0.013, 0.021, 1.007};  // off the voxel grid
  std::vector<MapPoint> voxels;
  double distance(const glm::vec3& p) const { return glm::dot(glm::dvec3(p) - origin, normal); }
};

NoisyPlane noisyPlane() {
  NoisyPlane s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> along(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const glm::dvec3 u(1, 0, 0), v = glm::cross(s.normal, u);
  std::vector<glm::dvec3> raw;
  for (int i = 0; i < 3200; ++i) raw.push_back(s.origin + along(rng) * u + along(rng) * v + noise(rng) * s.normal);
  s.voxels = voxelise(raw);
  return s;
}

double rms(const NoisyPlane& s, const std::vector<MapPoint>& points) {
  double sum = 0;
  for (const MapPoint& p : points) sum += s.distance(p.position) * s.distance(p.position);
  return std::sqrt(sum / double(points.size()));
}

TEST(LocalSurface, NormalsOfANoisyPlaneAndRefinementTowardsIt) {
  NoisyPlane s = noisyPlane();
  const std::vector<LocalSurface> surfaces = localSurfaces(s.voxels, kVoxel, 2);
  int interior = 0, aligned = 0;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    const glm::vec3 p = s.voxels[i].position;
    if (std::abs(p.x) > 0.85f || std::abs(glm::dot(glm::dvec3(p) - s.origin, glm::cross(s.normal, {1, 0, 0}))) > 0.85) continue;
    ++interior;
    aligned += std::abs(glm::dot(glm::dvec3(surfaces[i].normal), s.normal)) > std::cos(8.0 * M_PI / 180.0);
  }
  EXPECT_GT(interior, 500);
  EXPECT_GT(aligned, interior * 95 / 100);

  const double before = rms(s, s.voxels);
  EXPECT_GT(before, 0.006);  // the centroids of one to four points carry most of the 1 cm noise
  std::vector<MapPoint> refined = s.voxels;
  const std::size_t moved = refineCentroids(refined, surfaces, kVoxel, {0.2f, 0.9f, 3, 3});
  EXPECT_GT(moved, s.voxels.size() * 8 / 10);
  EXPECT_LT(rms(s, refined), before / 2.0);
}

TEST(LocalSurface, SparseFarSurfacesUseTheWideNeighbourhood) {
  // A far wall: single returns 15 cm apart (three voxels), 1.5 cm noise along the normal. No voxel
  // has a neighbour within one voxel; within three it has eight.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.015);
  std::vector<glm::dvec3> raw;
  for (int i = 0; i < 30; ++i)
    for (int k = 0; k < 30; ++k) raw.push_back({0.0375 + 0.15 * i, 20.0 + noise(rng), 0.0375 + 0.15 * k});
  const std::vector<MapPoint> voxels = voxelise(raw);
  ASSERT_EQ(voxels.size(), raw.size());
  const auto rms = [](const std::vector<MapPoint>& p) {
    double sum = 0;
    for (const MapPoint& m : p) sum += (double(m.position.y) - 20.0) * (double(m.position.y) - 20.0);
    return std::sqrt(sum / double(p.size()));
  };
  const std::vector<LocalSurface> near = localSurfaces(voxels, kVoxel, 1);
  std::vector<MapPoint> narrow = voxels, wide = voxels;
  EXPECT_EQ(refineCentroids(narrow, near, kVoxel, {0.05f, 0.94f, 3, 1}), 0u);
  EXPECT_GT(refineCentroids(wide, near, kVoxel), voxels.size() * 8 / 10);
  EXPECT_GT(rms(voxels), 0.012);
  EXPECT_LT(rms(wide), rms(voxels) / 2.0);
}

TEST(LocalSurface, EdgesOfABoxAreNotFlattened) {
  // Two faces of a box meeting at the line x = 0, z = 0; voxels along the edge see both.
  std::vector<glm::dvec3> raw;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      raw.push_back({0.0125 + 0.025 * i, 0.0125 + 0.025 * j, 0.0});  // top face z = 0, x > 0
      raw.push_back({0.0, 0.0125 + 0.025 * j, -0.0125 - 0.025 * i});  // side face x = 0, z < 0
    }
  std::vector<MapPoint> voxels = voxelise(raw);
  const std::vector<LocalSurface> surfaces = localSurfaces(voxels, kVoxel, 1);
  std::vector<MapPoint> refined = voxels;
  refineCentroids(refined, surfaces, kVoxel);
  int edge = 0, flat = 0, kept = 0, rim = 0;
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    const glm::vec3 p = voxels[i].position;
    if (p.y < 0.1f || p.y > 0.9f) continue;
    if (p.x < 0.05f && p.z > -0.05f) {  // touches the edge
      ++edge;
      kept += glm::length(refined[i].position - p) < 1e-6f;
    } else if (p.x > 0.2f && p.x < 0.9f) {
      ++flat;
      EXPECT_LT(surfaces[i].curvature, 0.01f);
      EXPECT_FALSE(surfaces[i].nearRim);
    } else if (p.x > 0.95f) {  // the top face ends at x = 1
      ++rim;
      EXPECT_GT(surfaces[i].rim, 0.4f);
      EXPECT_TRUE(surfaces[i].nearRim);
    }
  }
  EXPECT_GT(rim, 10);
  EXPECT_GT(edge, 10);
  EXPECT_GT(flat, 100);
  EXPECT_EQ(kept, edge);  // the corner's neighbourhood is not a plane: its centroid stays
}

TEST(LocalSurface, BadInput) {
  std::vector<MapPoint> points(3);
  EXPECT_THROW(localSurfaces(points, 0.0), InputError);
  EXPECT_THROW(refineCentroids(points, std::vector<LocalSurface>(2), kVoxel), InputError);
  // Too few neighbours for a plane: no normal, nothing moved.
  const std::vector<LocalSurface> s = localSurfaces(points, kVoxel);
  EXPECT_EQ(refineCentroids(points, s, kVoxel), 0u);
  EXPECT_EQ(s[0].support, 0u);
}

}  // namespace
}  // namespace thermomap::host
