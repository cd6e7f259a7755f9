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
}

}  // namespace thermomap::drivers::sim
