// The ray caster against closed-form intersections computed here, independently of the scene's
// own code: a cylinder of a slanted axis (with and without caps), a box turned 30 deg, a sloped
// plane, a gable prism and a triangle mesh, near and 50-200 m away, to 1e-6 m; rays just past a
// silhouette miss. Then the surface fields: a surface's vertex values come back at its vertices,
// and values linear in the grid's coordinates come back exactly anywhere inside.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <tuple>
#include <vector>

#include "drivers/sim/scene.hpp"
#include "drivers/sim/surface.hpp"

using namespace thermomap::drivers::sim;
using Eigen::Vector3d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNear = 1e-7;

struct RefHit {
  double t = kInf;
  int primitive = -1;
  Vector3d normal = Vector3d::Zero();  // unit, either sign
};

void keep(RefHit& best, double t, int primitive, const Vector3d& normal) {
  if (t > kNear && t < best.t) best = {t, primitive, normal.normalized()};
}

// Möller-Trumbore: the ray parameter where o + t d crosses triangle v0 v1 v2, if it does.
std::optional<double> mollerTrumbore(const Vector3d& o, const Vector3d& d, const Vector3d& v0, const Vector3d& v1,
                                     const Vector3d& v2) {
  const Vector3d e1 = v1 - v0, e2 = v2 - v0, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return std::nullopt;
  const Vector3d s = o - v0;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return std::nullopt;
  const Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return std::nullopt;
  return e2.dot(q) / det;
}

void triangle(RefHit& best, int primitive, const Vector3d& o, const Vector3d& d, const Vector3d& a, const Vector3d& b,
              const Vector3d& c) {
  if (const auto t = mollerTrumbore(o, d, a, b, c)) keep(best, *t, primitive, (b - a).cross(c - a));
}

void parallelogram(RefHit& best, int primitive, const Vector3d& o, const Vector3d& d, const Vector3d& origin,
                   const Vector3d& u, const Vector3d& v) {
  triangle(best, primitive, o, d, origin, origin + u, origin + v);
  triangle(best, primitive, o, d, origin + u, origin + u + v, origin + v);
}

// Slab test in the box's own frame (turned by yaw about its vertical centre line).
void box(RefHit& best, int primitive, const Box& b, const Vector3d& o, const Vector3d& d) {
  const double yaw = b.yawDeg * M_PI / 180;
  Eigen::Matrix3d R;
  R << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
  const Vector3d centre = 0.5 * (b.lo + b.hi), half = 0.5 * (b.hi - b.lo);
  const Vector3d lo = R.transpose() * (o - centre), ld = R.transpose() * d;
  double enter = -kInf, exit = kInf;
  int enterAxis = -1, exitAxis = -1;
  for (int k = 0; k < 3; ++k) {
    if (ld[k] == 0) {
      if (std::abs(lo[k]) > half[k]) return;
      continue;
    }
    double t0 = (-half[k] - lo[k]) / ld[k], t1 = (half[k] - lo[k]) / ld[k];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > enter) std::tie(enter, enterAxis) = std::make_tuple(t0, k);
    if (t1 < exit) std::tie(exit, exitAxis) = std::make_tuple(t1, k);
  }
  if (enter > exit) return;
  if (enter > kNear) keep(best, enter, primitive, R.col(enterAxis));
  else keep(best, exit, primitive, R.col(exitAxis));
}

// In a frame whose z is the axis: a circle in x y, caps at z = 0 and z = length.
void cylinder(RefHit& best, int primitive, const Cylinder& c, const Vector3d& o, const Vector3d& d) {
  const Vector3d w = (c.b - c.a).normalized();
  const double length = (c.b - c.a).norm();
  const Eigen::Quaterniond toLocal = Eigen::Quaterniond::FromTwoVectors(w, Vector3d::UnitZ());
  const Vector3d lo = toLocal * (o - c.a), ld = toLocal * d;
  const double A = ld.x() * ld.x() + ld.y() * ld.y();
  const double B = 2 * (lo.x() * ld.x() + lo.y() * ld.y());
  const double C = lo.x() * lo.x() + lo.y() * lo.y() - c.radius * c.radius;
  const double disc = B * B - 4 * A * C;
  if (A > 0 && disc >= 0)
    for (double sign : {-1.0, 1.0}) {
      const double t = (-B + sign * std::sqrt(disc)) / (2 * A);
      const Vector3d p = lo + t * ld;
      if (p.z() >= 0 && p.z() <= length) keep(best, t, primitive, toLocal.inverse() * Vector3d(p.x(), p.y(), 0));
    }
  if (c.caps && ld.z() != 0)
    for (double z : {0.0, length}) {
      const double t = (z - lo.z()) / ld.z();
      const Vector3d p = lo + t * ld;
      if (p.x() * p.x() + p.y() * p.y() <= c.radius * c.radius) keep(best, t, primitive, w);
    }
}

