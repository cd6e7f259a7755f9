// Projects a synthetic wall of points into a camera on the GPU and prints what the depth buffer
// kept: the smallest use of gpu::Context, Buffer, Stream and DepthProjector.
#include <cstdio>

#include "gpu/context.hpp"
#include "gpu/depth_projector.hpp"
#include "gpu/stream.hpp"

int main() {
  using namespace thermomap;
  gpu::Context context;  // THERMOMAP_DEVICE / THERMOMAP_VALIDATION from the environment
  CameraModel camera{640, 480, 500, 500, 319.5, 239.5, -0.1, 0.01, 0, 0, 0};

  // A 4 m x 3 m wall 5 m in front of the camera, and a 1 m square 2 m in front of it.
  std::vector<glm::vec4> points;
  for (int i = 0; i < 400; ++i)
    for (int j = 0; j < 300; ++j) points.emplace_back(-2.0f + float(i) * 0.01f, -1.5f + float(j) * 0.01f, 5.0f, 1.0f);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) points.emplace_back(-0.5f + float(i) * 0.01f, -0.5f + float(j) * 0.01f, 2.0f, 1.0f);

  gpu::Buffer<glm::vec4> gpuPoints(context, points.size(), "points");
  gpuPoints.upload(points);
  gpu::DepthProjector projector(context, camera.width, camera.height, points.size());
  gpu::Stream stream(context);
  stream.begin();
  projector.record(stream, gpuPoints, points.size(), gpu::toGpuCamera(camera, Eigen::Isometry3d::Identity()));
  stream.run();

  const auto counts = projector.counts();
  const auto depth = projector.depthBuffer();
  const auto& centre = depth[240 * 640 + 320];
  std::printf("device %s: %u of %zu points projected, %u outside; centre pixel depth %.2f m (point %u)\n",
              context.device().name.c_str(), counts.projected, points.size(), counts.outside, double(centre.depth),
              centre.index);
  for (const auto& t : stream.stageTimes()) std::printf("  %s: %.3f ms GPU\n", t.name.c_str(), t.gpuMs);
  return 0;
}
