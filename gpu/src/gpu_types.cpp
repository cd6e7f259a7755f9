#include "gpu/gpu_types.hpp"

#include <bit>

namespace thermomap::gpu {

GpuCamera toGpuCamera(const CameraModel& camera, const Eigen::Isometry3d& T_C_W, float near, float far) {
  camera.validate();
  GpuCamera g{};
  const Eigen::Matrix4f m = T_C_W.matrix().cast<float>();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) g.T_C_W[c][r] = m(r, c);
  g.focal_centre = {static_cast<float>(camera.fx), static_cast<float>(camera.fy), static_cast<float>(camera.cx),
                    static_cast<float>(camera.cy)};
  g.radial = {static_cast<float>(camera.k1), static_cast<float>(camera.k2), static_cast<float>(camera.k3),
              static_cast<float>(camera.maxNormalizedRadius2())};
  g.tangential = {static_cast<float>(camera.p1), static_cast<float>(camera.p2), near, far};
  g.size = {static_cast<std::uint32_t>(camera.width), static_cast<std::uint32_t>(camera.height), 0u, 0u};
  return g;
}

bool DepthIndex::empty() const { return std::bit_cast<std::uint32_t>(depth) == kEmptyDepthWord; }

}  // namespace thermomap::gpu
