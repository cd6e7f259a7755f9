// Validation of the LiDAR-camera calibration on the simulator (true rig known). Targetless: eight
// camera frames spread over one loop of the walk (t = 1, 7, 12, ..., 37 s: views from different
// places, so near and far edges pin the translation) with LiDAR scans accumulated +-0.5 s around
// each (moved into the LiDAR frame at the image time with the true trajectory). Target-based baseline: the same
// scene with three chessboard boards 3-4 m ahead (tests/estimator/test_lidar_camera_target.hpp),
// three frames. Both from initial errors of 3 deg and 10 cm in random directions (3 seeds).
// Prints one row per method x scene x camera x seed: rotation error (deg), camera-centre error
// (cm), residual (px: targetless mean point-to-line distance, target-based corner RMS), matches
// (edge matches or board corners), time (s); then a summary (worst of the seeds). Then Google
// Benchmark times one calibration of each kind.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "bench_main.hpp"
#include "estimator/test_lidar_camera_target.hpp"
#include "estimator/test_lidar_camera_views.hpp"

namespace thermomap::bench {
namespace {

using drivers::sim::Sensor;

struct Case {
  std::vector<estimator::LidarCameraView> views;
  RigCamera camera;
};

Case makeCase(const drivers::sim::Simulator& sim, Sensor camera, const std::vector<int>& frames) {
  Case c;
  c.camera = camera == Sensor::Rgb ? sim.rig().rgb : sim.rig().thermal;
  for (int frame : frames) c.views.push_back(test::simulatedView(sim, camera, frame, 0.5));
  return c;
}

drivers::sim::SimOptions options(const std::string& scene, double duration = 6) {
  drivers::sim::SimOptions o;
  o.scene = scene;
  o.duration = duration;
  return o;
}

// One walk loop takes about 40 s; frames every 5 s from the static start on.
const std::vector<int> kTargetlessFrames{10, 70, 120, 170, 220, 270, 320, 370};
constexpr double kTargetlessDuration = 40;

struct Row {
  double rot = 0, trans = 0, residual = 0, secs = 0;
  int matches = 0;
};

void printTable() {
  std::printf("%-12s %-6s %-8s %4s %8s %9s %12s %8s %7s\n", "method", "scene", "camera", "seed", "rot_deg", "trans_cm",
              "residual_px", "matches", "time_s");
  struct Summary {
    std::string what;
    Row worst;
  };
  std::vector<Summary> summary;
  for (const std::string scene : {"plaza", "hall"}) {
    for (const bool target : {false, true}) {
      const drivers::sim::Simulator sim(target ? options(test::boardScene(scene)) : options(scene, kTargetlessDuration));
      for (Sensor camera : {Sensor::Rgb, Sensor::Thermal}) {
        const bool thermal = camera == Sensor::Thermal;
        const Case c = makeCase(sim, camera, target ? std::vector<int>{10, 30, 50} : kTargetlessFrames);
        estimator::LidarCameraOptions o;
        o.thermal = thermal;
        Row worst;
        for (unsigned seed : {1u, 2u, 3u}) {
          const Eigen::Isometry3d init = test::perturbed(c.camera.T_cam_L, 3.0, 0.10, seed);
          const auto t0 = std::chrono::steady_clock::now();
          Row r;
          Eigen::Isometry3d T = init;
          if (target) {
            const auto res = estimator::calibrateLidarCameraTarget(c.views, c.camera.model, init, {}, thermal);
            T = res.T_camera_lidar;
            r.residual = res.rmsPx;
            r.matches = res.corners;
          } else {
            const auto res = estimator::calibrateLidarCamera(c.views, c.camera.model, init, o);
            T = res.T_camera_lidar;
            r.residual = res.meanResidualPx;
            r.matches = res.matches;
          }
          r.secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          r.rot = test::rotationErrorDeg(T, c.camera.T_cam_L);
          r.trans = 100 * test::translationError(T, c.camera.T_cam_L);
          std::printf("%-12s %-6s %-8s %4u %8.3f %9.2f %12.3f %8d %7.2f\n", target ? "target" : "targetless",
                      scene.c_str(), thermal ? "thermal" : "visible", seed, r.rot, r.trans, r.residual, r.matches, r.secs);
          std::fflush(stdout);
          worst.rot = std::max(worst.rot, r.rot);
          worst.trans = std::max(worst.trans, r.trans);
          worst.residual = std::max(worst.residual, r.residual);
          worst.secs = std::max(worst.secs, r.secs);
        }
        summary.push_back({std::string(target ? "target-based" : "targetless") + " | " + scene + " | " +
                               (thermal ? "thermal" : "visible"),
                           worst});
      }
    }
  }
  std::printf("\n| method | scene | camera | rotation error, deg | translation error, cm | residual, px | time, s |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& s : summary)
    std::printf("| %s | %.3f | %.2f | %.2f | %.1f |\n", s.what.c_str(), s.worst.rot, s.worst.trans, s.worst.residual,
                s.worst.secs);
  std::printf("(worst of 3 seeds; residual: targetless mean point-to-line px, target-based corner RMS px)\n\n");
  std::fflush(stdout);
}

void BM_TargetlessPlazaVisible(benchmark::State& state) {
  static const drivers::sim::Simulator sim(options("plaza", kTargetlessDuration));
  static const Case c = makeCase(sim, Sensor::Rgb, kTargetlessFrames);
  const Eigen::Isometry3d init = test::perturbed(c.camera.T_cam_L, 3.0, 0.10, 1);
  for (auto _ : state) benchmark::DoNotOptimize(estimator::calibrateLidarCamera(c.views, c.camera.model, init, {}));
}
BENCHMARK(BM_TargetlessPlazaVisible)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TargetPlazaVisible(benchmark::State& state) {
  static const drivers::sim::Simulator sim(options(test::boardScene("plaza")));
  static const Case c = makeCase(sim, Sensor::Rgb, {10, 30, 50});
  const Eigen::Isometry3d init = test::perturbed(c.camera.T_cam_L, 3.0, 0.10, 1);
  for (auto _ : state)
    benchmark::DoNotOptimize(estimator::calibrateLidarCameraTarget(c.views, c.camera.model, init, {}, false));
}
BENCHMARK(BM_TargetPlazaVisible)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace thermomap::bench

int main(int argc, char** argv) {
  thermomap::bench::printTable();
  return thermomap::bench::runRegisteredBenchmarks(argc, argv);
}
