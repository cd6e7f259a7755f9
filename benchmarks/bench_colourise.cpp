// Points per second of projective colourisation with voxel accumulation: the GPU path
// (gpu::Colouriser: depth pass + visibility + sampling + GpuVoxelMap atomics, one submission)
// and a multi-threaded CPU implementation of the same algorithm (reference::ThreadedVoxelTable,
// one thread per core), side by side, for 1M and 4M points into 1280x1024 and 3840x2160 images.
// Points fill the camera frustum at 1-40 m, so nearly every point has its own 5 cm voxel: maps
// of about 1M and 4M voxels. Counters: process_cpu_ms (CPU time of all threads per frame, the
// steadier figure on a shared machine), GPU ms of the depth pass and the window passes, and the
// map's memory: bytes_per_slot = all its GPU buffers / capacity, bytes_per_voxel = the same /
// voxels held (the table is sized so that a whole frame of new voxels stays under maxLoad).
// gpuMapCentres / cpuMapCentres: the map's centroid pass with normals (GpuVoxelMap::recordCentres)
// against its CPU reference, over the voxels of a walled square; gpuMapPass: the mapper's deferred
// map pass over the same square, stage by stage.
#include <benchmark/benchmark.h>

#include <bit>
#include <ctime>
#include <map>
#include <memory>
#include <random>
#include <thread>

#include "gpu/colouriser.hpp"
#include "bench_scene.hpp"
#include "gpu/context.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_deblur.hpp"
#include "gpu/voxel_map.hpp"
#include "reference/voxel_map.hpp"
#include "reference/voxel_map_threaded.hpp"

namespace {

using namespace thermomap;

struct Images {
  std::vector<std::uint32_t> rgb, label;
  std::vector<float> temperature;
};

Images makeImages(int width, int height) {
  std::mt19937 rng(2);
  Images im;
  const std::size_t n = std::size_t(width) * height;
  im.rgb.resize(n);
  im.temperature.resize(n);
  im.label.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    im.rgb[i] = static_cast<std::uint32_t>(rng());
    im.temperature[i] = 20.0f + float(rng() % 4000) * 0.01f;
    im.label[i] = (rng() % 10) == 0;
  }
  return im;
}

// CPU time of the whole process (every driver and worker thread), ms: on a shared machine a
// steadier measure of the work than wall time; with two idle cores, wall time is about half.
double processCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

gpu::Context& context() {
  static gpu::Context ctx;
  return ctx;
}

std::size_t capacityFor(std::size_t n) { return std::bit_ceil(std::size_t(double(2 * n) / 0.75)); }

// How the camera's images come: RGBA8 words; the mapper's RGB call (a raw rgb8 frame, decoded
// where points sample it); its thermal call (a scan whose geometry is in the map already: no
// geometry, the thermal deblur kernel of the simulated rig's 0.7 px blur around each sample).
enum class Frame { Rgba8, RawRgb8, Thermal };

void gpuColourise(benchmark::State& state, std::size_t n, int width, int height, Frame frame = Frame::Rgba8) {
  const CameraModel cam = bench::benchCamera(width, height);
  gpu::Context& ctx = context();
  const auto points = bench::benchPoints(n);
  const Images im = makeImages(width, height);
  gpu::Buffer<glm::vec4> gpuPoints(ctx, n, "points");
  gpuPoints.upload(points);
  gpu::Buffer<std::uint32_t> rgb(ctx, im.rgb.size(), "rgb"), label(ctx, im.label.size(), "label");
  gpu::Buffer<float> temperature(ctx, im.temperature.size(), "temperature");
  rgb.upload(im.rgb);  // as rgb8 bytes: the first 3 / 4 of the random words
  label.upload(im.label);
  temperature.upload(im.temperature);
  gpu::VoxelMapConfig cfg;
  cfg.initialCapacity = capacityFor(n);
  gpu::GpuVoxelMap map(ctx, cfg);
  gpu::Colouriser colouriser(ctx, cam, n);
  gpu::Stream stream(ctx);
  gpu::ColouriseSettings st;
  gpu::ColouriseImages images{&rgb, &temperature, &label};
  if (frame == Frame::RawRgb8) images.rgbRaw = gpu::ColouriseImages::Raw{PixelFormat::Rgb8, std::size_t(width) * 3};
  if (frame == Frame::Thermal) {
    images.rgb = nullptr;
    st.temperatureKernel = gpu::thermalDeblurKernel(0.7, 8);
    st.insertGeometry = false;
    stream.begin();
    map.recordInsert(stream, gpuPoints, n, 0);
    stream.run();
    map.sync();
  }
  double gpuMs = 0;
  std::map<std::string, double> stageMs;
  const double cpu0 = processCpuMs();
  for (auto _ : state) {
    stream.begin();
    colouriser.record(stream, map, gpuPoints, n, Eigen::Isometry3d::Identity(), images, 0, st);
    stream.run();
    map.sync();
    for (const auto& s : stream.stageTimes()) {
      gpuMs += s.gpuMs;
      stageMs[s.name] += s.gpuMs;
    }
  }
  for (const auto& [name, ms] : stageMs) state.counters[name + " ms"] = ms / static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["process_cpu_ms"] = (processCpuMs() - cpu0) / static_cast<double>(state.iterations());
  state.counters["gpu_ms"] = gpuMs / static_cast<double>(state.iterations());
  state.counters["depth_pass_ms"] = stageMs["project"] / static_cast<double>(state.iterations());
  state.counters["window_ms"] = stageMs["depth window"] / static_cast<double>(state.iterations());
  state.counters["voxels"] = double(map.size());
  state.counters["visible"] = double(map.counters().visible) / double(state.iterations());
  // Honest memory: every GPU buffer of the table, per slot and per voxel held.
  state.counters["bytes_per_slot"] = double(map.gpuBytes()) / double(map.capacity());
  state.counters["bytes_per_voxel"] = double(map.gpuBytes()) / double(std::max<std::size_t>(map.size(), 1));
  state.counters["slots"] = double(map.capacity());
  state.SetLabel(ctx.device().name + (map.int64Path() ? ", int64 atomics" : ", 32-bit fallback"));
}

