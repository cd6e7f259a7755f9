// SensorSync: shuffled arrival within the latency bound comes out sorted, beyond it is dropped
// and counted, clock offsets are applied, camera frames wait for the state watermark, and
// duplicates and overflows are counted, never silent. With live streams (on a test's wall clock)
// the release waits for the delayed stream, a silent stream stops holding back, and a full buffer
// releases early, each counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <limits>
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

SensorMessage cam(Nanoseconds t) { return frame(t, "/cam"); }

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

namespace {

// A live merge on a wall clock the test moves: stream i carries topics[i].
struct LiveMerge {
  drivers::WallClock::time_point now{};
  SensorSync sync;
  std::vector<Nanoseconds> out;

  LiveMerge(drivers::SensorSyncOptions o, std::chrono::milliseconds silence, std::vector<drivers::LiveStream> streams)
      : sync(o) {
    drivers::LiveStreamOptions live;
    live.streams = std::move(streams);
    live.silence = silence;
    live.clock = [this] { return now; };
    sync.setLiveStreams(std::move(live));
    sync.setStateWatermark(std::numeric_limits<Nanoseconds>::max());  // no pose to wait for here
  }
  void at(int ms) { now = drivers::WallClock::time_point{} + std::chrono::milliseconds(ms); }
  void release() {
    while (auto m = sync.pop()) out.push_back(drivers::stampOf(*m));
  }
};

drivers::LiveStream stream(const std::string& name, const std::string& topic, std::chrono::milliseconds grace) {
  return {name, {topic}, 0, grace};
}

}  // namespace

// The camera hands out frames at once, the LiDAR stream 1 s late: nothing leaves before the
// LiDAR has reached it, and then everything leaves in stamp order.
TEST(SensorSyncLive, WaitsForTheDelayedStreamAndReleasesInStampOrder) {
  LiveMerge merge({}, std::chrono::seconds(2),
                  {stream("lidar", "/imu", std::chrono::seconds(3)), stream("cam", "/cam", std::chrono::seconds(2))});
  std::vector<Nanoseconds>& out = merge.out;
  // Wall time w (ms): the camera's frame of stamp w arrives at w, the IMU sample of stamp s at s + 1000.
  for (int w = 0; w <= 2000; w += 10) {
    merge.at(w);
    if (w % 100 == 0) merge.sync.push(cam(w * kMs + 5 * kMs));
    if (w >= 1000) merge.sync.push(imu((w - 1000) * kMs));
    merge.release();
    if (w < 1000) {
      EXPECT_TRUE(out.empty()) << "released at " << w << " ms before the LiDAR's first message";
    }
  }
  ASSERT_FALSE(out.empty());
  for (std::size_t i = 1; i < out.size(); ++i) ASSERT_LE(out[i - 1], out[i]) << i;
  EXPECT_LE(out.back(), 1000 * kMs);   // up to the LiDAR's latest stamp, not beyond
  EXPECT_GT(merge.sync.buffered(), 5u);  // the frames from 1 s to 2 s still wait
  merge.sync.flush();
  merge.release();
  for (std::size_t i = 1; i < out.size(); ++i) ASSERT_LE(out[i - 1], out[i]) << i;
  EXPECT_EQ(out.size(), 101u + 21u);
  const std::vector<drivers::LiveStreamCounters>& streams = merge.sync.liveStreams();
  EXPECT_EQ(streams[0].outOfOrder + streams[1].outOfOrder, 0u);
  EXPECT_EQ(streams[0].silences + streams[1].silences, 0u);
}

// A stream that falls silent for longer than the silence limit stops holding the others back
// (counted once); when it comes back with old stamps, they are passed on and counted as out of order.
TEST(SensorSyncLive, ASilentStreamStopsHoldingBackAndIsCounted) {
  LiveMerge merge({}, std::chrono::seconds(2),
                  {stream("a", "/imu", std::chrono::seconds(2)), stream("b", "/cam", std::chrono::seconds(2))});
  std::vector<Nanoseconds>& out = merge.out;
  merge.at(0);
  merge.sync.push(imu(0));
  merge.sync.push(cam(0));
  for (int w = 10; w <= 5000; w += 10) {  // b says nothing more
    merge.at(w);
    merge.sync.push(imu(w * kMs));
    merge.release();
    if (w < 2000) {
      EXPECT_LE(out.size(), 2u) << w;  // b holds a back
    }
  }
  const std::vector<drivers::LiveStreamCounters>& streams = merge.sync.liveStreams();
  EXPECT_EQ(out.size(), 502u);  // since b fell silent, a flows
  EXPECT_EQ(streams[1].silences, 1u);
  EXPECT_EQ(streams[0].silences, 0u);
  merge.at(5010);
  merge.sync.push(cam(4000 * kMs));  // late: a is past 5 s
  merge.release();
  EXPECT_EQ(streams[1].outOfOrder, 1u);
  EXPECT_EQ(out.back(), 4000 * kMs);
}

