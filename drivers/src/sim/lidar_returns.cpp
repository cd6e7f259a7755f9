#include "sim/lidar_returns.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/noise.hpp"

namespace thermomap::drivers::sim {
namespace {

// Noise streams of their own, so turning dropout or mixing on leaves every other draw unchanged.
constexpr std::uint64_t kDropStream = 4'000'000, kMixStream = 4'000'001, kTurnStream = 4'000'002;
constexpr double kReferenceReflectance = 0.1;
constexpr int kRing = 6;
// A top-hat footprint of half-angle a cut into seven cells of equal area: a centre disc and six
// ring sectors, each sampled at its area-median radius sqrt(4/7) a.
constexpr double kShare = 1.0 / (kRing + 1);
const double kRingRadius = std::sqrt(4.0 / 7.0);

// Range at which the ray (o, d) meets the tangent plane of `hit`; infinite where it does not.
double planeRange(const Hit& hit, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double den = hit.normal.dot(d);  // the normal faces the central ray: a ray meeting the plane has den < 0
  if (den > -1e-9) return std::numeric_limits<double>::infinity();
  return hit.normal.dot(hit.point - o) / den;
}

// Whether a hit along (o, d) lies off the central hit's surface by more than `separation`.
bool offSurface(const Hit& centre, const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Hit& other,
                double separation) {
  return !(std::abs(other.t - planeRange(centre, o, d)) <= separation);
}

}  // namespace

struct LidarReturns::Echo {
  bool valid = false;
  double reflectance = 0, cosine = 0;
  double power = 0;  // reflectance x cosine / range^2
};

struct LidarReturns::Footprint {
  double power = 0;  // over the footprint, each sub-ray weighted by its share
  bool edge = false;  // a sub-ray met a surface off the central one
  double meanRange = 0, near = 0, far = 0;
};

double laserReflectance(const Scene& scene, const Hit& hit) {
  return std::max(0.0, scene.materialOf(hit).lidarReflectivity * scene.albedoAt(hit).mean());
}

double detectionProbability(const LidarReturnSettings& settings, double power) {
  if (settings.detectionRangeM <= 0) return 1.0;
  if (!(power > 0)) return 0.0;
  const double ratio = kReferenceReflectance / (settings.detectionRangeM * settings.detectionRangeM) / power;
  return 1.0 / (1.0 + ratio * ratio * ratio * ratio);
}

LidarReturns::LidarReturns(const Scene& scene, const RigLidar& lidar, bool noiseFree, std::uint64_t seed, int scan)
    : scene_(scene),
      settings_(lidar.returns),
      maxRange_(lidar.maxRange),
      noiseFree_(noiseFree),
      dropStream_(streamKey(seed, kDropStream)),
      mixStream_(streamKey(seed, kMixStream)),
      turnStream_(streamKey(seed, kTurnStream)),
      scanIndex_(static_cast<std::uint64_t>(scan) << 24) {}

LidarReturns::Echo LidarReturns::echo(const Eigen::Vector3d& dir, const Hit& hit) const {
  Echo e;
  if (!hit.valid()) return e;
  e.cosine = std::abs(hit.normal.dot(dir));
  if (scene_.materialOf(hit).glass && e.cosine < 0.5) return e;  // specular: the echo goes elsewhere
  e.valid = true;
  e.reflectance = laserReflectance(scene_, hit);
  e.power = e.reflectance * e.cosine / (hit.t * hit.t);
  return e;
}

bool LidarReturns::mayStraddle(const std::vector<BeamRay>& rays, std::size_t i,
                               const std::array<long, 4>& neighbours) const {
  const BeamRay& c = rays[i];
  for (long j : neighbours) {
    if (j < 0) continue;
    const BeamRay& n = rays[static_cast<std::size_t>(j)];
    if (!n.hit.valid() || offSurface(c.hit, n.origin, n.dir, n.hit, settings_.mixedMinSeparationM)) return true;
  }
  return false;
}

LidarReturns::Footprint LidarReturns::footprint(const BeamRay& c, double centrePower, double turn) const {
  Footprint f;
  const double halfAngle = 0.5 * settings_.beamDivergenceDeg * M_PI / 180.0;
  const double offset = std::tan(kRingRadius * halfAngle);
  const Eigen::Vector3d e1 = c.dir.unitOrthogonal(), e2 = c.dir.cross(e1);
  double weighted = kShare * centrePower * c.hit.t, weights = kShare * centrePower;
  f.power = kShare * centrePower;
  f.near = f.far = c.hit.t;
  for (int j = 0; j < kRing; ++j) {
    const double phi = turn + j * (2 * M_PI / kRing);
    const Eigen::Vector3d d = (c.dir + offset * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
    const Hit hit = scene_.intersect(c.origin, d, maxRange_);
    const Echo e = echo(d, hit);
    if (!e.valid) continue;  // this share of the footprint sends nothing back
    f.power += kShare * e.power;
    weighted += kShare * e.power * hit.t;
    weights += kShare * e.power;
    f.near = std::min(f.near, hit.t);
    f.far = std::max(f.far, hit.t);
    if (offSurface(c.hit, c.origin, d, hit, settings_.mixedMinSeparationM)) f.edge = true;
  }
  // The merged echo's centroid: each surface's range weighted by the power it sends back.
  f.meanRange = weighted / weights;
  return f;
}

BeamReturn LidarReturns::operator()(const std::vector<BeamRay>& rays, std::size_t i,
                                    const std::array<long, 4>& neighbours) const {
  const BeamRay& c = rays[i];
  BeamReturn out;
  const Echo centre = echo(c.dir, c.hit);
  if (!centre.valid) return out;
  out.kind = BeamReturn::Kind::Surface;
  out.range = c.hit.t;
  out.reflection = centre.reflectance * centre.cosine;
  if (noiseFree_) return out;
  const std::uint64_t index = scanIndex_ + i;
  double power = centre.power;
  if (settings_.beamDivergenceDeg > 0 && settings_.mixedProbability > 0 && mayStraddle(rays, i, neighbours)) {
    const Footprint f = footprint(c, centre.power, uniform01(indexKey(turnStream_, index)) * (2 * M_PI / kRing));
    power = f.power;
    if (f.edge && uniform01(indexKey(mixStream_, index)) < settings_.mixedProbability) {
      out.kind = BeamReturn::Kind::Mixed;
      out.range = f.meanRange;
      out.near = f.near;
      out.far = f.far;
    }
  }
  if (uniform01(indexKey(dropStream_, index)) >= detectionProbability(settings_, power))
    out.kind = BeamReturn::Kind::Dropped;
  return out;
}

}  // namespace thermomap::drivers::sim
