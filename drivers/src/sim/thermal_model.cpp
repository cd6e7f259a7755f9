#include "drivers/sim/thermal_model.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/sim/environment.hpp"
#include "sim/parallel.hpp"

namespace thermomap::drivers::sim {
namespace {

constexpr int kHistory = 8;          // samples of past sunlight
constexpr double kStepHours = 0.75;  // between them
// Shadow rays leave a vertex from this far in front of it. A vertex on the edge where a thinner
// part meets its surface (a board's 2 mm squares, a window pane 2 cm proud of its wall) would
// otherwise start on or inside that part and be shadowed by it, and the interpolation would smear
// that shadow over the whole cell beside it. Thicker occluders (a canopy above a wall, a wall
// beside the ground) still shadow.
constexpr double kShadowOffset = 0.03;

// Whether a surface point with normal n belongs to a disc or crack anomaly's reach.
bool onAnomalySurface(const Anomaly& a, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  return n.dot(a.normal) > 0.2 && std::abs((p - a.centre).dot(a.normal)) <= a.depth;
}

double anomalyDelta(const std::vector<Anomaly>& anomalies, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  double delta = 0;
  for (const Anomaly& a : anomalies) {
    switch (a.kind) {
      case AnomalyKind::HotSpot:
        if (a.box >= 0 || !onAnomalySurface(a, p, n)) break;  // hot boxes: via their hotDelta
        [[fallthrough]];
      case AnomalyKind::ColdDamp: {
        if (a.kind == AnomalyKind::ColdDamp && !onAnomalySurface(a, p, n)) break;
        const Eigen::Vector3d d = p - a.centre;
        const double r = (d - d.dot(a.normal) * a.normal).norm();
        if (r < a.radius) delta += a.delta * 0.5 * (1 + std::cos(M_PI * r / a.radius));
        break;
      }
      case AnomalyKind::Crack: {
        if (!onAnomalySurface(a, p, n)) break;
        const Eigen::Vector3d ab = a.b - a.a;
        const double t = std::clamp((p - a.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const double r = (p - (a.a + t * ab)).norm();
        if (r < a.radius) delta = std::min(delta, a.delta * (1 - r / a.radius));  // segments overlap at joints
        break;
      }
      case AnomalyKind::HotPipe: {  // missing insulation: the whole circumference of a stretch
        const Eigen::Vector3d ab = a.b - a.a;
        const double t = (p - a.a).dot(ab) / ab.squaredNorm();
        if (t >= 0 && t <= 1 && (p - (a.a + t * ab)).norm() <= a.radius + 0.02) delta += a.delta;
        break;
      }
    }
  }
  return delta;
}

// The process side of a pipe: how far the surface moves from `weather` to the fluid's temperature.
double fluidPull(const Primitive& primitive, const Eigen::Vector3d& p, double weather) {
  const Cylinder* c = std::get_if<Cylinder>(&primitive);
  if (!c || !c->fluidTemperature) return 0;
  const Eigen::Vector3d ab = c->b - c->a;
  const double s = std::clamp((p - c->a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  const double fluid = (*c->fluidTemperature)[0] * (1 - s) + (*c->fluidTemperature)[1] * s;
  return c->coupling * (fluid - weather);
}

}  // namespace

void computeSurfaceField(SceneSetup& setup, double hour) {
  Scene& scene = setup.scene;
  Environment past[kHistory];
  for (int j = 0; j < kHistory; ++j) past[j] = environmentAt(hour - j * kStepHours);
  const Environment now = past[0];
  const double nightness = 1.0 - std::clamp(now.sunElevation * 180.0 / M_PI / 10.0, 0.0, 1.0);

  std::vector<Surface>& surfaces = scene.surfaces();
  parallelFor(static_cast<int>(surfaces.size()), 1, [&](int si) {
    Surface& s = surfaces[static_cast<std::size_t>(si)];
    const Primitive& primitive = scene.primitives()[static_cast<std::size_t>(s.primitive)];
    const Material& mat = scene.materials()[static_cast<std::size_t>(s.material)];
    double weights = 0, w[kHistory];
    for (int j = 0; j < kHistory; ++j) weights += (w[j] = std::exp(-j * kStepHours / mat.lagHours));
    const double base = environmentAt(hour - 0.5 * mat.lagHours).airTemperature;
    // The material's mean albedo: joints a centimetre wide do not warm a 10 cm mesh cell.
    const double absorb = 1.0 - mat.albedo.mean();
    for (std::size_t k = 0; k < s.vertices.size(); ++k) {
      const Eigen::Vector3d& p = s.vertices[k];
      const Eigen::Vector3d& n = s.normals[k];
      const Eigen::Vector3d from = p + kShadowOffset * n;
      double solar = 0, sunNow = 0;
      for (int j = 0; j < kHistory; ++j) {
        const double cosine = n.dot(past[j].sunDir);
        if (past[j].sunIrradiance <= 0 || cosine <= 0) continue;
        if (scene.occluded(from, past[j].sunDir, 1e4)) continue;
        const double e = past[j].sunIrradiance * cosine;
        solar += w[j] * e;
        if (j == 0) sunNow = e;
      }
      const double weather = base + mat.solarGain * absorb * solar / weights / 1000.0 - 3.0 * nightness * std::max(0.0, n.z());
      const double t = weather + fluidPull(primitive, p, weather) + baseOf(primitive).hotDelta +
                       anomalyDelta(setup.anomalies, p, n);
      s.temperature[k] = static_cast<float>(t);
      s.sunlight[k] = static_cast<float>(sunNow);
    }
  });

  // Each anomaly's temperature: the field where a ray from just outside meets its centre.
  for (Anomaly& a : setup.anomalies) {
    Eigen::Vector3d n = a.normal;
    if (n.squaredNorm() == 0) n = Eigen::Vector3d(0, -1, 0);  // hot boxes face the walker
    double reach = 0.5;
    if (a.kind == AnomalyKind::HotPipe) reach += a.radius;
    const Hit hit = scene.intersect(a.centre + reach * n, -n, reach + 0.5);
    a.temperature = hit.valid() ? scene.sample(hit).temperature : 0.0;
  }
}

}  // namespace thermomap::drivers::sim
