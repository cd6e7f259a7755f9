#include "core/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace thermomap {

void CameraModel::validate() const {
  auto require = [](bool ok, const char* field, const std::string& why) {
    if (!ok) throw InputError(std::string("camera model: ") + field + " " + why);
  };
  require(width > 0, "image_width", "must be positive, got " + std::to_string(width));
  require(height > 0, "image_height", "must be positive, got " + std::to_string(height));
  require(std::isfinite(fx) && fx > 0, "fx", "must be a positive number");
  require(std::isfinite(fy) && fy > 0, "fy", "must be a positive number");
  require(std::isfinite(cx) && std::isfinite(cy), "cx/cy", "must be finite");
  for (double k : {k1, k2, p1, p2, k3})
    require(std::isfinite(k), "distortion_coefficients", "must be finite");
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& p_C) const {
  const Eigen::Vector2d d = distort({p_C.x() / p_C.z(), p_C.y() / p_C.z()});
  return {fx * d.x() + cx, fy * d.y() + cy};
}

double CameraModel::maxNormalizedRadius2() const {
  // Largest normalised radius of an image corner, measured without distortion.
  double corner = 0;
  for (double u : {-0.5, width - 0.5})
    for (double v : {-0.5, height - 0.5})
      corner = std::max(corner, std::hypot((u - cx) / fx, (v - cy) / fy));
  const double target = 1.1 * corner;
  auto distortedRadius = [&](double r) {
    const double r2 = r * r;
    return r * (1 + r2 * (k1 + r2 * (k2 + r2 * k3)));
  };
  const double step = 1e-3;
  double best = 0;
  for (double r = step; r < 10.0; r += step) {
    if (distortedRadius(r) <= distortedRadius(r - step)) break;  // folds back: stop here
    best = r;
    if (distortedRadius(r) >= target) break;
  }
  return best * best;
}

}  // namespace thermomap
