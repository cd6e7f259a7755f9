// The random yard (buildScene "random:SEED"): buildings turned any way with flat, mono-pitch or
// gable roofs, pipe runs on supports, tanks and clutter, laid out in a band north of a walking
// ellipse that faces it, with anomalies planted on surfaces the walk sees. Sizes, materials and
// the anomalies' kinds, sizes and deltas are drawn from the ranges in docs/configuration.md
// ("Generated scenes"). A counter-based generator of its own (splitmix64) keeps a seed's scene
// the same on every standard library.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "sim/generated_scenes.hpp"
#include "sim/scene_builder.hpp"
#include "sim/site_materials.hpp"
#include "sim/walk_visibility.hpp"

namespace thermomap::drivers::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kDeg = M_PI / 180;
constexpr double kSeenUntil = 25;  // s of walking within which every anomaly is in view
constexpr int kMinSightings = 8;   // of the samples 0.25 s apart: 2 s in view
constexpr double kGap = 1.0;       // m kept free between objects' footprints

class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed ^ 0x6a09e667f3bcc909ULL) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  int integer(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }
  bool chance(double p) { return uniform(0, 1) < p; }
  // An index drawn with the given weights.
  template <std::size_t N>
  std::size_t pick(const std::array<double, N>& weights) {
    double total = 0;
    for (double w : weights) total += w;
    double u = uniform(0, total);
    for (std::size_t i = 0; i < N; ++i) {
      if (u < weights[i]) return i;
      u -= weights[i];
    }
    return N - 1;
  }

 private:
  std::uint64_t state_;
};

// A vertical face of a building (or of a tank, as a patch of its side) an anomaly may sit on.
struct Wall {
  Vector3d origin;        // bottom left corner, seen from outside
  Vector3d along;         // unit, horizontal
  Vector3d normal;        // unit, outward
  double width = 0, height = 0;
  int material = 0;
  bool porous = false;    // concrete, render, brick: damp and cracks show there
  std::vector<std::array<double, 4>> openings;  // windows: u0 u1 z0 z1 along the face
  double yawDeg = 0;
  double warm = 0;  // K the heating inside adds, to the windows too
};

struct PipeRun {
  Vector3d a, b;
  double radius = 0;
  int material = 0;
  std::vector<double> supports;  // positions along a -> b, m
};

struct TankSide {
  Vector3d base;  // axis at the bottom of the shell
  double radius = 0, height = 0;
  int material = 0;
};

class YardBuilder {
 public:
  YardBuilder(SceneSetup& s, std::uint64_t seed) : s_(s), r_(seed), m_(addSiteMaterials(s.scene)) {}

  void build() {
    walkPlan();
    ground();
    for (int i = r_.integer(2, 4); i > 0; --i) building();
    for (int i = r_.integer(0, 2); i > 0; --i) tank();
    for (int i = r_.integer(1, 2); i > 0; --i) pipeRun();
    for (int i = r_.integer(3, 8); i > 0; --i) clutter();
    s_.scene.finalize();
    const int wanted = r_.integer(4, 7);
    for (int tries = 0; static_cast<int>(planted_) < wanted && tries < 3000; ++tries) plantOne();
    s_.scene.finalize();
  }

 private:
  // --- layout ---------------------------------------------------------------------------------

  void walkPlan() {
    WalkPlan& w = s_.walk;
    w.centre = {0, 0};
    w.semiX = r_.uniform(8, 11);
    w.semiY = r_.uniform(2.5, 3.5);
    w.phase = -M_PI / 2;
    bandLo_ = w.semiY + 3.0;
    bandHi_ = w.semiY + 15.0;
    w.lookAt = {0, 0.5 * (bandLo_ + bandHi_), 2.0};
  }

  void ground() {
    box({-24, -8, -0.3}, {24, bandHi_ + 6, 0}, m_.pad, 0.2);
    box({-110, -110, -0.31}, {110, 110, -0.01}, m_.asphalt, 2.0);
  }