void cpuColourise(benchmark::State& state, std::size_t n, int width, int height) {
  const CameraModel cam = bench::benchCamera(width, height);
  const auto points = bench::benchPoints(n);
  const Images im = makeImages(width, height);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  reference::ThreadedVoxelTable table(capacityFor(n), 0.05f);
  const gpu::GpuCamera g = gpu::toGpuCamera(cam, Eigen::Isometry3d::Identity(), 0.01f, 200.0f);
  gpu::ColouriseSettings st;
  const double cpu0 = processCpuMs();
  for (auto _ : state) {
    table.colourise(points, g, {&im.rgb, &im.temperature, &im.label}, 0, st, threads);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["process_cpu_ms"] = (processCpuMs() - cpu0) / static_cast<double>(state.iterations());
  state.counters["voxels"] = double(table.size());
  state.SetLabel(std::to_string(threads) + " CPU threads");
}

// A walled square, 30 m a side and 4 m high, sampled every 2.5 cm: about 0.55M surface voxels of
// 5 cm, each with a plane of neighbours (the map's centroid pass with normals).
std::vector<glm::vec4> roomPoints() {
  std::vector<glm::vec4> points;
  const float step = 0.025f, side = 30.0f, height = 4.0f;
  for (float x = 0; x < side; x += step)
    for (float y = 0; y < side; y += step) points.push_back({x - 15.0f, y - 15.0f, -1.5f, 1.0f});
  for (float t = 0; t < side; t += step)
    for (float z = 0; z < height; z += step) {
      points.push_back({t - 15.0f, -15.0f, z - 1.5f, 1.0f});
      points.push_back({t - 15.0f, 14.99f, z - 1.5f, 1.0f});
      points.push_back({-15.0f, t - 15.0f, z - 1.5f, 1.0f});
      points.push_back({14.99f, t - 15.0f, z - 1.5f, 1.0f});
    }
  return points;
}

// The room's points (about 4 a voxel) in a map sized for its voxels.
std::unique_ptr<gpu::GpuVoxelMap> roomMap(gpu::Context& ctx, gpu::Stream& stream) {
  const auto points = roomPoints();
  gpu::VoxelMapConfig cfg;
  cfg.initialCapacity = capacityFor(points.size() / 4);
  auto map = std::make_unique<gpu::GpuVoxelMap>(ctx, cfg);
  gpu::Buffer<glm::vec4> gpuPoints(ctx, points.size(), "points");
  gpuPoints.upload(points);
  stream.begin();
  map->recordInsert(stream, gpuPoints, points.size(), 0);
  stream.run();
  map->sync();
  return map;
}

// The map's centroids with their normals (GpuVoxelMap::recordCentres, every voxel, Required) and
// the CPU reference of the same (reference::voxelCentres on the downloaded voxels, one thread).
void gpuMapCentres(benchmark::State& state) {
  gpu::Context& ctx = context();
  gpu::Stream stream(ctx);
  const auto room = roomMap(ctx, stream);
  gpu::GpuVoxelMap& map = *room;
  gpu::Buffer<glm::vec4> out(ctx, map.size(), "centres");
  double gpuMs = 0, normalsMs = 0;
  for (auto _ : state) {
    stream.begin();
    map.recordCentres(stream, out, {}, gpu::GpuVoxelMap::CentreFilter::All, gpu::GpuVoxelMap::CentreNormals::Required);
    stream.run();
    for (const auto& s : stream.stageTimes()) {
      gpuMs += s.gpuMs;
      if (s.name == "voxel normals") normalsMs += s.gpuMs;
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * map.size()));
  state.counters["gpu_ms"] = gpuMs / static_cast<double>(state.iterations());
  state.counters["normals_ms"] = normalsMs / static_cast<double>(state.iterations());
  state.counters["voxels"] = double(map.size());
  state.counters["with_normal"] = double(map.centreCount());
  state.SetLabel(ctx.device().name);
}

// The mapper's deferred map pass (host/src/pipeline/mapping_pipeline.cpp) over the room from its
// middle, a 1280x1024 camera looking along +x and a little down: the centroids in the camera's
// cone (recordCentres, Deferred), its depth pass and list of what it sees (recordVisible), their
// normals (recordDeferredNormals) and the samples of RGB and temperature (record), per stage.
void gpuMapPass(benchmark::State& state) {
  gpu::Context& ctx = context();
  gpu::Stream stream(ctx);
  const auto room = roomMap(ctx, stream);
  gpu::GpuVoxelMap& map = *room;
  const int width = 1280, height = 1024;
  const CameraModel cam = bench::benchCamera(width, height);
  const Images im = makeImages(width, height);
  gpu::Buffer<std::uint32_t> rgb(ctx, im.rgb.size(), "rgb");
  gpu::Buffer<float> temperature(ctx, im.temperature.size(), "temperature");
  rgb.upload(im.rgb);
  temperature.upload(im.temperature);
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = Eigen::Vector3d(1.0, 0.0, -0.2).normalized(), x(0.0, -1.0, 0.0);
  T_W_C.linear().col(0) = x;
  T_W_C.linear().col(1) = z.cross(x);
  T_W_C.linear().col(2) = z;
  gpu::ViewCone cone;
  cone.axis = z;
  cone.halfAngleRad = std::atan(std::hypot(width / 2.0, height / 2.0) / cam.fx) + 5 * M_PI / 180;
  gpu::ColouriseSettings st;
  st.insertGeometry = false;
  st.depthTolerance = 0.005f;
  st.maxIncidenceDeg = 45.0f;
  st.requireNormal = st.reuseDepthPass = true;
  gpu::Buffer<glm::vec4> out(ctx, map.size(), "centres");
  gpu::Colouriser colouriser(ctx, cam, map.size());
  const gpu::ColouriseImages images{&rgb, &temperature, nullptr};
  std::map<std::string, double> stageMs;
  double centres = 0;
  const gpu::VoxelMapCounters before = map.counters();
  for (auto _ : state) {
    stream.begin();
    map.recordCentres(stream, out, cone, gpu::GpuVoxelMap::CentreFilter::All, gpu::GpuVoxelMap::CentreNormals::Deferred);
    stream.run();
    const std::size_t n = map.centreCount();
    centres += double(n);
    for (const auto& s : stream.stageTimes()) stageMs[s.name] += s.gpuMs;
    stream.begin();
    colouriser.recordVisible(stream, map, out, n, T_W_C, st);
    map.recordDeferredNormals(stream, out, n);
    colouriser.record(stream, map, out, n, T_W_C, images, 0, st);
    stream.run();
    map.sync();
    for (const auto& s : stream.stageTimes()) stageMs[s.name] += s.gpuMs;
  }
  const double it = static_cast<double>(state.iterations());
  const gpu::VoxelMapCounters after = map.counters();
  state.SetItemsProcessed(static_cast<std::int64_t>(centres));
  for (const auto& [name, ms] : stageMs) state.counters[name + " ms"] = ms / it;
  state.counters["in_cone"] = centres / it;
  state.counters["visible"] = double(after.visible - before.visible) / it;
  state.counters["oblique"] = double(after.oblique - before.oblique) / it;
  state.SetLabel(ctx.device().name);
}

void cpuMapCentres(benchmark::State& state) {
  gpu::Context& ctx = context();
  gpu::Stream stream(ctx);
  const auto map = roomMap(ctx, stream);
  const std::vector<gpu::VoxelRecord> voxels = map->download();
  std::size_t n = 0;
  for (auto _ : state) n = reference::voxelCentres(voxels, map->config().voxelSize, true).size();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * voxels.size()));
  state.counters["voxels"] = double(voxels.size());
  state.counters["centres"] = double(n);
  state.SetLabel("1 CPU thread");
}

}  // namespace

