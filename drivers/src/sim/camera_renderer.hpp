#pragma once
// Ray casting for a distorted pinhole camera: one ray per pixel centre (the exact inverse of
// CameraModel::distort, precomputed), traced per 32x32 tile against only the boxes whose
// bounding spheres reach the tile's cone. Global shutter: one pose per frame.
#include <Eigen/Geometry>
#include <vector>

#include "core/camera_model.hpp"
#include "drivers/sim/scene.hpp"
#include "sim/parallel.hpp"

namespace thermomap::drivers::sim {

class CameraRenderer {
 public:
  explicit CameraRenderer(const CameraModel& model);

  const CameraModel& model() const { return model_; }
  // Unit ray of pixel (x, y) in the camera frame.
  const Eigen::Vector3d& ray(int x, int y) const { return rays_[static_cast<std::size_t>(y * model_.width + x)]; }

  // Calls shade(x, y, hit) for every pixel, tiles in parallel; hit.valid() is false for sky.
  template <class Shade>
  void render(const Scene& scene, const Eigen::Isometry3d& T_S_C, double maxRange, Shade&& shade) const {
    const int tilesX = (model_.width + kTile - 1) / kTile;
    const int tiles = tilesX * ((model_.height + kTile - 1) / kTile);
    const Eigen::Matrix3d R = T_S_C.linear();
    const Eigen::Vector3d origin = T_S_C.translation();
    parallelFor(tiles, 4, [&](int tile) {
      std::vector<Scene::Candidate> candidates;
      const Cone& cone = cones_[static_cast<std::size_t>(tile)];
      scene.coneCandidates(origin, R * cone.axis, cone.halfAngle, candidates);
      const int x0 = (tile % tilesX) * kTile, y0 = (tile / tilesX) * kTile;
      for (int y = y0; y < std::min(y0 + kTile, model_.height); ++y)
        for (int x = x0; x < std::min(x0 + kTile, model_.width); ++x)
          shade(x, y, scene.intersectBoxes(origin, R * ray(x, y), maxRange, candidates));
    });
  }

 private:
  static constexpr int kTile = 32;
  struct Cone {
    Eigen::Vector3d axis;
    double halfAngle;
  };
  CameraModel model_;
  std::vector<Eigen::Vector3d> rays_;
  std::vector<Cone> cones_;
};

}  // namespace thermomap::drivers::sim