  // A free spot for a footprint of these circles (offsets from the centre): inside the band,
  // kGap clear of every earlier one. Empty after 80 tries.
  std::optional<Vector2d> place(const std::vector<std::pair<Vector2d, double>>& circles) {
    for (int tries = 0; tries < 80; ++tries) {
      const Vector2d c(r_.uniform(-16, 16), r_.uniform(bandLo_, bandHi_));
      bool ok = true;
      for (const auto& [offset, radius] : circles) {
        const Vector2d p = c + offset;
        if (p.y() - radius < bandLo_ || p.y() + radius > bandHi_ + 4 || std::abs(p.x()) + radius > 19) ok = false;
        for (const auto& [q, rq] : taken_)
          if ((p - q).norm() < radius + rq + kGap) ok = false;
      }
      if (!ok) continue;
      for (const auto& [offset, radius] : circles) taken_.push_back({c + offset, radius});
      return c;
    }
    return std::nullopt;
  }

  int box(Vector3d lo, Vector3d hi, int material, double cell = 0.1, double hotDelta = 0, double yawDeg = 0) {
    return s_.scene.addBox(makeBox(lo, hi, material, cell, hotDelta, yawDeg));
  }
  // A box given in a turned frame (origin o, yaw): local corners lo..hi.
  int turnedBox(const Vector3d& o, double yawDeg, const Vector3d& lo, const Vector3d& hi, int material, double cell = 0.1,
                double hotDelta = 0) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yawDeg * kDeg, Vector3d::UnitZ()).toRotationMatrix();
    const Vector3d centre = o + R * (0.5 * (lo + hi)), half = 0.5 * (hi - lo);
    return box(centre - half, centre + half, material, cell, hotDelta, yawDeg);
  }

  int wallMaterial() {
    const std::array<int, 6> pool = {m_.concrete, m_.render, m_.brick, m_.galvanised, m_.greySteel, m_.yellowSteel};
    return pool[r_.pick(std::array<double, 6>{0.3, 0.25, 0.2, 0.1, 0.08, 0.07})];
  }
  bool porous(int material) const { return material == m_.concrete || material == m_.render || material == m_.brick; }
  double emissivity(int material) const { return s_.scene.materials()[static_cast<std::size_t>(material)].emissivity; }

  void building() {
    const double w = r_.uniform(4, 9), d = r_.uniform(3, 6), h = r_.uniform(3, 6.5), yaw = r_.uniform(-40, 40);
    const double eave = 0.3;
    const std::optional<Vector2d> at = place({{Vector2d::Zero(), 0.5 * std::hypot(w, d) + eave}});
    if (!at) return;
    const Vector3d o(at->x(), at->y(), 0);
    // The first of concrete, render or brick, so that damp and cracks have a wall.
    const int material = walls_.empty() ? std::array<int, 3>{m_.concrete, m_.render, m_.brick}[r_.pick(std::array<double, 3>{1, 1, 1})]
                                        : wallMaterial();
    // Heated from inside: a uniformly warm shell, no anomaly.
    const double warm = material != m_.galvanised && r_.chance(0.35) ? r_.uniform(2, 5) : 0.0;
    turnedBox(o, yaw, {-w / 2, -d / 2, 0}, {w / 2, d / 2, h}, material, 0.1, warm);
    roof(o, yaw, w, d, h, eave);
    // Its four faces, the one toward the walk with windows.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw * kDeg, Vector3d::UnitZ()).toRotationMatrix();
    const std::array<Vector3d, 4> normals = {R * Vector3d(0, -1, 0), R * Vector3d(1, 0, 0), R * Vector3d(0, 1, 0),
                                             R * Vector3d(-1, 0, 0)};
    const std::array<double, 4> widths = {w, d, w, d}, depths = {d, w, d, w};
    for (std::size_t f = 0; f < 4; ++f) {
      Wall wall;
      wall.normal = normals[f];
      wall.along = Vector3d::UnitZ().cross(wall.normal).normalized();
      wall.width = widths[f];
      wall.height = h;
      wall.origin = o + 0.5 * depths[f] * wall.normal - 0.5 * widths[f] * wall.along;
      wall.material = material;
      wall.porous = porous(material);
      wall.yawDeg = yaw;
      wall.warm = warm;
      if (f == 0) windows(wall);
      walls_.push_back(wall);
    }
  }

  void roof(const Vector3d& o, double yaw, double w, double d, double h, double eave) {
    const std::size_t kind = r_.pick(std::array<double, 3>{0.3, 0.35, 0.35});  // flat, mono-pitch, gable
    if (kind == 0) return;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw * kDeg, Vector3d::UnitZ()).toRotationMatrix();
    const double rise = r_.uniform(0.5, 1.5), x = w / 2 + eave, y = d / 2 + eave;
    Prism p;
    p.material = r_.chance(0.5) ? m_.roofing : m_.galvanised;
    const Vector3d top = kind == 1 ? Vector3d(x, -y, h + rise) : Vector3d(0, -y, h + rise);
    p.profile = {o + R * Vector3d(-x, -y, h), o + R * Vector3d(x, -y, h), o + R * top};
    p.extrusion = R * Vector3d(0, 2 * y, 0);
    s_.scene.addPrism(p);
  }

  void windows(Wall& wall) {
    const int n = r_.integer(0, 3);
    const double pane = 1.0, z0 = 1.0, z1 = std::min(2.2, wall.height - 0.5);
    if (z1 - z0 < 0.6) return;
    for (int i = 0; i < n; ++i) {
      const double u = wall.width * (i + 1) / (n + 1);
      const Vector3d lo = wall.origin + (u - pane / 2) * wall.along + z0 * Vector3d::UnitZ();
      const Vector3d c = lo + 0.5 * pane * wall.along + 0.5 * (z1 - z0) * Vector3d::UnitZ() + 0.01 * wall.normal;
      const Vector3d half(pane / 2, 0.01, (z1 - z0) / 2);
      box(c - half, c + half, m_.glass, 0.05, wall.warm, wall.yawDeg);
      wall.openings.push_back({u - pane / 2, u + pane / 2, z0, z1});
    }
  }

  void tank() {
    const double radius = r_.uniform(1.0, 2.2), height = r_.uniform(3, 7);
    const std::optional<Vector2d> at = place({{Vector2d::Zero(), radius + 0.4}});
    if (!at) return;
    double plinth = 0;
    if (r_.chance(0.7)) {
      plinth = r_.uniform(0.3, 0.7);
      box({at->x() - radius - 0.3, at->y() - radius - 0.3, 0}, {at->x() + radius + 0.3, at->y() + radius + 0.3, plinth},
          m_.concrete);
    }
    Cylinder c;
    c.a = {at->x(), at->y(), plinth};
    c.b = {at->x(), at->y(), plinth + height};
    c.radius = radius;
    c.material = std::array<int, 3>{m_.tankPaint, m_.stainless, m_.greySteel}[r_.pick(std::array<double, 3>{0.6, 0.25, 0.15})];
    c.cell = 0.15;
    s_.scene.addCylinder(c);
    tanks_.push_back({c.a, radius, height, c.material});
  }

  // One to three parallel pipes on T-supports at most 5 m apart.
  void pipeRun() {
    const double length = r_.uniform(8, 16), yaw = r_.uniform(-30, 30), z = r_.uniform(2.2, 4.0);
    const int count = r_.integer(1, 3);
    const double spacing = 0.7, halfWidth = 0.5 * spacing * (count - 1) + 0.6;
    const Vector2d dir(std::cos(yaw * kDeg), std::sin(yaw * kDeg));
    std::vector<std::pair<Vector2d, double>> circles;
    for (double s = -length / 2; s <= length / 2 + 1e-9; s += 1.5) circles.push_back({s * dir, halfWidth});
    const std::optional<Vector2d> at = place(circles);
    if (!at) return;
    const Vector3d o(at->x(), at->y(), 0), u(dir.x(), dir.y(), 0), across(-dir.y(), dir.x(), 0);
    const int supports = static_cast<int>(std::ceil(length / 5.0)) + 1;
    std::vector<double> where;
    for (int k = 0; k < supports; ++k) {
      const double s = -length / 2 + 0.5 + (length - 1.0) * k / (supports - 1);
      where.push_back(s + length / 2);
      turnedBox(o + s * u, yaw, {-0.1, -0.1, 0}, {0.1, 0.1, z - 0.15}, m_.yellowSteel);
      turnedBox(o + s * u, yaw, {-0.08, -halfWidth + 0.3, z - 0.15}, {0.08, halfWidth - 0.3, z}, m_.yellowSteel);
    }
    for (int i = 0; i < count; ++i) {
      const double offset = (i - 0.5 * (count - 1)) * spacing;
      Cylinder c;
      c.radius = r_.uniform(0.05, 0.3);
      c.a = o - 0.5 * length * u + offset * across + Vector3d(0, 0, z + c.radius);
      c.b = o + 0.5 * length * u + offset * across + Vector3d(0, 0, z + c.radius);
      c.cell = c.radius <= 0.1 ? 0.05 : 0.1;
      const std::size_t kind = r_.pick(std::array<double, 3>{0.4, 0.35, 0.25});  // insulated, painted, bare metal
      if (kind == 0) {
        c.material = m_.cladding;
        const double fluid = r_.uniform(80, 180);
        c.fluidTemperature = std::array<double, 2>{fluid, fluid - r_.uniform(0, 5)};
        c.coupling = r_.uniform(0.01, 0.03);
      } else if (kind == 1) {
        c.material = m_.greySteel;
        const double fluid = r_.uniform(15, 25);  // cooling water, near the air's temperature
        c.fluidTemperature = std::array<double, 2>{fluid, fluid};
        c.coupling = 0.5;
      } else {
        c.material = r_.chance(0.5) ? m_.galvanised : m_.stainless;
      }
      s_.scene.addCylinder(c);
      pipes_.push_back({c.a, c.b, c.radius, c.material, where});
    }
  }

  void clutter() {
    const std::size_t kind = r_.pick(std::array<double, 4>{0.35, 0.3, 0.2, 0.15});  // crate, drums, cabinet, skip
    const double yaw = r_.uniform(0, 90);
    if (kind == 1) {
      const std::optional<Vector2d> at = place({{Vector2d::Zero(), 0.9}});
      if (!at) return;
      const int material = r_.chance(0.5) ? m_.greySteel : m_.motorPaint;
      const int drums = r_.integer(1, 3);
      for (int i = 0; i < drums; ++i) {
        Cylinder c;
        const double a = i * 2.1 + yaw * kDeg;
        c.a = {at->x() + 0.45 * std::cos(a), at->y() + 0.45 * std::sin(a), 0};
        c.b = c.a + Vector3d(0, 0, 0.88);
        c.radius = 0.29;
        c.material = material;
        c.cell = 0.05;
        s_.scene.addCylinder(c);
      }
      return;
    }
    const std::array<Vector3d, 4> size = {Vector3d(r_.uniform(0.6, 1.6), r_.uniform(0.6, 1.6), r_.uniform(0.5, 1.4)),
                                          Vector3d::Zero(), Vector3d(0.8, 0.4, 1.8), Vector3d(2.0, 4.0, 1.5)};
    const Vector3d s = size[kind];
    const std::optional<Vector2d> at = place({{Vector2d::Zero(), 0.5 * std::hypot(s.x(), s.y())}});
    if (!at) return;
    const int material = kind == 0 ? (r_.chance(0.6) ? m_.wood : m_.greySteel) : kind == 2 ? m_.greySteel : m_.galvanised;
    turnedBox({at->x(), at->y(), 0}, yaw, {-s.x() / 2, -s.y() / 2, 0}, {s.x() / 2, s.y() / 2, s.z()}, material, 0.05);
  }

  // --- anomalies ------------------------------------------------------------------------------

  bool seen(const Vector3d& point, const Vector3d& normal) const {
    return walkSightings(s_.scene, s_.walk, point, normal, kSeenUntil, 0.25) >= kMinSightings;
  }
  bool apart(const Vector3d& p) const {
    for (const Anomaly& a : s_.anomalies)
      if ((a.centre - p).norm() < 1.5) return false;
    return true;
  }
  // A point on a wall at least `margin` from its edges, its openings and its top, below 3.5 m.
  std::optional<Vector3d> onWall(const Wall& w, double margin, double& u, double& z) {
    const double zHi = std::min(w.height - margin, 3.5);
    if (w.width < 2 * margin || zHi < margin + 0.1) return std::nullopt;
    u = r_.uniform(margin, w.width - margin);
    z = r_.uniform(std::max(margin, 0.3), zHi);
    for (const auto& o : w.openings)
      if (u > o[0] - margin && u < o[1] + margin && z > o[2] - margin && z < o[3] + margin) return std::nullopt;
    return w.origin + u * w.along + z * Vector3d::UnitZ();
  }

  enum Kind { Disc, HotBox, Damp, Crack, Pipe };

  void plantOne() {
    const std::size_t kind = r_.pick(std::array<double, 5>{0.2, 0.15, 0.25, 0.2, 0.2});
    const int id = static_cast<int>(s_.anomalies.size()) + 1;
    switch (kind) {
      case Disc: return r_.chance(0.3) && !tanks_.empty() ? discOnTank(id) : discOnWall(id);
      case HotBox: return hotBoxOnWall(id);
      case Damp: return dampOnWall(id);
      case Crack: return crackOnWall(id);
      default: return hotStretch(id);
    }
  }

  const Wall* someWall(bool needPorous) {
    std::vector<const Wall*> fit;
    for (const Wall& w : walls_)
      if (emissivity(w.material) >= 0.5 && (!needPorous || w.porous)) fit.push_back(&w);
    if (fit.empty()) return nullptr;
    return fit[static_cast<std::size_t>(r_.integer(0, static_cast<int>(fit.size()) - 1))];
  }

  void discOnWall(int id) {
    const Wall* w = someWall(false);
    if (!w) return;
    const double radius = r_.uniform(0.2, 0.45), delta = r_.uniform(8, 30);
    double u = 0, z = 0;
    const std::optional<Vector3d> c = onWall(*w, radius + 0.2, u, z);
    if (!c || !apart(*c) || !seen(*c, w->normal)) return;
    hotSpot(s_, id, "hot spot", *c, w->normal, radius, delta);
    ++planted_;
  }

  void discOnTank(int id) {
    const TankSide& t = tanks_[static_cast<std::size_t>(r_.integer(0, static_cast<int>(tanks_.size()) - 1))];
    if (emissivity(t.material) < 0.5) return;
    const double radius = r_.uniform(0.2, 0.45), delta = r_.uniform(8, 30);
    const double a = r_.uniform(-150, -30) * kDeg;  // the side toward the walk
    const Vector3d n(std::cos(a), std::sin(a), 0);
    const Vector3d c = t.base + t.radius * n + Vector3d(0, 0, r_.uniform(radius + 0.3, std::min(3.5, t.height - radius - 0.2)));
    if (!apart(c) || !seen(c, n)) return;
    const double sag = t.radius - std::sqrt(t.radius * t.radius - radius * radius);
    hotSpot(s_, id, "hot spot on a tank", c, n, radius, delta, sag + 0.03);
    ++planted_;
  }

  // An electrical box on a wall, turned with it.
  void hotBoxOnWall(int id) {
    const Wall* w = someWall(false);
    if (!w) return;
    const double bw = r_.uniform(0.3, 0.8), bh = r_.uniform(0.3, 0.8), depth = r_.uniform(0.12, 0.25);
    const double delta = r_.uniform(10, 35);
    double u = 0, z = 0;
    const std::optional<Vector3d> c = onWall(*w, 0.5 * std::max(bw, bh) + 0.2, u, z);
    if (!c) return;
    const Vector3d front = *c + depth * w->normal;
    if (!apart(*c) || !seen(front, w->normal)) return;
    const Vector3d centre = *c + 0.5 * depth * w->normal;
    // The wall's yaw is the building's; its local x is along the faces 0 and 2, y across them.
    const bool acrossY = std::abs(w->normal.dot(Eigen::AngleAxisd(w->yawDeg * kDeg, Vector3d::UnitZ()) * Vector3d::UnitY())) > 0.5;
    const Vector3d half = acrossY ? Vector3d(bw / 2, depth / 2, bh / 2) : Vector3d(depth / 2, bw / 2, bh / 2);
    Anomaly a;
    a.id = id;
    a.kind = AnomalyKind::HotSpot;
    a.label = "hot electrical box";
    a.box = box(centre - half, centre + half, m_.greySteel, 0.05, delta, w->yawDeg);
    a.centre = centre;
    a.extent = 2 * half;
    a.axes = Eigen::AngleAxisd(w->yawDeg * kDeg, Vector3d::UnitZ()).toRotationMatrix();
    a.normal = w->normal;
    a.delta = delta;
    s_.anomalies.push_back(a);
    ++planted_;
  }

  void dampOnWall(int id) {
    const Wall* w = someWall(true);
    if (!w) return;
    const double radius = r_.uniform(0.35, 0.8), delta = r_.uniform(-5, -2.5);
    double u = 0, z = 0;
    const std::optional<Vector3d> c = onWall(*w, radius + 0.2, u, z);
    if (!c || !apart(*c) || !seen(*c, w->normal)) return;
    dampZone(s_, id, *c, w->normal, radius, delta);
    ++planted_;
  }

  // Two or three segments of 0.3-0.6 m, mostly upward, zigzagging.
  void crackOnWall(int id) {
    const Wall* w = someWall(true);
    if (!w) return;
    const int segments = r_.integer(2, 3);
    double u = 0, z = 0;
    const std::optional<Vector3d> start = onWall(*w, 0.4, u, z);
    if (!start || z > 1.5) return;
    std::vector<Vector3d> points{*start};
    double side = r_.chance(0.5) ? 1 : -1;
    for (int k = 0; k < segments; ++k) {
      const double length = r_.uniform(0.3, 0.6), lean = r_.uniform(0.2, 0.6) * side;
      side = -side;
      u += lean * length;
      z += std::sqrt(1 - lean * lean) * length;
      if (u < 0.2 || u > w->width - 0.2 || z > std::min(w->height - 0.2, 3.8)) return;
      for (const auto& o : w->openings)
        if (u > o[0] - 0.2 && u < o[1] + 0.2 && z > o[2] - 0.2 && z < o[3] + 0.2) return;
      points.push_back(w->origin + u * w->along + z * Vector3d::UnitZ());
    }
    for (const Vector3d& p : points)
      if (!apart(p) || !seen(p, w->normal)) return;
    crack(s_, id, points, w->normal, r_.uniform(-1.2, -0.6));
    planted_ += 1;
  }

  // Missing insulation (or a hot stretch of a bare line) between two supports.
  void hotStretch(int id) {
    std::vector<const PipeRun*> fit;
    for (const PipeRun& p : pipes_)
      if (emissivity(p.material) >= 0.5) fit.push_back(&p);
    if (fit.empty()) return;
    const PipeRun& p = *fit[static_cast<std::size_t>(r_.integer(0, static_cast<int>(fit.size()) - 1))];
    const double total = (p.b - p.a).norm(), length = r_.uniform(0.8, 2.0), delta = r_.uniform(15, 40);
    // Within a gap between supports (or a support and the pipe's end), 0.3 m clear of both.
    std::vector<double> ends{0.0};
    ends.insert(ends.end(), p.supports.begin(), p.supports.end());
    ends.push_back(total);
    const std::size_t gap = static_cast<std::size_t>(r_.integer(0, static_cast<int>(ends.size()) - 2));
    const double room = ends[gap + 1] - ends[gap] - length - 0.6;
    if (room <= 0) return;
    const double s0 = ends[gap] + 0.3 + r_.uniform(0, room);
    const Vector3d u = (p.b - p.a) / total;
    const Vector3d a = p.a + s0 * u, b = p.a + (s0 + length) * u, mid = 0.5 * (a + b);
    // The side toward the walk: the horizontal normal facing south.
    Vector3d n = Vector3d::UnitZ().cross(u).normalized();
    if (n.y() > 0) n = -n;
    if (!apart(mid) || !seen(mid + p.radius * n, n)) return;
    hotPipe(s_, id, p.material == m_.cladding ? "missing insulation" : "hot pipe stretch", a, b, p.radius, delta);
    ++planted_;
  }

  SceneSetup& s_;
  Random r_;
  SiteMaterials m_;
  double bandLo_ = 0, bandHi_ = 0;
  std::vector<std::pair<Vector2d, double>> taken_;
  std::vector<Wall> walls_;
  std::vector<PipeRun> pipes_;
  std::vector<TankSide> tanks_;
  std::size_t planted_ = 0;
};

}  // namespace

SceneSetup randomScene(std::uint64_t seed) {
  SceneSetup s;
  s.name = "random:" + std::to_string(seed);
  YardBuilder(s, seed).build();
  return s;
}

}  // namespace thermomap::drivers::sim
