// The generated scenes: the process plant (its parts, its anomalies on reachable surfaces and
// in the walk's view, its handheld loop up the stair) and the random yards (the same per seed,
// different across seeds, anomalies on surfaces, walks clear of geometry), and the emissivity
// zones the simulator writes beside its truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "core/error.hpp"
#include "drivers/sim/route_trajectory.hpp"
#include "drivers/sim/scene_zones.hpp"
#include "drivers/sim/simulator.hpp"
#include "sim/walk_visibility.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;
using Eigen::Vector3d;

namespace {

constexpr int kGroundPrimitives = 2;  // both scenes start with the yard's slab and the road beyond

// Where an anomaly's surface is, and which way it faces: for a hot pipe, its top (the truth's
// side) or, as the walk sees it, its horizontal side facing south.
struct Site {
  Vector3d point, normal;
};
Site siteOf(const Anomaly& a, bool asSeen = false) {
  if (a.kind == AnomalyKind::HotPipe && asSeen) {
    Vector3d n = Vector3d::UnitZ().cross(a.b - a.a).normalized();
    if (n.y() > 0) n = -n;
    return {a.centre + a.radius * n, n};
  }
  if (a.kind == AnomalyKind::HotPipe) return {a.centre + a.radius * a.normal, a.normal};
  if (a.box >= 0) {
    const Vector3d n = a.normal.squaredNorm() > 0 ? a.normal : Vector3d(0, -1, 0);
    const Vector3d local = a.axes.transpose() * n;
    return {a.centre + 0.5 * a.extent.dot(local.cwiseAbs()) * n, n};
  }
  return {a.centre, a.normal};
}

int nearestPrimitive(const Scene& scene, const Vector3d& p, double& distance) {
  int best = -1;
  distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < scene.primitives().size(); ++i) {
    const double d = distanceTo(scene.primitives()[i], p);
    if (d < distance) distance = d, best = static_cast<int>(i);
  }
  return best;
}

// The anomaly lies on a primitive's surface, and a ray from 0.5 m outside meets that primitive there.
void expectOnReachableSurface(const Scene& scene, const Anomaly& a, const std::string& what) {
  const Site s = siteOf(a);
  double distance = 0;
  const int host = a.box >= 0 ? a.box : nearestPrimitive(scene, s.point, distance);
  if (a.box < 0) {
    EXPECT_LT(distance, 1e-6) << what << " anomaly " << a.id << " (" << a.label << ") is off every surface";
  }
  const Hit hit = scene.intersect(s.point + 0.5 * s.normal, -s.normal, 1.0);
  ASSERT_TRUE(hit.valid()) << what << " anomaly " << a.id;
  EXPECT_EQ(hit.primitive, host) << what << " anomaly " << a.id << " (" << a.label << ")";
  EXPECT_NEAR(hit.t, 0.5, 1e-6) << what << " anomaly " << a.id << " (" << a.label << ")";
}

// The least distance from the walking ellipse (one lap, with its sway and bob) to any primitive
// but the ground, at the rig's height and at knee and foot height below it.
double walkClearance(const SceneSetup& s) {
  const WalkTrajectory walk(s.walk);
  const double rate = s.walk.speed / std::sqrt(0.5 * (s.walk.semiX * s.walk.semiX + s.walk.semiY * s.walk.semiY));
  double least = std::numeric_limits<double>::infinity();
  for (double t = 0; t < 2 * M_PI / rate; t += 0.1) {
    const Vector3d p = walk.at(t).T_S_I.translation();
    for (double below : {0.0, 0.7, 1.2})
      for (std::size_t i = kGroundPrimitives; i < s.scene.primitives().size(); ++i)
        least = std::min(least, distanceTo(s.scene.primitives()[i], p - Vector3d(0, 0, below)));
  }
  return least;
}

std::map<std::string, int> primitiveKinds(const Scene& scene) {
  static const char* names[] = {"box", "cylinder", "plane", "prism", "mesh"};
  std::map<std::string, int> out;
  for (const Primitive& p : scene.primitives()) ++out[names[p.index()]];
  return out;
}

std::map<std::string, int> anomalyKinds(const SceneSetup& s) {
  std::map<std::string, int> out;
  for (const Anomaly& a : s.anomalies) ++out[anomalyKindName(a.kind)];
  return out;
}

const SceneSetup& plant() {
  static const SceneSetup s = buildScene("plant");
  return s;
}

}  // namespace