void prism(RefHit& best, int primitive, const Prism& p, const Vector3d& o, const Vector3d& d) {
  const auto& q = p.profile;
  const Vector3d& e = p.extrusion;
  triangle(best, primitive, o, d, q[0], q[1], q[2]);
  triangle(best, primitive, o, d, q[0] + e, q[1] + e, q[2] + e);
  for (std::size_t k = 0; k < 3; ++k) parallelogram(best, primitive, o, d, q[k], q[(k + 1) % 3] - q[k], e);
}

RefHit reference(const Scene& scene, const Vector3d& o, const Vector3d& d) {
  RefHit best;
  for (std::size_t i = 0; i < scene.primitives().size(); ++i) {
    const int id = static_cast<int>(i);
    const Primitive& p = scene.primitives()[i];
    if (const Box* b = std::get_if<Box>(&p)) box(best, id, *b, o, d);
    else if (const Cylinder* c = std::get_if<Cylinder>(&p)) cylinder(best, id, *c, o, d);
    else if (const Plane* pl = std::get_if<Plane>(&p)) parallelogram(best, id, o, d, pl->origin, pl->u, pl->v);
    else if (const Prism* pr = std::get_if<Prism>(&p)) prism(best, id, *pr, o, d);
    else if (const Mesh* m = std::get_if<Mesh>(&p))
      for (const auto& t : m->triangles)
        triangle(best, id, o, d, m->vertices[static_cast<std::size_t>(t[0])], m->vertices[static_cast<std::size_t>(t[1])],
                 m->vertices[static_cast<std::size_t>(t[2])]);
  }
  return best;
}

// Every primitive kind, a few metres apart; the indices below follow the order they are added.
enum { kSlantedPipe, kOpenPipe, kTurnedBox, kRoof, kGable, kMesh, kCount };

Scene everyPrimitive() {
  Scene s;
  Material m;
  m.name = "concrete";
  const int mat = s.addMaterial(m);
  Cylinder pipe;
  pipe.a = {0, 0, 0.5};
  pipe.b = {1.2, 0.8, 2.0};
  pipe.radius = 0.4;
  pipe.material = mat;
  s.addCylinder(pipe);
  Cylinder open = pipe;  // a tube: rays through its ends meet its inner side
  open.a = {0, -7, 1};
  open.b = {-1.5, -8, 1.6};
  open.radius = 0.3;
  open.caps = false;
  s.addCylinder(open);
  s.addBox(makeBox({8, -1, 0}, {11, 1, 2.5}, mat, 0.25, 0, 30));
  Plane roof;
  roof.origin = {-1, 8, 2};
  roof.u = {3, 0, 0};
  roof.v = {0, 2, 1.2};
  roof.material = mat;
  s.addPlane(roof);
  Prism gable;
  gable.profile = {Vector3d(8, 8, 2), Vector3d(12, 8, 2), Vector3d(10, 8, 3.5)};
  gable.extrusion = {0, 3, 0};
  gable.material = mat;
  s.addPrism(gable);
  Mesh tetra;  // a tetrahedron of slanted faces
  tetra.name = "tetra";
  tetra.vertices = {{-9, -1, 0}, {-7, -1.5, 0.5}, {-8, 1, 0.2}, {-8.2, 0, 2}};
  tetra.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  tetra.material = mat;
  s.addMesh(tetra);
  s.finalize();
  return s;
}

