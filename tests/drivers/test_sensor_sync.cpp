// SensorSync: shuffled arrival within the latency bound comes out sorted, beyond it is dropped
// and counted, clock offsets are applied, camera frames wait for the state watermark, and
// duplicates and overflows are counted, never silent.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "drivers/sensor_sync.hpp"

using namespace thermomap;
using drivers::SensorMessage;
using drivers::SensorSync;

namespace {

constexpr Nanoseconds kMs = 1'000'000;

SensorMessage imu(Nanoseconds t, const std::string& topic = "/imu") {
  ImuSample s;
  s.stamp = t;
  return {topic, s};
}
SensorMessage scan(Nanoseconds t) {
  PointCloud c;
  c.stamp = t;
  return {"/lidar", c};
}
SensorMessage frame(Nanoseconds t, const std::string& topic = "/rgb") {
  Image image(4, 2, PixelFormat::Gray8, t);
  return {topic, image};
}

std::vector<SensorMessage> drain(SensorSync& sync) {
  std::vector<SensorMessage> out;
  while (auto m = sync.pop()) out.push_back(std::move(*m));
  return out;
}

std::vector<Nanoseconds> stamps(const std::vector<SensorMessage>& messages) {
  std::vector<Nanoseconds> s;
  for (const SensorMessage& m : messages) s.push_back(drivers::stampOf(m));
  return s;
}

}  // namespace

TEST(SensorSync, ShuffledArrivalWithinTheBoundComesOutSorted) {
  drivers::SensorSyncOptions o;
  o.maxLatency = 100 * kMs;
  SensorSync sync(o);
  // 2 s of IMU at 200 Hz and LiDAR at 10 Hz, each delayed by up to 80 ms on its way in.
  struct Arrival {
    Nanoseconds at;
    SensorMessage message;
  };
  std::vector<Arrival> arrivals;
  std::mt19937 rng(7);
  std::uniform_int_distribution<Nanoseconds> delay(0, 80 * kMs);
  for (Nanoseconds t = 0; t < 2000 * kMs; t += 5 * kMs) arrivals.push_back({t + delay(rng), imu(t)});
  for (Nanoseconds t = 0; t < 2000 * kMs; t += 100 * kMs) arrivals.push_back({t + delay(rng), scan(t)});
  std::stable_sort(arrivals.begin(), arrivals.end(), [](const Arrival& a, const Arrival& b) { return a.at < b.at; });
  std::vector<SensorMessage> out;
  std::size_t outOfOrderArrivals = 0;
  Nanoseconds newest = -1;
  for (Arrival& a : arrivals) {
    const Nanoseconds t = drivers::stampOf(a.message);
    outOfOrderArrivals += t < newest;
    newest = std::max(newest, t);
    ASSERT_TRUE(sync.push(std::move(a.message)));
    for (SensorMessage& m : drain(sync)) {
      // Released only once the bound has passed: nothing older can still come.
      EXPECT_LE(drivers::stampOf(m), newest - o.maxLatency);
      out.push_back(std::move(m));
    }
  }
  EXPECT_GT(outOfOrderArrivals, 100u);  // the input really was shuffled
  EXPECT_GT(sync.buffered(), 0u);
  sync.flush();
  for (SensorMessage& m : drain(sync)) out.push_back(std::move(m));
  ASSERT_EQ(out.size(), 400u + 20u);
  const std::vector<Nanoseconds> s = stamps(out);
  EXPECT_TRUE(std::is_sorted(s.begin(), s.end()));
  EXPECT_EQ(sync.counters().at("/imu").released, 400u);
  EXPECT_EQ(sync.counters().at("/lidar").released, 20u);
  EXPECT_EQ(sync.counters().at("/imu").late + sync.counters().at("/lidar").late, 0u);
}