TEST(SensorSyncLive, AFullBufferReleasesTheOldestEarly) {
  drivers::SensorSyncOptions o;
  o.maxBuffered = 10;
  LiveMerge merge(o, std::chrono::seconds(2),
                  {stream("a", "/imu", std::chrono::seconds(2)),
                   stream("never", "/never", std::chrono::seconds(60))});  // holds everything back
  std::vector<Nanoseconds>& out = merge.out;
  for (int i = 0; i < 25; ++i) merge.sync.push(imu(i * kMs));
  merge.release();
  EXPECT_EQ(out.size(), 15u);
  EXPECT_EQ(merge.sync.counters().at("/imu").forcedEarly, 15u);
  EXPECT_EQ(out.front(), 0);
  EXPECT_EQ(out.back(), 14 * kMs);
}

// A LiDAR's scans and IMU samples are one stream: a scan counts to its end, less the hold-back.
// Frames that wait for the LiDAR are not behind the state; only those the release watermark has
// reached count towards maxHeldFrames.
TEST(SensorSyncLive, OnlyFramesTheWatermarkReachedCountAsHeld) {
  drivers::SensorSyncOptions o;
  o.maxHeldFrames = 3;
  SensorSync sync(o);
  drivers::WallClock::time_point now{};
  drivers::LiveStreamOptions live;
  live.streams = {{"lidar", {"/lidar", "/imu"}, 50 * kMs, std::chrono::seconds(3)},
                  {"cam", {"/cam"}, 0, std::chrono::seconds(2)}};
  live.clock = [&now] { return now; };
  sync.setLiveStreams(live);
  for (Nanoseconds t = 0; t < 1000 * kMs; t += 100 * kMs) EXPECT_TRUE(sync.push(cam(t)));  // the LiDAR has not spoken yet
  EXPECT_FALSE(sync.pop());
  EXPECT_EQ(sync.counters().at("/cam").stateLag, 0u);
  now += std::chrono::seconds(1);
  PointCloud cloud;
  cloud.stamp = 0;
  cloud.points.resize(2);
  cloud.timeOffset = {0, 100'000'000};
  sync.push({"/lidar", cloud});  // up to 100 ms: the watermark is at 50 ms
  std::optional<SensorMessage> m = sync.pop();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->topic, "/lidar");
  EXPECT_FALSE(sync.pop());  // the frame at 0 is due, but no pose covers it
  EXPECT_EQ(sync.liveStreams()[0].latest, 100 * kMs);
  sync.push(imu(600 * kMs));  // the watermark at 550 ms: six frames are due
  EXPECT_FALSE(sync.pop());
  sync.push(cam(1000 * kMs));
  EXPECT_EQ(sync.counters().at("/cam").stateLag, 3u);  // the three oldest of the six
  sync.setStateWatermark(10'000 * kMs);
  EXPECT_EQ(stamps(drain(sync)), (std::vector<Nanoseconds>{300 * kMs, 400 * kMs, 500 * kMs}));
  sync.flush();
  const std::vector<Nanoseconds> rest = stamps(drain(sync));
  EXPECT_EQ(rest.size(), 6u);
  EXPECT_TRUE(std::is_sorted(rest.begin(), rest.end()));
  EXPECT_EQ(sync.liveStreams()[0].messages, 2u);
  EXPECT_EQ(sync.liveStreams()[1].messages, 11u);
  EXPECT_EQ(sync.liveStreams()[0].outOfOrder + sync.liveStreams()[1].outOfOrder, 0u);
}

// A stream that has delivered all it will (its camera closed) holds the others back no more, at
// once and without counting as a silence.
TEST(SensorSyncLive, AnEndedStreamHoldsNothingBack) {
  LiveMerge merge({}, std::chrono::seconds(2),
                  {stream("a", "/imu", std::chrono::seconds(2)), stream("b", "/cam", std::chrono::seconds(2))});
  merge.at(0);
  merge.sync.push(imu(0));
  merge.sync.push(cam(50 * kMs));
  merge.sync.push(imu(100 * kMs));
  merge.release();
  EXPECT_EQ(merge.out, (std::vector<Nanoseconds>{0, 50 * kMs}));  // b's latest holds a back
  merge.sync.endLiveStream("b");
  merge.release();
  EXPECT_EQ(merge.out.size(), 3u);
  merge.at(5000);
  merge.sync.push(imu(200 * kMs));
  merge.release();
  EXPECT_EQ(merge.out.back(), 200 * kMs);
  EXPECT_EQ(merge.sync.liveStreams()[1].silences, 0u);
  EXPECT_EQ(merge.sync.liveStreams()[0].silences, 0u);
}
