// The simulated LiDAR's returns: no sky points, dark surfaces dropping out at range as the
// detection model says, mixed pixels only on depth edges and at the documented rate, none in
// noise-free runs, and the same scan for the same seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <unistd.h>

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/lidar_pattern.hpp"
#include "drivers/sim/simulator.hpp"
#include "drivers/sim_fixture.hpp"
#include "sim/lidar_returns.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;

namespace {

// A wall 80 m ahead, its left half (y > 0) white and its right half black and wet.
Scene farWall() {
  Scene scene;
  Material white;
  white.texture = Texture::Glass;  // no texture: one albedo everywhere
  white.albedo = {0.8, 0.8, 0.8};
  Material black = white;
  black.albedo = {0.08, 0.08, 0.08};
  black.lidarReflectivity = 0.3;
  const int w = scene.addMaterial(white), b = scene.addMaterial(black);
  scene.addBox(makeBox({80, 0, -30}, {81, 30, 30}, w));
  scene.addBox(makeBox({80, -30, -30}, {81, 0, 30}, b));
  scene.finalize();
  return scene;
}

// A box 6 m ahead of a wall 12 m ahead, on the ground; the walk looks at the box.
const char* kBoxBeforeWall = R"(
name: edges
materials:
  - {name: concrete, texture: concrete, albedo: [0.5, 0.5, 0.5]}
boxes:
  - {min: [-30, -30, -0.2], max: [30, 30, 0], material: concrete, cell: 0.5}
  - {min: [-15, 12, 0], max: [15, 12.3, 6], material: concrete, cell: 0.5}
  - {min: [-1, 6, 0], max: [1, 7, 2], material: concrete, cell: 0.25}
walk: {centre: [0, 0], semi_axes: [2, 1], height: 1.4, speed: 1.0, look_at: [0, 6.5, 1], phase_deg: -90}
)";

struct EdgeSim {
  std::filesystem::path path;
  EdgeSim() : path(std::filesystem::temp_directory_path() / ("thermomap_edges_" + std::to_string(::getpid()) + ".yaml")) {
    std::ofstream(path) << kBoxBeforeWall;
  }
  ~EdgeSim() { std::filesystem::remove(path); }
  SimOptions options(bool noiseFree) const {
    SimOptions o = test::noiseFreeOptions(path.string(), LidarModel::Avia, 2.0);
    o.noiseFree = noiseFree;
    o.rig.lidar.rangeNoise = 0;  // every return not mixed then lies exactly on its surface
    o.rig.lidar.returns.mixedProbability = 0.7;  // the model on (the rig's default leaves it off)
    return o;
  }
};

// Each point of a scan beside the central ray of its beam.
struct PointRay {
  double range = 0;
  BeamRay ray;
};
std::vector<PointRay> pointRays(const Simulator& sim, const PointCloud& cloud) {
  const Nanoseconds start = cloud.stamp - sim.options().startStamp - sim.rig().lidar.timeOffset;
  std::vector<PointRay> out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Isometry3d T_S_L = sim.T_S_sensor(Sensor::Lidar, toSeconds(start + cloud.timeOffset[i]));
    PointRay p;
    p.range = double{cloud.points[i].norm()};
    p.ray.origin = T_S_L.translation();
    p.ray.dir = T_S_L.linear() * cloud.points[i].cast<double>().normalized();
    p.ray.hit = sim.setup().scene.intersect(p.ray.origin, p.ray.dir, sim.rig().lidar.maxRange);
    out.push_back(p);
  }
  return out;
}

// The nearest and farthest ranges across a beam's footprint (rings at its half-angle and inside).
std::pair<double, double> footprintRanges(const Scene& scene, const BeamRay& r, double halfAngle) {
  double lo = r.hit.t, hi = r.hit.t;
  const Eigen::Vector3d e1 = r.dir.unitOrthogonal(), e2 = r.dir.cross(e1);
  for (double f : {0.5, 0.756, 1.0})
    for (int j = 0; j < 36; ++j) {
      const double phi = j * M_PI / 18;
      const Eigen::Vector3d d = (r.dir + std::tan(f * halfAngle) * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
      const Hit h = scene.intersect(r.origin, d, 1e3);
      if (!h.valid()) continue;
      lo = std::min(lo, h.t);
      hi = std::max(hi, h.t);
    }
  return {lo, hi};
}

}  // namespace

