// Validation of the targetless LiDAR-camera calibration on the simulator (true rig known): for
// each scene and camera, two camera frames with LiDAR scans accumulated +-0.5 s around them
// (moved into the LiDAR frame at the image time with the true trajectory), calibrated from
// initial errors of 3 deg and 10 cm in random directions (3 seeds). Prints one table row per
// method x scene x camera x seed: rotation error (deg), camera-centre error (cm), mean residual
// (px), edge matches, observability, time (s). Then Google Benchmark times one calibration.
// The target-based baseline (a chessboard placed in the scene) is not built yet.
#include <chrono>
#include <cstdio>

#include "bench_main.hpp"
#include "estimator/test_lidar_camera_views.hpp"

namespace thermomap::bench {
namespace {

using drivers::sim::Sensor;

struct Case {
  std::vector<estimator::LidarCameraView> views;
  RigCamera camera;
};

Case makeCase(const drivers::sim::Simulator& sim, Sensor camera) {
  Case c;
  c.camera = camera == Sensor::Rgb ? sim.rig().rgb : sim.rig().thermal;
  for (int frame : {10, 50}) c.views.push_back(test::simulatedView(sim, camera, frame, 0.5));
  return c;
}

drivers::sim::SimOptions options(const std::string& scene) {
  drivers::sim::SimOptions o;
  o.scene = scene;
  o.duration = 6;
  return o;
}

void printTable() {
  std::printf("%-11s %-6s %-8s %4s %10s %9s %12s %8s %10s %7s\n", "method", "scene", "camera", "seed", "rot_deg",
              "trans_cm", "residual_px", "matches", "observable", "time_s");
  for (const std::string scene : {"plaza", "hall"}) {
    const drivers::sim::Simulator sim(options(scene));
    for (Sensor camera : {Sensor::Rgb, Sensor::Thermal}) {
      const Case c = makeCase(sim, camera);
      estimator::LidarCameraOptions o;
      o.thermal = camera == Sensor::Thermal;
      for (unsigned seed : {1u, 2u, 3u}) {
        const Eigen::Isometry3d init = test::perturbed(c.camera.T_cam_L, 3.0, 0.10, seed);
        const auto t0 = std::chrono::steady_clock::now();
        const estimator::LidarCameraResult r = estimator::calibrateLidarCamera(c.views, c.camera.model, init, o);
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("%-11s %-6s %-8s %4u %10.3f %9.2f %12.3f %8d %10s %7.2f\n", "targetless", scene.c_str(),
                    camera == Sensor::Rgb ? "visible" : "thermal", seed,
                    test::rotationErrorDeg(r.T_camera_lidar, c.camera.T_cam_L),
                    100 * test::translationError(r.T_camera_lidar, c.camera.T_cam_L), r.meanResidualPx, r.matches,
                    r.observable ? "yes" : "no", secs);
      }
    }
  }
  std::fflush(stdout);
}

void BM_TargetlessPlazaVisible(benchmark::State& state) {
  static const drivers::sim::Simulator sim(options("plaza"));
  static const Case c = makeCase(sim, Sensor::Rgb);
  const Eigen::Isometry3d init = test::perturbed(c.camera.T_cam_L, 3.0, 0.10, 1);
  for (auto _ : state) benchmark::DoNotOptimize(estimator::calibrateLidarCamera(c.views, c.camera.model, init, {}));
}
BENCHMARK(BM_TargetlessPlazaVisible)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace thermomap::bench

int main(int argc, char** argv) {
  thermomap::bench::printTable();
  return thermomap::bench::runRegisteredBenchmarks(argc, argv);
}
