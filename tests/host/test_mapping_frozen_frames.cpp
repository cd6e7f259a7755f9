// The mapping pipeline skips the thermal frames a flat-field correction froze, and only those:
// by the camera's flag when the input carries it, by content when it does not (a real bag
// without the status topic). Either way the count is the simulator's.
#include <gtest/gtest.h>

#include <vector>

#include "drivers/sim/playback.hpp"
#include "host/mapping_pipeline.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::host {
namespace {

using drivers::sim::Sensor;

class MappingFrozenFramesTest : public test::GpuTest {
 protected:
  // A 1.5 s walk whose thermal camera corrects every 0.5-0.6 s: two corrections, three frozen
  // frames each (the second one's last may fall after the end).
  static drivers::sim::SimOptions frequentCorrections() {
    drivers::sim::SimOptions o;
    o.duration = 1.5;
    o.staticStart = 0.2;
    o.rig.thermalEffects.ffcMinIntervalS = 0.5;
    o.rig.thermalEffects.ffcMaxIntervalS = 0.6;
    return o;
  }

  PipelineCounters map(const drivers::sim::Simulator& sim, const std::vector<drivers::SensorMessage>& messages,
                       bool withFlags) {
    std::vector<StampedPose> poses;
    for (int k = 0; k < sim.frameCount(Sensor::Imu); ++k) {
      const double t = sim.frameTime(Sensor::Imu, k);
      poses.push_back({sim.recordedStamp(Sensor::Imu, t), sim.T_W_I(t)});
    }
    MappingPipeline pipeline(context(), sim.rig(), {}, makeGivenPoses(Trajectory(std::move(poses)), sim.rig()));
    if (withFlags) pipeline.setThermalStatus(drivers::RecordedThermalStatus(drivers::sim::thermalStatusChanges(sim)));
    EXPECT_EQ(pipeline.thermalStatusRecorded(), withFlags);
    for (const drivers::SensorMessage& m : messages) pipeline.push(m);
    pipeline.finish();
    return pipeline.counters();
  }
};

TEST_F(MappingFrozenFramesTest, ExactlyTheFrozenFramesAreSkippedByFlagOrByContent) {
  const drivers::sim::Simulator sim(frequentCorrections());
  std::uint64_t frozen = 0;
  for (int k = 0; k < sim.frameCount(Sensor::Thermal); ++k) frozen += sim.thermalFrozen(k) && sim.delivered(Sensor::Thermal, k);
  ASSERT_GE(frozen, 4u);
  std::vector<drivers::SensorMessage> messages;  // rendered once for both runs
  drivers::sim::playSequence(sim, [&](const drivers::SensorMessage& m) {
    messages.push_back(m);
    return true;
  });
  const PipelineCounters flagged = map(sim, messages, true), found = map(sim, messages, false);
  EXPECT_EQ(flagged.ffcFramesSkipped, frozen);
  EXPECT_EQ(flagged.frozenFramesDetected, 0u);
  EXPECT_EQ(found.ffcFramesSkipped, 0u);
  EXPECT_EQ(found.frozenFramesDetected, frozen);
  for (const PipelineCounters* c : {&flagged, &found}) {
    EXPECT_EQ(c->thermalFrames, std::uint64_t(sim.frameCount(Sensor::Thermal)));  // received, then skipped
    // The RGB frames of those moments colour alone; every other frame is fused.
    EXPECT_EQ(c->rgbOnlyFrames, frozen);
    EXPECT_EQ(c->thermalOnlyFrames, 0u);
    EXPECT_EQ(c->fusedPairs + c->rgbOnlyFrames + c->framesWithoutScan + c->framesWithoutPose, c->rgbFrames);
  }
}

}  // namespace
}  // namespace thermomap::host