TEST(PlantScene, HasItsPartsAndTheAnomaliesInspectorsReport) {
  const SceneSetup& s = plant();
  EXPECT_EQ(s.name, "plant");
  EXPECT_NE(std::find(sceneNames().begin(), sceneNames().end(), "plant"), sceneNames().end());
  const std::map<std::string, int> kinds = primitiveKinds(s.scene);
  EXPECT_EQ(kinds.at("box"), 99);
  EXPECT_EQ(kinds.at("cylinder"), 38);
  EXPECT_EQ(kinds.at("prism"), 1);
  EXPECT_EQ(anomalyKinds(s), (std::map<std::string, int>{{"cold_damp", 1}, {"crack", 2}, {"hot_pipe", 1}, {"hot_spot", 3}}));
  // Bare low-emissivity metal that mirrors the sky, insulated lines, a heated (uniformly warm) building.
  int lowEmissivity = 0, insulated = 0, warm = 0;
  for (const Primitive& p : s.scene.primitives()) {
    const Material& m = s.scene.materials()[static_cast<std::size_t>(baseOf(p).material)];
    if (m.emissivity <= 0.3) ++lowEmissivity;
    if (const Cylinder* c = std::get_if<Cylinder>(&p); c && c->fluidTemperature && c->coupling < 0.05) ++insulated;
    if (std::holds_alternative<Box>(p) && baseOf(p).hotDelta > 0 && baseOf(p).hotDelta < 8) ++warm;
  }
  EXPECT_EQ(lowEmissivity, 3);  // a galvanised and a stainless line, the galvanised cable tray
  EXPECT_EQ(insulated, 3);
  EXPECT_EQ(warm, 4);  // the control building's walls, door and two windows
  // Pipes of 0.1 to 0.6 m diameter on three levels of the rack.
  std::set<double> levels;
  double thinnest = 1, thickest = 0;
  for (const Primitive& p : s.scene.primitives())
    if (const Cylinder* c = std::get_if<Cylinder>(&p); c && std::abs(c->b.x() - c->a.x()) > 13) {
      levels.insert(std::round(c->a.z() - c->radius));
      thinnest = std::min(thinnest, 2 * c->radius);
      thickest = std::max(thickest, 2 * c->radius);
    }
  EXPECT_EQ(levels.size(), 3u);
  EXPECT_DOUBLE_EQ(thinnest, 0.1);
  EXPECT_DOUBLE_EQ(thickest, 0.6);
}

TEST(PlantScene, AnomaliesLieOnReachableSurfacesInTheWalksView) {
  const SceneSetup& s = plant();
  for (const Anomaly& a : s.anomalies) {
    expectOnReachableSurface(s.scene, a, "plant");
    const Site site = siteOf(a, true);
    // In view for at least 2 s (samples 0.25 s apart) within 15 m during a 60 s run's walking.
    EXPECT_GE(walkSightings(s.scene, s.walk, site.point, site.normal, 55, 0.25), 8) << a.id << " " << a.label;
  }
}

TEST(PlantScene, WalkStaysClearOfTheEquipment) { EXPECT_GT(walkClearance(plant()), 1.2); }

TEST(PlantScene, HandheldLoopClimbsToThePlatformAndReturnsInThreeMinutes) {
  const SceneSetup& s = plant();
  const RouteTrajectory route(s.walk.route);
  EXPECT_DOUBLE_EQ(route.period(), 180.0);
  EXPECT_GE(s.walk.route.back().hold, 3.5);  // at rest where it started before the loop repeats
  const Eigen::Isometry3d start = route.at(0).T_S_I, end = route.at(180 - 1e-9).T_S_I;
  EXPECT_LT((start.translation() - end.translation()).norm(), 1e-6);
  double highest = 0, clearance = std::numeric_limits<double>::infinity(), fastestYaw = 0;
  for (double t = 0; t < 180; t += 0.05) {
    const TrajectoryState x = route.at(t);
    const Vector3d p = x.T_S_I.translation();
    highest = std::max(highest, p.z());
    clearance = std::min(clearance, s.scene.distanceToSurface(p));
    EXPECT_FALSE(s.scene.insideSolid(p)) << "t " << t;
    fastestYaw = std::max(fastestYaw, std::abs(x.omega.z()) * 180 / M_PI);
  }
  EXPECT_NEAR(highest, 3.0 + 1.4, 0.1);  // on the platform
  EXPECT_GT(clearance, 0.9);
  EXPECT_GT(fastestYaw, 120.0);  // the bursts of a handheld rig
  EXPECT_LT(fastestYaw, 200.0);
}

TEST(RandomScene, SameSeedSameSceneOtherSeedsOtherScenes) {
  const SceneSetup a = buildScene("random:7"), b = buildScene("random:7"), c = buildScene("random:8");
  EXPECT_EQ(a.name, "random:7");
  ASSERT_EQ(a.scene.primitives().size(), b.scene.primitives().size());
  for (std::size_t i = 0; i < a.scene.primitives().size(); ++i) {
    Vector3d loA, hiA, loB, hiB;
    boundsOf(a.scene.primitives()[i], loA, hiA);
    boundsOf(b.scene.primitives()[i], loB, hiB);
    EXPECT_EQ(loA, loB);
    EXPECT_EQ(hiA, hiB);
  }
  ASSERT_EQ(a.anomalies.size(), b.anomalies.size());
  for (std::size_t i = 0; i < a.anomalies.size(); ++i) {
    EXPECT_EQ(a.anomalies[i].centre, b.anomalies[i].centre);
    EXPECT_EQ(a.anomalies[i].delta, b.anomalies[i].delta);
  }
  EXPECT_EQ(a.walk.semiX, b.walk.semiX);
  std::set<std::size_t> counts;
  std::set<double> firstX;
  for (int seed = 1; seed <= 6; ++seed) {
    const SceneSetup s = buildScene("random:" + std::to_string(seed));
    counts.insert(s.scene.primitives().size());
    Vector3d lo, hi;
    boundsOf(s.scene.primitives()[kGroundPrimitives], lo, hi);
    firstX.insert(lo.x());
  }
  EXPECT_GE(counts.size(), 4u);
  EXPECT_EQ(firstX.size(), 6u);
  EXPECT_NE(a.walk.semiX, c.walk.semiX);
}

