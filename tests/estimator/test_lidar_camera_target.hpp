#pragma once
// Calibration targets in the simulator for the target-based baseline: the plaza or the hall with
// three 1 x 0.8 m chessboard boards (8 x 6 squares of 0.1 m, black squares heated by 12 K so that
// the thermal camera sees the pattern too) standing 3-4 m ahead of the walk's start, facing it.
// Registered as "<scene>_board" for the Simulator.
#include <string>

#include "drivers/sim/scene_registry.hpp"
#include "estimator/calib/lidar_camera_target.hpp"

namespace thermomap::test {

// The walks start at (0, y0) facing +y (plaza y0 = -8, hall y0 = -2) and move towards +x.
inline void addChessboards(drivers::sim::SceneSetup& setup, double y0) {
  using drivers::sim::Material;
  using drivers::sim::Texture;
  drivers::sim::Scene& s = setup.scene;
  // Glass texture: uniform albedo (no procedural shading), but LiDAR returns (glass = false).
  const int white = s.addMaterial({"target white", Texture::Glass, {0.85, 0.85, 0.85}, 0.95, 4.0, 0.5, false});
  const int black = s.addMaterial({"target black", Texture::Glass, {0.04, 0.04, 0.04}, 0.95, 4.0, 0.5, false});
  const estimator::ChessboardTarget t;
  struct Place {
    double x, y, z;  // board centre; the board faces -y
  };
  for (const Place& p : {Place{-1.2, y0 + 3.2, 1.3}, Place{0.7, y0 + 3.6, 1.9}, Place{2.4, y0 + 3.0, 1.1}}) {
    s.addBox(drivers::sim::makeBox({p.x - t.width / 2, p.y, p.z - t.height / 2}, {p.x + t.width / 2, p.y + 0.02, p.z + t.height / 2}, white,
              0.1, 0.0));
    for (int i = 0; i < t.cols; ++i)
      for (int j = 0; j < t.rows; ++j) {
        if ((i + j) % 2) continue;
        const double x = p.x + (i - t.cols / 2.0) * t.square, z = p.z + (j - t.rows / 2.0) * t.square;
        s.addBox(drivers::sim::makeBox({x, p.y - 0.002, z}, {x + t.square, p.y, z + t.square}, black, 0.05, 12.0));
      }
  }
  s.finalize();
}

inline std::string boardScene(const std::string& scene) {
  const std::string name = scene + "_board";
  const double y0 = scene == "hall" ? -2.0 : -8.0;
  drivers::sim::registerScene(name, [scene, y0] {
    drivers::sim::SceneSetup s = drivers::sim::buildScene(scene);
    addChessboards(s, y0);
    return s;
  });
  return name;
}

}  // namespace thermomap::test
