#pragma once
// Host mirrors of the structs shaders read (std430 layout; sizes and offsets are asserted).
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>

#include "core/camera_model.hpp"

namespace thermomap::gpu {

// shaders/camera.glsl: GpuCamera
struct GpuCamera {
  glm::mat4 T_C_W;         // world -> camera, column-major
  glm::vec4 focal_centre;  // fx fy cx cy
  glm::vec4 radial;        // k1 k2 k3 max normalised radius^2
  glm::vec4 tangential;    // p1 p2 near far
  glm::uvec4 size;         // width height - -
};
static_assert(sizeof(GpuCamera) == 128);
static_assert(offsetof(GpuCamera, focal_centre) == 64);
static_assert(offsetof(GpuCamera, radial) == 80);
static_assert(offsetof(GpuCamera, tangential) == 96);
static_assert(offsetof(GpuCamera, size) == 112);

// Camera z outside [near, far] is dropped.
GpuCamera toGpuCamera(const CameraModel& camera, const Eigen::Isometry3d& T_C_W, float near = 0.05f,
                      float far = 1000.0f);

// shaders/moments.glsl: Moments
struct GpuMoments {
  std::uint32_t n;
  float mean;
  float m2;
  float min;
  float max;
};
static_assert(sizeof(GpuMoments) == 20);
static_assert(offsetof(GpuMoments, m2) == 8);

// One pixel of a depth buffer: the nearest point's depth and index, packed so that a 64-bit
// little-endian atomicMin of (depth bits << 32 | index) keeps the nearest (then lowest index).
struct DepthIndex {
  std::uint32_t index;
  float depth;
  bool empty() const;  // no point landed here (all bits set)
};
static_assert(sizeof(DepthIndex) == 8);
inline constexpr std::uint32_t kEmptyDepthWord = 0xffffffffu;

}  // namespace thermomap::gpu