BENCHMARK(gpuMapCentres)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(cpuMapCentres)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(gpuMapPass)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);
BENCHMARK_CAPTURE(gpuColourise, 24k_1280x1024, 24'000, 1280, 1024)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(60);
BENCHMARK_CAPTURE(gpuColourise, 24k_1280x1024_raw_rgb8, 24'000, 1280, 1024, Frame::RawRgb8)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(60);
BENCHMARK_CAPTURE(gpuColourise, 24k_640x512_thermal, 24'000, 640, 512, Frame::Thermal)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(60);
BENCHMARK_CAPTURE(gpuColourise, 1M_1280x1024, 1'000'000, 1280, 1024)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(cpuColourise, 1M_1280x1024, 1'000'000, 1280, 1024)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(gpuColourise, 1M_3840x2160, 1'000'000, 3840, 2160)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(cpuColourise, 1M_3840x2160, 1'000'000, 3840, 2160)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(gpuColourise, 4M_1280x1024, 4'000'000, 1280, 1024)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_CAPTURE(cpuColourise, 4M_1280x1024, 4'000'000, 1280, 1024)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_CAPTURE(gpuColourise, 4M_3840x2160, 4'000'000, 3840, 2160)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_CAPTURE(cpuColourise, 4M_3840x2160, 4'000'000, 3840, 2160)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

BENCHMARK_MAIN();
