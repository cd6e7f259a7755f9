// LiDAR-inertial odometry on the simulator (noise on): milliseconds per scan (thread CPU time,
// one core) for the Avia and 32-beam models, and the 60 s accuracy figures for both scenes and
// both LiDARs next to an IMU-only dead-reckoning baseline. THERMOMAP_BENCH_LIO_LONG=1 adds a
// 10-minute run that reports the map's size (memory stays bounded).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench_main.hpp"
#include "drivers/sim/simulator.hpp"
#include "estimator/lio/odometry.hpp"
#include "core/trajectory.hpp"
#include "core/trajectory_eval.hpp"

namespace thermomap {
namespace {

using drivers::sim::Sensor;
using drivers::sim::Simulator;

drivers::sim::SimOptions options(const std::string& scene, LidarModel lidar, double duration) {
  drivers::sim::SimOptions o;
  o.scene = scene;
  o.duration = duration;
  o.rig = defaultRig(lidar);
  return o;
}

Trajectory truthOf(const Simulator& sim) {
  Trajectory truth;
  for (const ImuSample& s : sim.imu()) truth.append(s.stamp, sim.T_W_I(toSeconds(s.stamp - sim.options().startStamp)));
  return truth;
}

struct Run {
  Trajectory estimate;
  std::vector<double> ms;
  std::size_t rootVoxels = 0, storedPoints = 0, planes = 0;
};

Run runLio(const Simulator& sim, const std::function<void(int, const estimator::Odometry&)>& everyScan = {}) {
  estimator::Odometry lio(sim.rig());
  Run run;
  const std::vector<ImuSample>& imu = sim.imu();
  std::size_t next = 0;
  for (int k = 0; k < sim.frameCount(Sensor::Lidar); ++k) {
    PointCloud scan = sim.lidarScan(k);
    scan.stamp -= sim.rig().lidar.timeOffset;
    while (next < imu.size() && imu[next].stamp <= scan.stamp + 100'000'000) lio.addImu(imu[next++]);
    lio.addScan(scan);
    while (auto r = lio.process()) {
      run.estimate.append(r->stamp, r->T_W_I);
      run.ms.push_back(r->processMs);
    }
    if (everyScan) everyScan(k, lio);
  }
  run.rootVoxels = lio.map().rootVoxels();
  run.storedPoints = lio.map().storedPoints();
  run.planes = lio.map().planes();
  return run;
}

// IMU only: the same static initialisation, then pure propagation, sampled at the scan ends.
Trajectory deadReckoning(const Simulator& sim, const Trajectory& at) {
  estimator::Odometry init(sim.rig());
  const std::vector<ImuSample>& imu = sim.imu();
  std::size_t k = 0;
  while (!init.initialised() && k < imu.size()) {
    init.addImu(imu[k++]);
    init.process();
  }
  estimator::NavState x = init.state();
  std::size_t i = 0;
  while (i + 1 < imu.size() && imu[i + 1].stamp <= x.stamp) ++i;
  Trajectory out;
  for (const StampedPose& p : at.poses()) {
    for (; i + 1 < imu.size() && imu[i + 1].stamp <= p.stamp; ++i) propagate(x, nullptr, imu[i], imu[i + 1], {});
    out.append(p.stamp, x.pose());
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

void perScan(benchmark::State& state, LidarModel lidar) {
  const Simulator sim(options("plaza", lidar, 20));
  Run run;
  for (auto _ : state) {
    run = runLio(sim);
    state.SetIterationTime(percentile(run.ms, 0.5) * 1e-3);
  }
  state.counters["median_ms"] = percentile(run.ms, 0.5);
  state.counters["p95_ms"] = percentile(run.ms, 0.95);
  state.counters["max_ms"] = percentile(run.ms, 1.0);
  state.counters["scans"] = static_cast<double>(run.ms.size());
  state.counters["points_per_scan"] = static_cast<double>(sim.lidarScan(50).size());
}

void accuracy(benchmark::State& state, std::string scene, LidarModel lidar) {
  const Simulator sim(options(scene, lidar, 60));
  const Trajectory truth = truthOf(sim);
  Run run;
  for (auto _ : state) {
    run = runLio(sim);
    state.SetIterationTime(percentile(run.ms, 0.5) * 1e-3);
  }
  const TrajectoryEvaluation e = evaluateTrajectory(run.estimate, truth);
  const TrajectoryEvaluation imuOnly = evaluateTrajectory(deadReckoning(sim, run.estimate), truth);
  state.counters["ate_cm"] = e.ateRmse * 100;
  state.counters["drift_pct"] = e.driftPercent;
  state.counters["rot_deg"] = e.rotationRmseDeg;
  state.counters["path_m"] = e.pathLength;
  state.counters["imu_only_ate_m"] = imuOnly.ateRmse;
  state.counters["imu_only_drift_pct"] = imuOnly.driftPercent;
  state.counters["median_ms"] = percentile(run.ms, 0.5);
  state.counters["p95_ms"] = percentile(run.ms, 0.95);
  std::printf("%s %s 60 s: ATE %.2f cm, drift %.3f %%, rotation %.3f deg over %.1f m; IMU only: ATE %.2f m, drift %.1f %%; "
              "%.2f / %.2f ms median / p95\n",
              scene.c_str(), lidarModelName(lidar), e.ateRmse * 100, e.driftPercent, e.rotationRmseDeg, e.pathLength,
              imuOnly.ateRmse, imuOnly.driftPercent, percentile(run.ms, 0.5), percentile(run.ms, 0.95));
}

void longRun(benchmark::State& state) {
  const Simulator sim(options("plaza", LidarModel::Avia, 600));
  Run run;
  std::size_t at60 = 0, peak = 0;
  for (auto _ : state) {
    run = runLio(sim, [&](int k, const estimator::Odometry& lio) {
      if (k % 100 != 0) return;
      const std::size_t stored = lio.map().storedPoints();
      peak = std::max(peak, stored);
      if (k == 600) at60 = stored;
    });
    state.SetIterationTime(percentile(run.ms, 0.5) * 1e-3);
  }
  state.counters["stored_points_60s"] = static_cast<double>(at60);
  state.counters["stored_points_peak"] = static_cast<double>(peak);
  state.counters["stored_points_600s"] = static_cast<double>(run.storedPoints);
  state.counters["root_voxels_600s"] = static_cast<double>(run.rootVoxels);
  state.counters["median_ms"] = percentile(run.ms, 0.5);
  state.counters["p95_ms"] = percentile(run.ms, 0.95);
  const TrajectoryEvaluation e = evaluateTrajectory(run.estimate, truthOf(sim));
  state.counters["ate_cm"] = e.ateRmse * 100;
  state.counters["drift_pct"] = e.driftPercent;
}

}  // namespace
}  // namespace thermomap

int main(int argc, char** argv) {
  using thermomap::LidarModel;
  for (const LidarModel l : {LidarModel::Avia, LidarModel::Spinning32})
    benchmark::RegisterBenchmark((std::string("lio/per_scan/") + thermomap::lidarModelName(l)).c_str(), thermomap::perScan, l)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(1);
  for (const char* scene : {"plaza", "hall"})
    for (const LidarModel l : {LidarModel::Avia, LidarModel::Spinning32})
      benchmark::RegisterBenchmark((std::string("lio/accuracy_60s/") + scene + "/" + thermomap::lidarModelName(l)).c_str(),
                                   thermomap::accuracy, std::string(scene), l)
          ->Unit(benchmark::kMillisecond)
          ->UseManualTime()
          ->Iterations(1);
  if (std::getenv("THERMOMAP_BENCH_LIO_LONG"))
    benchmark::RegisterBenchmark("lio/memory_600s/plaza/avia", thermomap::longRun)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);
  return thermomap::bench::runRegisteredBenchmarks(argc, argv);
}
