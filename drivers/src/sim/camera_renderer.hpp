#pragma once
// Ray casting for a distorted pinhole camera: one ray per pixel centre (the exact inverse of
// CameraModel::distort, precomputed), traced through the scene's Embree geometry in 32x32 tiles
// (neighbouring rays share the traversal's cache). Global shutter: one pose per frame.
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
      const int x0 = (tile % tilesX) * kTile, y0 = (tile / tilesX) * kTile;
      Eigen::Vector3d dirs[kPacket];
      Hit hits[kPacket];
      for (int y = y0; y < std::min(y0 + kTile, model_.height); ++y)
        for (int xs = x0; xs < std::min(x0 + kTile, model_.width); xs += kPacket) {
          const int n = std::min(kPacket, std::min(x0 + kTile, model_.width) - xs);
          for (int i = 0; i < n; ++i) dirs[i] = R * ray(xs + i, y);
          scene.intersect16(origin, dirs, n, maxRange, hits);
          for (int i = 0; i < n; ++i) shade(xs + i, y, hits[i]);
        }
    });
  }

 private:
  static constexpr int kTile = 32;
  static constexpr int kPacket = 16;  // rays per Embree packet: a row segment of a tile
  CameraModel model_;
  std::vector<Eigen::Vector3d> rays_;
};

}  // namespace thermomap::drivers::sim
