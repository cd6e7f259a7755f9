#pragma once
// Where a LiDAR fires and when. The Avia-like model is a non-repetitive rosette (two
// counter-rotating prisms, 6 beams side by side) over 70.4 x 77.2 deg at a constant point rate;
// the spinning model fires 32 beams over 45 deg vertically at every 0.2 deg of azimuth. Both
// are functions of absolute time, so the pattern continues across scans.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/rig.hpp"

namespace thermomap::drivers::sim {

struct Beam {
  double t = 0;                                  // seconds since the sequence start
  Eigen::Vector3d dir = Eigen::Vector3d::UnitX();  // unit, LiDAR frame (x forward, z up)
  std::uint16_t ring = 0;
};

// Beams fired in [t0, t0 + 1/rate).
std::vector<Beam> lidarBeams(const RigLidar& lidar, double t0);

// The beams of a scan of `count` that fire next to beams[i] (the same Avia beam's previous and
// next shots, about 0.7 deg apart; the spinner's next rings up and down and the same ring's
// previous and next columns), -1 where there is none.
std::array<long, 4> beamNeighbours(const RigLidar& lidar, std::size_t count, std::size_t i);

}  // namespace thermomap::drivers::sim