TEST(SensorSync, BeyondTheBoundIsDroppedAndCounted) {
  drivers::SensorSyncOptions o;
  o.maxLatency = 50 * kMs;
  SensorSync sync(o);
  for (Nanoseconds t = 0; t <= 1000 * kMs; t += 10 * kMs) sync.push(imu(t));
  const std::vector<SensorMessage> first = drain(sync);
  ASSERT_EQ(first.size(), 96u);  // 0 .. 950 ms: the last 50 ms are still within the bound
  EXPECT_FALSE(sync.push(imu(400 * kMs + 5)));  // 600 ms behind: its turn has passed
  EXPECT_TRUE(sync.push(imu(980 * kMs + 5)));   // 20 ms behind: still merged in order
  EXPECT_FALSE(sync.push(scan(900 * kMs)));     // another stream, also past its turn
  sync.flush();
  const std::vector<Nanoseconds> rest = stamps(drain(sync));
  EXPECT_EQ(rest, (std::vector<Nanoseconds>{960 * kMs, 970 * kMs, 980 * kMs, 980 * kMs + 5, 990 * kMs, 1000 * kMs}));
  EXPECT_EQ(sync.counters().at("/imu").late, 1u);
  EXPECT_EQ(sync.counters().at("/lidar").late, 1u);
  EXPECT_EQ(sync.counters().at("/imu").accepted, 102u);
  EXPECT_EQ(sync.counters().at("/imu").released, 102u);
}

TEST(SensorSync, TimeOffsetsMoveStampsOntoTheCommonClock) {
  drivers::SensorSyncOptions o;
  o.maxLatency = 0;
  SensorSync sync(o);
  sync.setTimeOffset("/rgb", 30 * kMs);   // recorded = true + 30 ms
  sync.setTimeOffset("/lidar", -2 * kMs);
  sync.setStateWatermark(10'000 * kMs);
  sync.push(frame(1030 * kMs));  // true 1000 ms
  sync.push(imu(1010 * kMs));
  sync.push(scan(1003 * kMs));  // true 1005 ms
  sync.push(imu(1020 * kMs));
  sync.flush();
  const std::vector<SensorMessage> out = drain(sync);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].topic, "/rgb");
  EXPECT_EQ(drivers::stampOf(out[0]), 1000 * kMs);
  EXPECT_EQ(std::get<Image>(out[0].data).stamp, 1000 * kMs);
  EXPECT_EQ(out[1].topic, "/lidar");
  EXPECT_EQ(drivers::stampOf(out[1]), 1005 * kMs);
  EXPECT_EQ(stamps(out)[2], 1010 * kMs);
  EXPECT_EQ(stamps(out)[3], 1020 * kMs);
}