TEST(LidarReturns, DetectionFollowsPowerAtTheReferenceRange) {
  LidarReturnSettings s;
  s.detectionRangeM = 100;
  EXPECT_NEAR(detectionProbability(s, 0.1 / (100.0 * 100.0)), 0.5, 1e-12);  // 10 % at 100 m
  EXPECT_NEAR(detectionProbability(s, 0.4 / (200.0 * 200.0)), 0.5, 1e-12);  // 4x the reflectance: twice the range
  EXPECT_NEAR(detectionProbability(s, 0.1 / (50.0 * 50.0)), 1.0 / (1.0 + 1.0 / 256.0), 1e-12);
  EXPECT_EQ(detectionProbability(s, 0.0), 0.0);
  s.detectionRangeM = 0;  // off
  EXPECT_EQ(detectionProbability(s, 1e-12), 1.0);
}

TEST(LidarReturns, ABlackWetWallAtRangeDropsOutAsTheModelSays) {
  const Scene scene = farWall();
  RigLidar lidar;  // the Avia: half the 10 % echoes detected at 190 m
  const LidarReturns returns(scene, lidar, false, 7, 3);
  std::vector<BeamRay> rays;
  for (int a = 0; a < 200; ++a)
    for (int e = 0; e < 100; ++e) {
      BeamRay r;
      r.dir = Eigen::Vector3d(1, std::tan((a - 99.5) * 0.002), std::tan((e - 49.5) * 0.004)).normalized();
      r.hit = scene.intersect(r.origin, r.dir, lidar.maxRange);
      rays.push_back(r);
    }
  double expected[2] = {0, 0}, dropped[2] = {0, 0}, beams[2] = {0, 0};
  const std::array<long, 4> alone{-1, -1, -1, -1};
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit& h = rays[i].hit;
    ASSERT_TRUE(h.valid());
    const int black = h.point.y() < 0 ? 1 : 0;
    const double power = laserReflectance(scene, h) * std::abs(h.normal.dot(rays[i].dir)) / (h.t * h.t);
    expected[black] += 1 - detectionProbability(lidar.returns, power);
    const BeamReturn r = returns(rays, i, alone);
    ASSERT_TRUE(r.kind == BeamReturn::Kind::Surface || r.kind == BeamReturn::Kind::Dropped);
    dropped[black] += r.kind == BeamReturn::Kind::Dropped;
    beams[black] += 1;
  }
  for (int k : {0, 1}) {
    expected[k] /= beams[k];
    dropped[k] /= beams[k];
  }
  // Black: reflectance 0.024 at 80 m, about as faint as 10 % at 165 m: 25 % lost; white: none.
  EXPECT_NEAR(expected[1], 0.25, 0.03);
  EXPECT_NEAR(dropped[1], expected[1], 4 * std::sqrt(expected[1] * (1 - expected[1]) / beams[1]));
  EXPECT_LT(expected[0], 1e-4);
  EXPECT_LE(dropped[0], 3.0 / beams[0]);
  // Noise-free: every echo returns.
  const LidarReturns clean(scene, lidar, true, 7, 3);
  for (std::size_t i = 0; i < rays.size(); i += 97) EXPECT_EQ(clean(rays, i, alone).kind, BeamReturn::Kind::Surface);
}