TEST(RandomScene, AnomaliesOnSurfacesInViewWithinRangesAndTheWalkClear) {
  std::map<std::string, int> kinds;
  for (int seed = 1; seed <= 8; ++seed) {
    const std::string name = "random:" + std::to_string(seed);
    const SceneSetup s = buildScene(name);
    EXPECT_GE(s.anomalies.size(), 4u) << name;
    for (const Anomaly& a : s.anomalies) {
      ++kinds[anomalyKindName(a.kind)];
      expectOnReachableSurface(s.scene, a, name);
      const Site site = siteOf(a, true);
      EXPECT_GE(walkSightings(s.scene, s.walk, site.point, site.normal, 25, 0.25), 8) << name << " anomaly " << a.id;
      // The documented ranges (docs/configuration.md, generated scenes).
      switch (a.kind) {
        case AnomalyKind::HotSpot:
          EXPECT_TRUE(a.delta >= 8 && a.delta <= 35) << name << " " << a.delta;
          break;
        case AnomalyKind::HotPipe:
          EXPECT_TRUE(a.delta >= 15 && a.delta <= 40) << name << " " << a.delta;
          break;
        case AnomalyKind::ColdDamp:
          EXPECT_TRUE(a.delta >= -5 && a.delta <= -2.5) << name << " " << a.delta;
          break;
        case AnomalyKind::Crack:
          EXPECT_TRUE(a.delta >= -1.2 && a.delta <= -0.6) << name << " " << a.delta;
          break;
      }
    }
    EXPECT_GT(walkClearance(s), 1.2) << name;
  }
  for (const char* kind : {"hot_spot", "cold_damp", "crack", "hot_pipe"}) EXPECT_GE(kinds[kind], 2) << kind;
}

TEST(RandomScene, BadSeedIsAnInputErrorNamingTheOption) {
  for (const char* bad : {"random:", "random:abc", "random:-1", "random:12x", "random:99999999999999999999"}) {
    try {
      buildScene(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--scene"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(buildScene("random:18446744073709551615").name, "random:18446744073709551615");
}

TEST(SceneZones, EverySurfaceFindsItsMaterialsEmissivityInTheWorldFrame) {
  SimOptions o;
  o.scene = "plant";
  o.duration = 1;
  o.noiseFree = true;
  const Simulator sim(o);
  const EmissivityZones zones = sceneEmissivityZones(sim);
  const Scene& scene = sim.setup().scene;
  ASSERT_EQ(zones.zones.size(), scene.primitives().size());
  ASSERT_TRUE(zones.reflectedC.has_value());
  EXPECT_DOUBLE_EQ(*zones.reflectedC, sim.environment().reflectedTemperature);
  // What the walk sees (rays over the cameras' field from the rig every 0.5 s), moved into W:
  // the first zone holding a point has the emissivity of the material hit (but where two
  // materials touch), and the bare metals' points all find theirs.
  std::size_t points = 0, right = 0, bare = 0, bareRight = 0;
  const WalkTrajectory walk(sim.setup().walk);
  for (double t = 0; t < 55; t += 0.5) {
    const Eigen::Isometry3d T = walk.at(t).T_S_I;
    for (int i = -20; i <= 20; ++i)
      for (int j = -12; j <= 16; ++j) {
        const Vector3d dir = T.linear() * Vector3d(1, std::tan(i * 1.5 * M_PI / 180), std::tan(j * 1.5 * M_PI / 180)).normalized();
        const Hit hit = scene.intersect(T.translation(), dir, 40);
        if (!hit.valid()) continue;
        const double e = scene.materialOf(hit).emissivity;
        const EmissivityZone* z = zones.find(sim.T_W_S() * hit.point);
        ASSERT_NE(z, nullptr) << "primitive " << hit.primitive;
        ++points;
        right += z->emissivity == e;
        if (e < 0.5) ++bare, bareRight += z->emissivity == e;
      }
  }
  EXPECT_GT(static_cast<double>(right) / static_cast<double>(points), 0.99);
  EXPECT_GT(bare, 1000u);
  EXPECT_GT(static_cast<double>(bareRight) / static_cast<double>(bare), 0.97);
  // Written and read back exactly.
  const EmissivityZones back = parseEmissivityZones(emissivityZonesYaml(zones), "zones");
  ASSERT_EQ(back.zones.size(), zones.zones.size());
  for (std::size_t i = 0; i < zones.zones.size(); ++i) {
    EXPECT_EQ(back.zones[i].name, zones.zones[i].name);
    EXPECT_EQ(back.zones[i].emissivity, zones.zones[i].emissivity);
  }
}