Vector3d centreOf(const Primitive& p) {
  Vector3d lo, hi;
  boundsOf(p, lo, hi);
  return 0.5 * (lo + hi);
}

Vector3d randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// The barycentric combination of the hit triangle's vertices.
Vector3d onTriangle(const Scene& scene, const Hit& h) {
  const Surface& s = scene.surfaces()[static_cast<std::size_t>(h.surface)];
  const auto& t = s.triangles[static_cast<std::size_t>(h.triangle)];
  Vector3d p = Vector3d::Zero();
  for (int k = 0; k < 3; ++k) p += h.weights[k] * s.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
  return p;
}

struct Tally {
  int hits = 0, misses = 0;
  double worstT = 0, worstDistance = 0;
};

// Rays from `distance` away (a range) aimed at points in each primitive's bounds, against the reference.
Tally castAt(const Scene& scene, double nearest, double farthest, int raysPerPrimitive, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> range(nearest, farthest), offset(-0.6, 0.6);
  Tally tally;
  for (int p = 0; p < kCount; ++p) {
    Vector3d lo, hi;
    boundsOf(scene.primitives()[static_cast<std::size_t>(p)], lo, hi);
    for (int r = 0; r < raysPerPrimitive; ++r) {
      const Vector3d aim = centreOf(scene.primitives()[static_cast<std::size_t>(p)]) +
                           Vector3d(offset(rng), offset(rng), offset(rng)).cwiseProduct(hi - lo);
      const Vector3d origin = aim + range(rng) * randomUnit(rng);
      const Vector3d dir = (aim - origin).normalized();
      const RefHit want = reference(scene, origin, dir);
      const Hit got = scene.intersect(origin, dir, 1e4);
      SCOPED_TRACE(::testing::Message() << "primitive " << p << " ray " << r << " from " << origin.transpose() << " dir "
                                        << dir.transpose());
      if (want.primitive < 0) {
        EXPECT_FALSE(got.valid()) << "hit primitive " << got.primitive << " at t " << got.t;
        ++tally.misses;
        continue;
      }
      ++tally.hits;
      EXPECT_TRUE(got.valid());
      if (!got.valid()) continue;
      EXPECT_EQ(got.primitive, want.primitive);
      tally.worstT = std::max(tally.worstT, std::abs(got.t - want.t));
      EXPECT_NEAR(got.t, want.t, 1e-6);
      EXPECT_LT((got.point - (origin + want.t * dir)).norm(), 1e-6);
      const double distance = scene.distanceToSurface(got.point);
      tally.worstDistance = std::max(tally.worstDistance, distance);
      EXPECT_LT(distance, 1e-9);
      EXPECT_NEAR(got.normal.norm(), 1, 1e-12);
      EXPECT_LT(got.normal.dot(dir), 0) << "the normal must face the ray";
      EXPECT_GT(std::abs(got.normal.dot(want.normal)), 1 - 1e-9) << got.normal.transpose() << " vs " << want.normal.transpose();
      EXPECT_GE(got.weights.minCoeff(), -1e-9);
      EXPECT_NEAR(got.weights.sum(), 1, 1e-12);
      const Surface& s = scene.surfaces()[static_cast<std::size_t>(got.surface)];
      EXPECT_EQ(s.primitive, got.primitive);
      if (s.shape != SurfaceShape::CylinderSide && s.shape != SurfaceShape::Disc) {  // planar: the triangle is the surface
        EXPECT_LT((onTriangle(scene, got) - got.point).norm(), 1e-9);
      }
    }
  }
  return tally;
}

}  // namespace

TEST(ScenePrimitives, RaysFromNearbyMatchTheClosedForms) {
  const Scene scene = everyPrimitive();
  const Tally t = castAt(scene, 2.5, 15, 300, 1);
  // Aimed within 1.2x a primitive's bounds, about half the rays meet it (812 of 1800 with this seed).
  EXPECT_GT(t.hits, 700);
  EXPECT_GT(t.misses, 700);
  RecordProperty("worst_t_error_m", ::testing::PrintToString(t.worstT));
}

