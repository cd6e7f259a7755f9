#pragma once
// Merges SensorMessages from several streams into one time order, with bounded latency.
//
// Stamps are first moved onto the common clock: recorded stamp = true time + timeOffset (the
// rig's convention), so the stamp becomes stamp - timeOffset. A message is released once no
// earlier one can still arrive within the latency bound: its stamp <= newest stamp seen -
// maxLatency (or after flush()). State messages (IMU, LiDAR) come out in time order. Camera
// messages (Image, CameraInfo) come out in time order among themselves, and only once the
// caller's state watermark ("the LiDAR-IMU state covers up to t") has reached their stamp, so
// the mapper has a pose for every frame it gets. Nothing is dropped silently: each drop is
// counted per stream and reason.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/rig.hpp"
#include "drivers/sensor_message.hpp"

namespace thermomap::drivers {

struct SensorSyncOptions {
  Nanoseconds maxLatency = 100'000'000;  // how late (in stamp time) a message may arrive
  std::size_t maxBuffered = 4096;        // state messages held; beyond, the oldest is released early
  std::size_t maxHeldFrames = 64;        // camera messages waiting for the watermark; beyond, the oldest is dropped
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

class SensorSync {
 public:
  explicit SensorSync(SensorSyncOptions options = {});
  ~SensorSync();
  SensorSync(SensorSync&&) noexcept;
  SensorSync& operator=(SensorSync&&) noexcept;

  // Per-stream clock offset (ns, recorded stamp = true time + offset); unset topics use 0.
  void setTimeOffset(const std::string& topic, Nanoseconds offset);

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
  const std::map<std::string, StreamCounters>& counters() const;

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
