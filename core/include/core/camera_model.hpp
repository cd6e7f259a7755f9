#pragma once
// Pinhole camera with OpenCV's radial-tangential distortion (k1 k2 p1 p2 k3) and OpenCV's
// pixel convention (the centre of the top-left pixel is (0,0)); cv::projectPoints is the
// reference. One type serves RGB and thermal cameras.
#include <Eigen/Core>
#include <optional>

namespace thermomap {

struct CameraModel {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  // Throws InputError naming the field when the model is unusable (zero size, focal <= 0, ...).
  void validate() const;

  // Normalised image-plane point (x/z, y/z) -> distorted normalised point.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // Camera-frame point -> pixel (no visibility checks). z must be non-zero.
  Eigen::Vector2d project(const Eigen::Vector3d& p_C) const;

  // The polynomial distortion folds back on itself far outside the field of view, so points
  // there would land inside the image. Projection rejects normalised radii^2 above this value:
  // the radius whose distorted image covers the image diagonal with a 10% margin, capped where
  // r * (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing.
  double maxNormalizedRadius2() const;
};

}  // namespace thermomap