TEST(LidarReturns, AFootprintOnTheBoxEdgeMixesBoxAndWall) {
  Scene scene;
  const int m = scene.addMaterial(Material{});
  scene.addBox(makeBox({-1, 6, 0}, {1, 7, 2}, m));      // front face y = 6, edge x = 1
  scene.addBox(makeBox({-15, 12, 0}, {15, 12.3, 6}, m));  // wall y = 12
  scene.finalize();
  RigLidar lidar;
  lidar.returns.mixedProbability = 1.0;
  lidar.returns.detectionRangeM = 0;
  const LidarReturns returns(scene, lidar, false, 1, 0);
  std::vector<BeamRay> rays(3);
  const Eigen::Vector3d o(0, 0, 1);
  const double edge = std::atan2(1.0, 6.0), step = 0.7 * M_PI / 180;
  for (int j = 0; j < 3; ++j) {  // one beam just inside the edge, its neighbours on the box and on the wall
    const double az = edge - 0.0004 + (j - 1) * step;
    rays[static_cast<std::size_t>(j)].origin = o;
    rays[static_cast<std::size_t>(j)].dir = Eigen::Vector3d(std::sin(az), std::cos(az), 0);
    rays[static_cast<std::size_t>(j)].hit = scene.intersect(o, rays[static_cast<std::size_t>(j)].dir, 200);
  }
  ASSERT_NEAR(rays[1].hit.point.y(), 6.0, 1e-9);
  ASSERT_NEAR(rays[2].hit.point.y(), 12.0, 1e-9);
  const BeamReturn r = returns(rays, 1, {0, 2, -1, -1});
  ASSERT_EQ(r.kind, BeamReturn::Kind::Mixed);
  const double front = 6.0 / rays[1].dir.y(), back = 12.0 / rays[1].dir.y();
  EXPECT_GT(r.range, front + 0.01);
  EXPECT_LT(r.range, back);
  EXPECT_NEAR(r.near, front, 0.01);
  EXPECT_NEAR(r.far, back, 0.05);
  // The same beam with both neighbours on the box: no edge is suspected, its centre range returns.
  EXPECT_EQ(returns(rays, 1, {0, -1, -1, -1}).kind, BeamReturn::Kind::Surface);
  EXPECT_EQ(returns(rays, 1, {0, -1, -1, -1}).range, rays[1].hit.t);
}

TEST(LidarReturns, MixedPointsLieBetweenTheSurfacesOfAnEdgeAtTheDocumentedRate) {
  const EdgeSim edges;
  const Simulator sim(edges.options(false));
  const double halfAngle = 0.5 * sim.rig().lidar.returns.beamDivergenceDeg * M_PI / 180;
  std::size_t points = 0, mixed = 0;
  for (int k : {3, 8, 14}) {
    for (const PointRay& p : pointRays(sim, sim.lidarScan(k))) {
      ASSERT_TRUE(p.ray.hit.valid()) << "a point from the sky";
      ++points;
      if (std::abs(p.range - p.ray.hit.t) < 1e-4) continue;  // on its surface
      ++mixed;
      const auto [nearest, farthest] = footprintRanges(sim.setup().scene, p.ray, halfAngle);
      EXPECT_GT(farthest - nearest, sim.rig().lidar.returns.mixedMinSeparationM) << "a mixed point off any edge";
      EXPECT_GT(p.range, nearest - 0.02);
      EXPECT_LT(p.range, farthest + 0.02);
    }
  }
  const double share = static_cast<double>(mixed) / static_cast<double>(points);
  EXPECT_GT(share, 0.001);  // the documented band (about 0.2 % here)
  EXPECT_LT(share, 0.02);
}

TEST(LidarReturns, NoiseFreeScansHaveEveryEchoAndNoMixedPoint) {
  const EdgeSim edges;
  const Simulator sim(edges.options(true));
  const int k = 8;
  const PointCloud cloud = sim.lidarScan(k);
  for (const PointRay& p : pointRays(sim, cloud)) {
    ASSERT_TRUE(p.ray.hit.valid());
    ASSERT_LT(std::abs(p.range - p.ray.hit.t), 1e-4);
  }
  // As many points as central rays with a hit: none dropped.
  const double t0 = sim.frameTime(Sensor::Lidar, k);
  std::size_t hits = 0;
  for (const Beam& b : lidarBeams(sim.rig().lidar, t0)) {
    const double t = t0 + static_cast<double>(std::llround((b.t - t0) * 1e9)) * 1e-9;
    const Eigen::Isometry3d T_S_L = sim.T_S_sensor(Sensor::Lidar, t);
    hits += sim.setup().scene.intersect(T_S_L.translation(), T_S_L.linear() * b.dir, sim.rig().lidar.maxRange).valid();
  }
  EXPECT_EQ(cloud.size(), hits);
}

