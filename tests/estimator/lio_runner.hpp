#pragma once
// Runs the odometry on a simulated sequence in memory, feeding IMU and scans in time order as a
// live rig would, and evaluates the scan-end poses against the simulator's truth.
#include <algorithm>
#include <functional>
#include <vector>

#include "drivers/sim/simulator.hpp"
#include "estimator/lio/odometry.hpp"
#include "core/trajectory.hpp"
#include "core/trajectory_eval.hpp"

namespace thermomap::test {

struct LioRun {
  Trajectory estimate, truth;
  TrajectoryEvaluation eval;
  std::vector<double> ms;
  int scans = 0, degenerate = 0;
  std::map<std::string, std::uint64_t> skipped;
};

inline Trajectory truthOf(const drivers::sim::Simulator& sim) {
  Trajectory truth;
  for (const ImuSample& s : sim.imu()) truth.append(s.stamp, sim.T_W_I(toSeconds(s.stamp - sim.options().startStamp)));
  return truth;
}

// `tamper` may edit (or empty) each scan before it is fed; `onResult` sees every result.
inline LioRun runLio(const drivers::sim::Simulator& sim, const estimator::OdometryOptions& options = {},
                     const std::function<void(int, PointCloud&)>& tamper = {},
                     const std::function<void(const estimator::Odometry&, const estimator::ScanResult&)>& onResult = {}) {
  estimator::Odometry lio(sim.rig(), options);
  LioRun run;
  const std::vector<ImuSample>& imu = sim.imu();
  std::size_t next = 0;
  const int scans = sim.frameCount(drivers::sim::Sensor::Lidar);
  auto drain = [&] {
    while (auto r = lio.process()) {
      run.estimate.append(r->stamp, r->T_W_I);
      run.ms.push_back(r->processMs);
      run.degenerate += r->degenerate ? 1 : 0;
      ++run.scans;
      if (onResult) onResult(lio, *r);
    }
  };
  for (int k = 0; k < scans; ++k) {
    PointCloud scan = sim.lidarScan(k);
    scan.stamp -= sim.rig().lidar.timeOffset;  // into the IMU clock
    if (tamper) tamper(k, scan);
    const Nanoseconds end = scan.stamp + 100'000'000;
    while (next < imu.size() && imu[next].stamp <= end) lio.addImu(imu[next++]);
    lio.addScan(scan);
    drain();
  }
  while (next < imu.size()) lio.addImu(imu[next++]);
  drain();
  run.truth = truthOf(sim);
  run.skipped = lio.skipped();
  if (run.estimate.size() >= 3) run.eval = evaluateTrajectory(run.estimate, run.truth);
  return run;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

inline drivers::sim::SimOptions lioSimOptions(const std::string& scene, LidarModel lidar, double duration, bool noise = true) {
  drivers::sim::SimOptions o;
  o.scene = scene;
  o.duration = duration;
  o.noiseFree = !noise;
  o.rig = defaultRig(lidar);
  return o;
}

}  // namespace thermomap::test