TEST(SensorSync, RigTimeOffsetsApplyToTheRigTopics) {
  Rig rig = defaultRig();
  rig.thermal.timeOffset = 25 * kMs;
  rig.lidar.timeOffset = -1 * kMs;
  drivers::SensorSyncOptions o;
  o.maxLatency = 0;
  SensorSync sync(o);
  drivers::setRigTimeOffsets(sync, rig);
  sync.setStateWatermark(10'000 * kMs);
  sync.push(frame(1025 * kMs, rig.thermal.imageTopic));
  drivers::CameraInfo info;
  info.stamp = 1025 * kMs;
  sync.push({rig.thermal.infoTopic, info});
  PointCloud cloud;
  cloud.stamp = 999 * kMs;
  sync.push({rig.lidar.topic, cloud});
  sync.push(imu(1000 * kMs, rig.imu.topic));
  sync.flush();
  const std::vector<SensorMessage> out = drain(sync);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(stamps(out), (std::vector<Nanoseconds>{1000 * kMs, 1000 * kMs, 1000 * kMs, 1000 * kMs}));
  EXPECT_EQ(out[0].topic, rig.thermal.imageTopic);  // equal stamps: arrival order
  EXPECT_EQ(out[2].topic, rig.lidar.topic);
}

TEST(SensorSync, CameraFramesWaitForTheStateWatermark) {
  drivers::SensorSyncOptions o;
  o.maxLatency = 10 * kMs;
  SensorSync sync(o);
  sync.push(frame(500 * kMs));
  sync.push(frame(700 * kMs, "/thermal"));
  for (Nanoseconds t = 0; t <= 1000 * kMs; t += 100 * kMs) sync.push(imu(t));
  // The IMU flows past the frames: the state needs it to reach them.
  std::vector<SensorMessage> out = drain(sync);
  ASSERT_EQ(out.size(), 10u);
  for (const SensorMessage& m : out) EXPECT_EQ(m.topic, "/imu");
  sync.setStateWatermark(499 * kMs);
  EXPECT_FALSE(sync.pop());
  sync.setStateWatermark(600 * kMs);
  std::optional<SensorMessage> m = sync.pop();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->topic, "/rgb");
  EXPECT_FALSE(sync.pop());  // the thermal frame at 700 ms is not covered yet
  sync.flush();              // end of input does not make an uncovered frame safe
  std::vector<SensorMessage> rest = drain(sync);
  ASSERT_EQ(rest.size(), 1u);  // the last IMU sample, held by the latency bound until now
  EXPECT_EQ(rest[0].topic, "/imu");
  EXPECT_EQ(sync.discardHeld(), 1u);
  EXPECT_EQ(sync.counters().at("/thermal").discarded, 1u);
  EXPECT_EQ(sync.buffered(), 0u);
  // A frame older than one already released cannot keep the order any more.
  sync.setStateWatermark(2000 * kMs);
  EXPECT_FALSE(sync.push(frame(400 * kMs, "/thermal")));
  EXPECT_EQ(sync.counters().at("/thermal").late, 1u);
}

TEST(SensorSync, DuplicateStampsAreCountedPerStream) {
  drivers::SensorSyncOptions o;
  o.maxLatency = 10 * kMs;
  SensorSync sync(o);
  EXPECT_TRUE(sync.push(imu(100 * kMs)));
  EXPECT_FALSE(sync.push(imu(100 * kMs)));          // held twice
  EXPECT_TRUE(sync.push(imu(100 * kMs, "/imu2")));  // another stream at the same time is fine
  EXPECT_TRUE(sync.push(imu(200 * kMs)));
  const std::vector<SensorMessage> out = drain(sync);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].topic, "/imu");  // equal stamps keep their arrival order
  EXPECT_EQ(out[1].topic, "/imu2");
  EXPECT_FALSE(sync.push(imu(100 * kMs, "/imu2")));  // released already, then repeated
  EXPECT_EQ(sync.counters().at("/imu").duplicate, 1u);
  EXPECT_EQ(sync.counters().at("/imu2").duplicate, 1u);
  EXPECT_EQ(sync.counters().at("/imu").late, 0u);
}

TEST(SensorSync, BoundedBuffersReleaseEarlyOrDropWithCounts) {
  drivers::SensorSyncOptions o;
  o.maxLatency = 10'000 * kMs;  // so long that only the buffer bound releases anything
  o.maxBuffered = 10;
  o.maxHeldFrames = 3;
  SensorSync sync(o);
  for (Nanoseconds t = 0; t < 25; ++t) sync.push(imu(t * kMs));
  std::vector<Nanoseconds> s = stamps(drain(sync));
  EXPECT_EQ(s.size(), 15u);  // all but the 10 the buffer holds
  EXPECT_TRUE(std::is_sorted(s.begin(), s.end()));
  EXPECT_EQ(sync.counters().at("/imu").forcedEarly, 15u);
  for (Nanoseconds t = 0; t < 5; ++t) sync.push(frame(100 * kMs + t));  // no watermark: state is behind
  EXPECT_EQ(sync.counters().at("/rgb").stateLag, 2u);
  sync.setStateWatermark(200 * kMs);
  sync.flush();
  const std::vector<SensorMessage> rest = drain(sync);
  EXPECT_EQ(rest.size(), 10u + 3u);
  EXPECT_EQ(drivers::stampOf(rest.back()), 100 * kMs + 4);  // the newest frames were kept
}