TEST(LidarReturns, NoPointComesFromTheSky) {
  SimOptions o = test::noiseFreeOptions("plaza", LidarModel::Avia, 2.0);
  o.noiseFree = false;
  const Simulator sim(o);
  const int k = 12;
  const double t0 = sim.frameTime(Sensor::Lidar, k);
  std::map<std::uint32_t, bool> skyByOffset;  // every Avia beam fires at its own nanosecond
  for (const Beam& b : lidarBeams(sim.rig().lidar, t0)) {
    const auto dt = static_cast<std::uint32_t>(std::llround((b.t - t0) * 1e9));
    const Eigen::Isometry3d T_S_L = sim.T_S_sensor(Sensor::Lidar, t0 + dt * 1e-9);
    skyByOffset[dt] = !sim.setup().scene.intersect(T_S_L.translation(), T_S_L.linear() * b.dir, sim.rig().lidar.maxRange).valid();
  }
  const auto sky = std::count_if(skyByOffset.begin(), skyByOffset.end(), [](const auto& e) { return e.second; });
  ASSERT_GT(sky, 1000) << "the scan must look at the sky for this test to mean anything";
  const PointCloud cloud = sim.lidarScan(k);
  for (std::uint32_t dt : cloud.timeOffset) {
    ASSERT_TRUE(skyByOffset.count(dt));
    EXPECT_FALSE(skyByOffset[dt]) << "a point from a sky beam at +" << dt << " ns";
  }
}

TEST(LidarReturns, TheSameSeedGivesTheSameScan) {
  const EdgeSim edges;
  SimOptions o = edges.options(false);
  o.seed = 5;
  const PointCloud a = Simulator(o).lidarScan(6), b = Simulator(o).lidarScan(6);
  o.seed = 6;
  const PointCloud c = Simulator(o).lidarScan(6);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.timeOffset, b.timeOffset);
  EXPECT_NE(a.points, c.points);  // other footprints mixed
}

TEST(LidarReturns, RigYamlReadsAndWritesTheReturnModel) {
  Rig rig = defaultRig();
  rig.lidar.returns = {120.0, 0.3, 0.25, 0.5};
  const Rig back = drivers::parseRigYaml(drivers::rigToYaml(rig), "rig.yaml");
  EXPECT_EQ(back.lidar.returns.detectionRangeM, 120.0);
  EXPECT_EQ(back.lidar.returns.beamDivergenceDeg, 0.3);
  EXPECT_EQ(back.lidar.returns.mixedProbability, 0.25);
  EXPECT_EQ(back.lidar.returns.mixedMinSeparationM, 0.5);
  EXPECT_EQ(defaultRig(LidarModel::Spinning32).lidar.returns.detectionRangeM, 50.0);
  auto error = [](const std::string& text) {
    try {
      drivers::parseRigYaml(text, "rig.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("lidar:\n  returns: {mixed_pixel_probability: 1.5}\n"),
            "rig.yaml: rig: lidar.returns.mixed_pixel_probability must be in [0, 1], got 1.500000");
  EXPECT_EQ(error("lidar:\n  returns: {beam_divergence_deg: -1}\n"),
            "rig.yaml: rig: lidar.returns.beam_divergence_deg must be in [0, 5], got -1.000000");
  EXPECT_EQ(error("lidar:\n  returns: {detection_range_m: -5}\n"),
            "rig.yaml: rig: lidar.returns.detection_range_m must be >= 0, got -5.000000");
  EXPECT_EQ(error("lidar:\n  returns: {mixed_pixel_min_separation_m: 0}\n"),
            "rig.yaml: rig: lidar.returns.mixed_pixel_min_separation_m must be positive, got 0.000000");
  EXPECT_NE(error("lidar:\n  returns: {divergence: 1}\n").find("lidar.returns.divergence"), std::string::npos);
}
