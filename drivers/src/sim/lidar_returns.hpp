#pragma once
// What a simulated LiDAR beam returns beyond its central ray's hit, as real sensors do. A dark,
// wet or grazing surface far away sends back an echo below the detection threshold, so the point
// drops out. A footprint that straddles a depth edge merges the echoes of both surfaces into one
// range in between: a mixed pixel. The footprint is a cone of the rig's beam divergence,
// sampled by a centre ray and six around it. Those six are cast only where a neighbouring
// beam's hit leaves this beam's surface; elsewhere the footprint lies on one surface.
#include <array>
#include <cstdint>
#include <vector>

#include "core/rig.hpp"
#include "drivers/sim/scene.hpp"

namespace thermomap::drivers::sim {

// A beam's central ray in the scene frame and what it hit (invalid: sky or beyond range).
struct BeamRay {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), dir = Eigen::Vector3d::UnitX();
  Hit hit;
};

struct BeamReturn {
  // None: no echo (sky, beyond range, glass at grazing incidence). Dropped: an echo below the
  // detection threshold. Mixed: the merged echo of surfaces at different depths.
  enum class Kind { None, Dropped, Surface, Mixed };
  Kind kind = Kind::None;
  double range = 0;       // along the beam, before range noise
  double reflection = 0;  // reflectance x cos(incidence) at the central hit (the intensity's source)
  double near = 0, far = 0;  // Mixed: the nearest and farthest ranges in the footprint
  bool returned() const { return kind == Kind::Surface || kind == Kind::Mixed; }
};

// The laser's diffuse reflectance at a hit: the material's lidarReflectivity times the textured
// albedo's mean.
double laserReflectance(const Scene& scene, const Hit& hit);
// Probability that an echo of this power is detected: 1 / (1 + (P_ref / power)^4), P_ref being
// the power of a 10 % target at normal incidence at the detection range (so the share detected
// falls from 90 % to 10 % between 0.76 and 1.32 times the range a target is detected at).
double detectionProbability(const LidarReturnSettings& settings, double power);

class LidarReturns {
 public:
  // noiseFree: no dropout and no mixed pixels (every echo returns its central ray's range).
  LidarReturns(const Scene& scene, const RigLidar& lidar, bool noiseFree, std::uint64_t seed, int scan);

  // Beam i of a scan whose central rays are `rays`; `neighbours` index the beams fired next to
  // it (-1: none). Deterministic per seed, scan and beam.
  BeamReturn operator()(const std::vector<BeamRay>& rays, std::size_t i, const std::array<long, 4>& neighbours) const;

 private:
  struct Echo;
  struct Footprint;
  Echo echo(const Eigen::Vector3d& dir, const Hit& hit) const;
  bool mayStraddle(const std::vector<BeamRay>& rays, std::size_t i, const std::array<long, 4>& neighbours) const;
  Footprint footprint(const BeamRay& centre, double centrePower, double turn) const;

  const Scene& scene_;
  LidarReturnSettings settings_;
  double maxRange_;
  bool noiseFree_;
  std::uint64_t dropStream_, mixStream_, turnStream_, scanIndex_;
};

}  // namespace thermomap::drivers::sim