TEST(ScenePrimitives, RaysFrom50To200MetresStayWithinAMicrometre) {
  const Scene scene = everyPrimitive();
  const Tally t = castAt(scene, 50, 200, 200, 2);
  EXPECT_GT(t.hits, 480);  // 558 of 1200 with this seed
  RecordProperty("worst_t_error_m", ::testing::PrintToString(t.worstT));
}

// The cameras trace 16 neighbouring pixels as one packet: every lane must meet what the same ray
// alone meets, the cylinders' own intersection code included.
TEST(ScenePrimitives, PacketsOfSixteenRaysMatchSingleRays) {
  const Scene scene = everyPrimitive();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> range(3, 15), offset(-0.6, 0.6);
  int hits = 0, cylinderHits = 0;
  for (int p = 0; p < kCount; ++p) {
    const Primitive& primitive = scene.primitives()[static_cast<std::size_t>(p)];
    Vector3d lo, hi;
    boundsOf(primitive, lo, hi);
    for (int packet = 0; packet < 20; ++packet) {
      const Vector3d origin = centreOf(primitive) + range(rng) * randomUnit(rng);
      Vector3d dirs[16];
      for (Vector3d& d : dirs) d = (centreOf(primitive) + Vector3d(offset(rng), offset(rng), offset(rng)).cwiseProduct(hi - lo) - origin).normalized();
      const int count = packet % 2 ? 16 : 11;  // a row's last packet is short
      Hit got[16];
      scene.intersect16(origin, dirs, count, 1e4, got);
      for (int k = 0; k < count; ++k) {
        const Hit want = scene.intersect(origin, dirs[k], 1e4);
        SCOPED_TRACE(::testing::Message() << "primitive " << p << " packet " << packet << " lane " << k);
        ASSERT_EQ(got[k].valid(), want.valid());
        if (!want.valid()) continue;
        EXPECT_EQ(got[k].primitive, want.primitive);
        EXPECT_NEAR(got[k].t, want.t, 1e-9);
        ++hits;
        if (std::holds_alternative<Cylinder>(scene.primitives()[static_cast<std::size_t>(want.primitive)])) ++cylinderHits;
      }
    }
  }
  std::cout << hits << " hits, " << cylinderHits << " on cylinders\n";
  EXPECT_GT(hits, 600);  // 767 with this seed
  EXPECT_GT(cylinderHits, 150);  // 187
}

TEST(ScenePrimitives, RaysInsideAnOpenTubeMeetItsInnerSide) {
  const Scene scene = everyPrimitive();
  const Cylinder& c = std::get<Cylinder>(scene.primitives()[kOpenPipe]);
  const Vector3d w = (c.b - c.a).normalized();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lateral(-0.03, 0.03), along(0.3, 0.9), angle(0, 2 * M_PI);
  const Vector3d e1 = w.unitOrthogonal(), e2 = w.cross(e1);
  for (int r = 0; r < 50; ++r) {  // from 1 m beyond end a, near the axis, through the opening onto the wall
    const Vector3d origin = c.a - w + Vector3d(lateral(rng), lateral(rng), lateral(rng));
    const double phi = angle(rng);
    const Vector3d wall = c.a + along(rng) * (c.b - c.a) + c.radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
    const Vector3d dir = (wall - origin).normalized();
    const RefHit want = reference(scene, origin, dir);
    const Hit got = scene.intersect(origin, dir, 1e4);
    ASSERT_EQ(want.primitive, kOpenPipe);
    ASSERT_TRUE(got.valid());
    EXPECT_EQ(got.primitive, kOpenPipe);
    EXPECT_NEAR(got.t, want.t, 1e-6);
    const Vector3d radial = got.point - c.a - (got.point - c.a).dot(w) * w;
    EXPECT_LT(got.normal.dot(radial), -0.999 * radial.norm()) << "seen from inside, the normal points to the axis";
    EXPECT_LT((got.point - wall).norm(), 1e-6);
    EXPECT_LT(got.normal.dot(dir), 0);
  }
}

