#include "drivers/sim/thermal_model.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/sim/environment.hpp"
#include "sim/parallel.hpp"

namespace thermomap::drivers::sim {
namespace {

constexpr int kHistory = 8;          // samples of past sunlight
constexpr double kStepHours = 0.75;  // between them

double anomalyDelta(const std::vector<Anomaly>& anomalies, const FaceGrid& f, const Eigen::Vector3d& p) {
  double delta = 0;
  for (const Anomaly& a : anomalies) {
    if (a.kind == AnomalyKind::HotSpot) continue;  // whole boxes, via Box::hotDelta
    if (f.normal().dot(a.normal) < 0.99 || std::abs((p - a.centre).dot(a.normal)) > 0.03) continue;
    if (a.kind == AnomalyKind::ColdDamp) {
      const Eigen::Vector3d d = p - a.centre;
      const double r = (d - d.dot(a.normal) * a.normal).norm();
      if (r < a.radius) delta += a.delta * 0.5 * (1 + std::cos(M_PI * r / a.radius));
    } else {
      const Eigen::Vector3d ab = a.b - a.a;
      const double t = std::clamp((p - a.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double r = (p - (a.a + t * ab)).norm();
      if (r < a.radius) delta = std::min(delta, a.delta * (1 - r / a.radius));  // segments overlap at joints
    }
  }
  return delta;
}

}  // namespace

void computeSurfaceField(SceneSetup& setup, double hour) {
  Scene& scene = setup.scene;
  Environment past[kHistory];
  for (int j = 0; j < kHistory; ++j) past[j] = environmentAt(hour - j * kStepHours);
  const Environment now = past[0];
  const double nightness = 1.0 - std::clamp(now.sunElevation * 180.0 / M_PI / 10.0, 0.0, 1.0);

  std::vector<FaceGrid>& faces = scene.faces();
  parallelFor(static_cast<int>(faces.size()), 1, [&](int fi) {
    FaceGrid& f = faces[static_cast<std::size_t>(fi)];
    const Box& box = scene.boxes()[static_cast<std::size_t>(f.box)];
    const Material& mat = scene.materials()[static_cast<std::size_t>(box.material)];
    const Eigen::Vector3d n = f.normal();
    double weights = 0, w[kHistory];
    for (int j = 0; j < kHistory; ++j) weights += (w[j] = std::exp(-j * kStepHours / mat.lagHours));
    const double base = environmentAt(hour - 0.5 * mat.lagHours).airTemperature;
    // The material's mean albedo: joints a centimetre wide do not warm a 10 cm mesh cell.
    const double absorb = 1.0 - mat.albedo.mean();
    for (int vj = 0; vj <= f.nv; ++vj)
      for (int vi = 0; vi <= f.nu; ++vi) {
        Eigen::Vector3d p = f.origin;
        p[f.uAxis] += vi * f.du;
        p[f.vAxis] += vj * f.dv;
        const Eigen::Vector3d from = p + 1e-4 * n;
        double solar = 0, sunNow = 0;
        for (int j = 0; j < kHistory; ++j) {
          const double cosine = n.dot(past[j].sunDir);
          if (past[j].sunIrradiance <= 0 || cosine <= 0) continue;
          if (scene.occluded(from, past[j].sunDir, 1e4)) continue;
          const double e = past[j].sunIrradiance * cosine;
          solar += w[j] * e;
          if (j == 0) sunNow = e;
        }
        const double t = base + mat.solarGain * absorb * solar / weights / 1000.0 -
                         3.0 * nightness * std::max(0.0, n.z()) + box.hotDelta +
                         anomalyDelta(setup.anomalies, f, p);
        const std::size_t k = static_cast<std::size_t>(vi + vj * (f.nu + 1));
        f.temperature[k] = static_cast<float>(t);
        f.sunlight[k] = static_cast<float>(sunNow);
      }
  });

  // Each anomaly's temperature: the field where a ray from just outside meets its centre.
  for (Anomaly& a : setup.anomalies) {
    Eigen::Vector3d n = a.normal;
    if (a.kind == AnomalyKind::HotSpot) n = Eigen::Vector3d(0, -1, 0);  // the boxes face the walker
    const Hit hit = scene.intersect(a.centre + 0.5 * n, -n, 1.0);
    a.temperature = hit.valid() ? scene.sample(hit).temperature : 0.0;
  }
}

}  // namespace thermomap::drivers::sim
