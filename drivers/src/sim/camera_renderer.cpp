#include "sim/camera_renderer.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace thermomap::drivers::sim {

CameraRenderer::CameraRenderer(const CameraModel& model) : model_(model) {
  model_.validate();
  rays_.resize(static_cast<std::size_t>(model_.width) * static_cast<std::size_t>(model_.height));
  for (int y = 0; y < model_.height; ++y)
    for (int x = 0; x < model_.width; ++x) {
      const Eigen::Vector2d target((x - model_.cx) / model_.fx, (y - model_.cy) / model_.fy);
      // Newton on distort(xn) = target, numeric Jacobian; converges in a few steps for lenses
      // whose distortion is monotonic over the image.
      Eigen::Vector2d xn = target;
      for (int it = 0; it < 20; ++it) {
        const Eigen::Vector2d err = model_.distort(xn) - target;
        if (err.norm() < 1e-14) break;
        const double h = 1e-7;
        Eigen::Matrix2d J;
        J.col(0) = (model_.distort(xn + Eigen::Vector2d(h, 0)) - model_.distort(xn)) / h;
        J.col(1) = (model_.distort(xn + Eigen::Vector2d(0, h)) - model_.distort(xn)) / h;
        xn -= J.inverse() * err;
      }
      if ((model_.distort(xn) - target).norm() > 1e-9)
        throw InputError("camera model: distortion is not invertible at pixel (" + std::to_string(x) + ", " +
                         std::to_string(y) + ")");
      rays_[static_cast<std::size_t>(y * model_.width + x)] = Eigen::Vector3d(xn.x(), xn.y(), 1.0).normalized();
    }
  const int tilesX = (model_.width + kTile - 1) / kTile, tilesY = (model_.height + kTile - 1) / kTile;
  for (int ty = 0; ty < tilesY; ++ty)
    for (int tx = 0; tx < tilesX; ++tx) {
      const int x0 = tx * kTile, y0 = ty * kTile;
      const int x1 = std::min(x0 + kTile, model_.width) - 1, y1 = std::min(y0 + kTile, model_.height) - 1;
      Eigen::Vector3d axis = (ray(x0, y0) + ray(x1, y0) + ray(x0, y1) + ray(x1, y1)).normalized();
      double half = 0;
      // The tile border (sampled every 4 pixels) bounds the tile's rays.
      for (int x = x0; x <= x1; x += 4)
        for (int y : {y0, y1}) half = std::max(half, std::acos(std::min(1.0, axis.dot(ray(x, y)))));
      for (int y = y0; y <= y1; y += 4)
        for (int x : {x0, x1}) half = std::max(half, std::acos(std::min(1.0, axis.dot(ray(x, y)))));
      half = std::max(half, std::acos(std::min(1.0, axis.dot(ray(x1, y1)))));
      cones_.push_back({axis, half * 1.05 + 2.0 / model_.fx});
    }
}

}  // namespace thermomap::drivers::sim