TEST(ScenePrimitives, RaysJustPastASilhouetteMiss) {
  const Scene scene = everyPrimitive();
  const Cylinder& c = std::get<Cylinder>(scene.primitives()[kSlantedPipe]);
  const Vector3d w = (c.b - c.a).normalized(), mid = 0.5 * (c.a + c.b);
  const Vector3d e1 = w.unitOrthogonal(), e2 = w.cross(e1);
  for (int k = 0; k < 16; ++k) {  // rays across the axis at mid-length, passing 10 um beside or inside the side
    const double angle = 2 * M_PI * k / 16;
    const Vector3d side = std::cos(angle) * e1 + std::sin(angle) * e2, along = w.cross(side);
    for (double pass : {c.radius + 1e-5, c.radius - 1e-5}) {
      const Vector3d origin = mid + pass * side - 6 * along;
      const RefHit want = reference(scene, origin, along);
      const Hit got = scene.intersect(origin, along, 12);
      SCOPED_TRACE(::testing::Message() << "angle " << angle << " pass " << pass);
      if (pass > c.radius) {
        EXPECT_FALSE(want.t < 12);
        EXPECT_FALSE(got.valid());
      } else {
        ASSERT_EQ(want.primitive, kSlantedPipe);
        ASSERT_TRUE(got.valid());
        EXPECT_NEAR(got.t, want.t, 1e-6);
      }
    }
  }
  const Prism& p = std::get<Prism>(scene.primitives()[kGable]);
  const Vector3d ridge = p.profile[2] + 0.5 * p.extrusion;
  for (const Vector3d& along : {Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(1, 1, 0).normalized()})
    for (double above : {1e-5, -1e-5}) {  // level rays across, along and diagonally over the ridge
      const Vector3d origin = ridge + Vector3d(0, 0, above) - 5 * along;
      const Hit got = scene.intersect(origin, along, 10);
      SCOPED_TRACE(::testing::Message() << "along " << along.transpose() << " above " << above);
      if (above > 0) {
        EXPECT_FALSE(got.valid()) << "t " << got.t;
      } else {
        ASSERT_TRUE(got.valid());
        EXPECT_EQ(got.primitive, kGable);
        EXPECT_NEAR(got.t, reference(scene, origin, along).t, 1e-6);
      }
    }
}

TEST(ScenePrimitives, AHitInterpolatesTheVertexFieldOfItsSurface) {
  Scene scene = everyPrimitive();
  // A field linear in position is reproduced exactly on planar surfaces.
  const auto linear = [](const Vector3d& p) { return 20 + 0.5 * p.x() - 0.25 * p.y() + 0.125 * p.z(); };
  for (Surface& s : scene.surfaces())
    for (std::size_t k = 0; k < s.vertices.size(); ++k) s.temperature[k] = static_cast<float>(linear(s.vertices[k]));
  std::mt19937 rng(4);
  int checked = 0;
  for (int p : {kTurnedBox, kRoof, kGable, kMesh})
    for (int r = 0; r < 50; ++r) {
      const Vector3d aim = centreOf(scene.primitives()[static_cast<std::size_t>(p)]);
      const Vector3d origin = aim + 8 * randomUnit(rng);
      const Hit h = scene.intersect(origin, (aim - origin).normalized(), 100);
      if (!h.valid()) continue;
      ++checked;
      // float vertex values: about 1e-6 relative
      EXPECT_NEAR(scene.interpolate(h, scene.surfaces()[static_cast<std::size_t>(h.surface)].temperature), linear(h.point), 2e-5);
    }
  EXPECT_GT(checked, 150);
}

