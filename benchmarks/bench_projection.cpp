// Points per second of the depth-buffer projection: the GPU kernel (gpu::DepthProjector) and a
// multi-threaded CPU path doing the same work (tests/reference, one thread per core), side by
// side for 1M and 4M points into 1280x1024 and 3840x2160 images.
#include <benchmark/benchmark.h>

#include <random>
#include <thread>

#include "bench_scene.hpp"
#include "bench_main.hpp"
#include "gpu/context.hpp"
#include "gpu/depth_projector.hpp"
#include "gpu/stream.hpp"
#include "reference/projection.hpp"

namespace {

using namespace thermomap;

gpu::Context& context() {
  static gpu::Context ctx;  // THERMOMAP_DEVICE selects; validation off unless THERMOMAP_VALIDATION=1
  return ctx;
}

void gpuProjection(benchmark::State& state, std::size_t n, int width, int height) {
  const CameraModel cam = bench::benchCamera(width, height);
  gpu::Context& ctx = context();
  const auto points = bench::benchPoints(n);
  gpu::Buffer<glm::vec4> gpuPoints(ctx, n, "points");
  gpuPoints.upload(points);
  gpu::DepthProjector projector(ctx, cam.width, cam.height, n);
  gpu::Stream stream(ctx);
  const gpu::GpuCamera g = gpu::toGpuCamera(cam, Eigen::Isometry3d::Identity());
  double gpuMs = 0;
  for (auto _ : state) {
    stream.begin();
    projector.record(stream, gpuPoints, n, g);
    stream.run();
    gpuMs += stream.stageTimes().at(0).gpuMs;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["gpu_ms"] = gpuMs / static_cast<double>(state.iterations());
  state.counters["projected"] = projector.counts().projected;
  state.SetLabel(ctx.device().name + (projector.path() == gpu::DepthProjector::AtomicPath::Int64 ? ", int64 atomics"
                                                                                                  : ", 32-bit two-pass"));
}

void cpuProjection(benchmark::State& state, std::size_t n, int width, int height) {
  const CameraModel cam = bench::benchCamera(width, height);
  const auto points = bench::benchPoints(n);
  const gpu::GpuCamera g = gpu::toGpuCamera(cam, Eigen::Isometry3d::Identity());
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::uint64_t> depth;
  std::vector<glm::vec2> pixels;
  gpu::ProjectionCounts counts;
  for (auto _ : state) {
    reference::projectDepthInto(points, g, threads, depth, pixels, counts);
    benchmark::DoNotOptimize(depth.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["projected"] = counts.projected;
  state.SetLabel(std::to_string(threads) + " CPU threads");
}

}  // namespace

// Registered size by size, GPU row then CPU row, so the two paths print side by side.
int main(int argc, char** argv) {
  for (std::size_t n : {std::size_t(1) << 20, std::size_t(4) << 20})
    for (auto [w, h] : {std::pair{1280, 1024}, {3840, 2160}}) {
      const std::string size = std::to_string(n >> 20) + "M/" + std::to_string(w) + "x" + std::to_string(h);
      using Fn = void (*)(benchmark::State&, std::size_t, int, int);
      for (auto [path, fn] : {std::pair<const char*, Fn>{"gpu", gpuProjection}, {"cpu", cpuProjection}})
        benchmark::RegisterBenchmark(("projection/" + size + "/" + path).c_str(), fn, n, w, h)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    }
  return thermomap::bench::runRegisteredBenchmarks(argc, argv);
}
