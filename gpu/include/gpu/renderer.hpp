#pragma once
// Off-screen point splatting in compute: each point covers a disc whose radius follows its
// distance (perspective) or is fixed (orthographic); per pixel a 64-bit atomicMin of
// (depth bits << 32 | RGBA8) keeps the nearest colour (ties: the lowest colour word), or a 32-bit
// two-pass fallback (nearest depth, then lowest colour at that depth) with the same result. A
// resolve pass fills the background and, optionally, darkens depth edges (eye-dome lighting).
// Points outside any section plane (n . p + d < 0) are clipped.
#include <Eigen/Geometry>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <vector>

#include "gpu/buffer.hpp"

namespace thermomap::gpu {

class Context;
class Stream;

struct RenderView {
  Eigen::Isometry3d T_V_W = Eigen::Isometry3d::Identity();  // world -> view (x right, y down, z forward)
  bool orthographic = false;
  double focal = 1000;  // pixels (perspective) or pixels per metre (orthographic)
  int width = 1920, height = 1080;
  std::vector<Eigen::Vector4d> sections;  // up to 4 planes (nx ny nz d); keep n . p + d >= 0
  double splatSize = 0.05;                // metres
  int maxSplatRadius = 6;                 // pixels
  std::uint32_t background = 0xff202020u; // RGBA8, R in the low byte
  float edl = 0.0f;                       // eye-dome lighting strength; 0 = off

  // A view from eye towards target, `up` roughly up; perspective with a vertical field of view
  // in degrees, or orthographic showing `orthoHeight` metres vertically.
  static RenderView lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
                           int width, int height, double fovYDegrees, bool orthographic = false,
                           double orthoHeight = 10.0);
};

// Colour as the w component of a point: glm::uintBitsToFloat(rgba) keeps the bits.
float packColour(std::uint32_t rgba);

class SplatRenderer {
 public:
  enum class AtomicPath { Auto, Int64, TwoPass32 };
  SplatRenderer(Context& context, int width, int height, AtomicPath path = AtomicPath::Auto);
  ~SplatRenderer();
  AtomicPath path() const;

  // Stages "splat" and "resolve"; the image (RGBA8 rows) is imageGpu() after the stream ran.
  void record(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count, const RenderView& view);
  std::vector<std::uint32_t> image() const;
  const Buffer<std::uint32_t>& imageGpu() const;
  // Uploads, renders and downloads in one go.
  std::vector<std::uint32_t> render(const std::vector<glm::vec4>& points, const RenderView& view);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::gpu