namespace {

// One value per distinct vertex position (a cylinder's seam and a disc's centre repeat vertices).
std::vector<float> randomField(const Surface& s, std::mt19937& rng) {
  std::uniform_real_distribution<float> value(-10, 40);
  std::map<std::tuple<long, long, long>, float> byPosition;
  std::vector<float> field;
  for (const Vector3d& v : s.vertices) {
    const auto key = std::make_tuple(std::lround(v.x() * 1e7), std::lround(v.y() * 1e7), std::lround(v.z() * 1e7));
    const auto it = byPosition.try_emplace(key, value(rng)).first;
    field.push_back(it->second);
  }
  return field;
}

// A field of value 3 + 0.75 i - 0.375 j at grid vertex (i, j) (exact in float).
std::vector<float> gridField(const Surface& s) {
  std::vector<float> field;
  for (std::size_t k = 0; k < s.vertices.size(); ++k) {
    const int i = static_cast<int>(k) % (s.nu + 1), j = static_cast<int>(k) / (s.nu + 1);
    field.push_back(static_cast<float>(3 + 0.75 * i - 0.375 * j));
  }
  return field;
}

double located(const Surface& s, const std::vector<float>& field, const Vector3d& p) {
  int triangle = -1;
  Vector3d w;
  s.locate(p, triangle, w);
  EXPECT_GE(triangle, 0);
  EXPECT_LT(triangle, static_cast<int>(s.triangles.size()));
  EXPECT_GE(w.minCoeff(), -1e-9);
  EXPECT_NEAR(w.sum(), 1, 1e-12);
  return s.interpolate(field, triangle, w);
}

void expectVertexValues(const Surface& s, unsigned seed) {
  std::mt19937 rng(seed);
  const std::vector<float> field = randomField(s, rng);
  for (std::size_t k = 0; k < s.vertices.size(); ++k)
    EXPECT_NEAR(located(s, field, s.vertices[k]), field[k], 1e-4) << "vertex " << k;
}

}  // namespace

TEST(SceneSurfaces, LocateReproducesVertexValuesAtVertices) {
  const Vector3d n = Vector3d(0.3, -0.5, 0.8).normalized();
  expectVertexValues(parallelogramSurface({1, 2, 3}, {2, 0.5, 0}, {-0.3, 0, 1.5}, Vector3d(0.5, -2, 0.3).normalized(), 0.4), 1);
  expectVertexValues(parallelogramSurface({1, 2, 3}, {2, 0.5, 0}, {0, 0.4, 1.5}, n, 0.4, true), 2);
  expectVertexValues(cylinderSideSurface({0, 0, 1}, {1, 2, 3}, 0.35, 0.2), 3);
  expectVertexValues(discSurface({1, 1, 1}, n, 0.6, 0.2), 4);
}

TEST(SceneSurfaces, InterpolationIsLinearInsideEachCell) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.001, 0.999);
  const Vector3d origin(1, 2, 3), u(2, 0.5, 0), v(-0.3, 0, 1.5);
  const Surface quad = parallelogramSurface(origin, u, v, u.cross(v).normalized(), 0.4);
  const Surface tri = parallelogramSurface(origin, u, v, u.cross(v).normalized(), 0.4, true);
  const Surface side = cylinderSideSurface({0, 0, 1}, {1, 2, 3}, 0.35, 0.2);
  const Surface disc = discSurface({1, 1, 1}, Vector3d(0.3, -0.5, 0.8).normalized(), 0.6, 0.2);
  const auto expected = [](double fu, double fv) { return 3 + 0.75 * fu - 0.375 * fv; };
  for (int r = 0; r < 500; ++r) {
    const double a = unit(rng), b = unit(rng);
    EXPECT_NEAR(located(quad, gridField(quad), origin + a * u + b * v), expected(a * quad.nu, b * quad.nv), 1e-9);
    const double ta = a * (1 - b);  // inside the triangle: ta + b < 1
    EXPECT_NEAR(located(tri, gridField(tri), origin + ta * u + b * v), expected(ta * tri.nu, b * tri.nv), 1e-9);
    // The side at angle theta and axial position s, built from the surface's own frame.
    const double theta = 2 * M_PI * a, s = b * side.length;
    const Vector3d onSide =
        side.origin + s * side.axis + side.radius * (std::cos(theta) * side.e1 + std::sin(theta) * side.e2);
    EXPECT_NEAR(located(side, gridField(side), onSide), expected(a * side.nu, b * side.nv), 1e-9);
    const double rho = a * disc.radius, phi = 2 * M_PI * b;
    const Vector3d onDisc = disc.origin + rho * (std::cos(phi) * disc.e1 + std::sin(phi) * disc.e2);
    EXPECT_NEAR(located(disc, gridField(disc), onDisc), expected(a * disc.nu, b * disc.nv), 1e-9);
  }
}
