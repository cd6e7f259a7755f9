#pragma once
// Merges SensorMessages from several streams into one time order, with bounded latency.
//
// Stamps are first moved onto the common clock: recorded stamp = true time + timeOffset (the
// rig's convention), so the stamp becomes stamp - timeOffset. A message is released once no
// earlier one can still arrive (or after flush()), by one of two rules:
// - Recorded streams (the default): within the latency bound, in stamp time: its stamp <= newest
//   stamp seen - maxLatency.
// - Live streams (setLiveStreams): sources that hand out their messages with different delays (a
//   live Ouster about 1 s after arrival, so that its host-clock stamps are settled; cameras at
//   once). The release watermark is the smallest latest stamp over the streams still delivering,
//   each less its hold-back (a scan is stamped at its start but handed out after its end). A
//   stream silent for longer than `silence` on the wall clock (before its first message: than its
//   start grace) stops holding the others back, and that is counted. What is already behind a
//   released message waits for nothing more. The wall clock is the caller's (a function), so the
//   rule runs the same under a test's clock as under the steady clock.
// State messages (IMU, LiDAR) come out in time order. Camera messages (Image, CameraInfo) come
// out in time order among themselves, and only once the caller's state watermark ("the LiDAR-IMU
// state covers up to t") has reached their stamp, so the mapper has a pose for every frame it
// gets. Nothing is dropped silently: each drop is counted per stream and reason.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.hpp"
#include "drivers/sensor_message.hpp"

namespace thermomap::drivers {

struct SensorSyncOptions {
  Nanoseconds maxLatency = 100'000'000;  // how late (in stamp time) a message may arrive (recorded streams)
  std::size_t maxBuffered = 4096;        // state messages held; beyond, the oldest is released early
  // Camera messages waiting for the state watermark; beyond, the oldest is dropped. With live
  // streams only those the release watermark has reached count: the others wait for a slower
  // stream, which its silence limit bounds.
  std::size_t maxHeldFrames = 64;
};

struct StreamCounters {
  std::uint64_t accepted = 0;
  std::uint64_t released = 0;
  std::uint64_t late = 0;       // older than what the merge had already released: beyond the bound
  std::uint64_t duplicate = 0;  // the same stamp as an earlier message of this stream
  std::uint64_t stateLag = 0;   // camera frame dropped: the state watermark fell too far behind
  std::uint64_t discarded = 0;  // still held at discardHeld() (end of run, never covered)
  std::uint64_t forcedEarly = 0;  // released before the latency bound because the buffer was full
};

using WallClock = std::chrono::steady_clock;

// One live source: the topics it delivers, and how it holds the others back.
struct LiveStream {
  std::string name;                 // its key in liveStreams()
  std::vector<std::string> topics;  // its messages (a LiDAR's scans and IMU samples come as one stream)
  Nanoseconds holdBack = 0;         // how far before its latest progress stamp a later message may be stamped
  WallClock::duration startGrace = std::chrono::seconds(2);  // it holds the others back this long before its first message
};

struct LiveStreamOptions {
  std::vector<LiveStream> streams;
  WallClock::duration silence = std::chrono::seconds(2);  // a stream quiet this long stops holding back
  std::function<WallClock::time_point()> clock;           // the wall clock; empty: WallClock::now
};

struct LiveStreamCounters {
  std::string name;
  std::uint64_t messages = 0;
  std::uint64_t outOfOrder = 0;  // stamped before a message already released (passed on where its
                                 // class's order allows, else dropped and counted late)
  std::uint64_t silences = 0;    // times it stopped holding the others back
  Nanoseconds latest = 0;        // newest progress stamp (a scan's end, else the stamp), common clock
};

class SensorSync {
 public:
  explicit SensorSync(SensorSyncOptions options = {});
  ~SensorSync();
  SensorSync(SensorSync&&) noexcept;
  SensorSync& operator=(SensorSync&&) noexcept;

  // Per-stream clock offset (ns, recorded stamp = true time + offset); unset topics use 0.
  void setTimeOffset(const std::string& topic, Nanoseconds offset);
  // Switches the release rule to the live streams' (before the first message; the start graces
  // count from this call). Messages on topics of no stream are ordered but hold nothing back.
  void setLiveStreams(LiveStreamOptions live);
  // The live stream has delivered all it will: it holds nothing back any more (not a silence).
  void endLiveStream(const std::string& name);

  // The stamp is moved onto the common clock here. Returns false when the message was dropped
  // (and counted).
  bool push(SensorMessage message);
  // The LiDAR-IMU state covers times up to t; camera messages at or before t may be released.
  void setStateWatermark(Nanoseconds t);
  // The next message that is safe to release, in time order; nullopt when none is yet.
  std::optional<SensorMessage> pop();
  // End of input: every state message becomes releasable; camera messages still wait for the
  // watermark.
  void flush();
  // Drops the camera messages the watermark never reached (counted as discarded); returns how many.
  std::size_t discardHeld();

  std::size_t buffered() const;  // messages not yet popped
  const std::map<std::string, StreamCounters>& counters() const;      // by topic
  const std::vector<LiveStreamCounters>& liveStreams() const;         // in setLiveStreams' order

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The rig's clock offsets: lidar.time_offset_ns on its topic, each camera's on its image and
// info topics (the IMU is the reference clock).
void setRigTimeOffsets(SensorSync& sync, const Rig& rig);

// True for the messages that wait for the state watermark (Image, CameraInfo).
bool isCameraMessage(const SensorMessage& message);

}  // namespace thermomap::drivers
