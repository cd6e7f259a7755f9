#include "drivers/sensor_sync.hpp"

#include <algorithm>
#include <limits>
#include <set>

namespace thermomap::drivers {
namespace {

constexpr Nanoseconds kNever = std::numeric_limits<Nanoseconds>::min();
constexpr Nanoseconds kAlways = std::numeric_limits<Nanoseconds>::max();

// Equal stamps keep their arrival order.
struct Key {
  Nanoseconds stamp;
  std::uint64_t sequence;
  bool operator<(const Key& o) const { return stamp != o.stamp ? stamp < o.stamp : sequence < o.sequence; }
};

void setStamp(SensorMessage& message, Nanoseconds stamp) {
  std::visit([stamp](auto& d) { d.stamp = stamp; }, message.data);
}

}  // namespace

void setRigTimeOffsets(SensorSync& sync, const Rig& rig) {
  sync.setTimeOffset(rig.lidar.topic, rig.lidar.timeOffset);
  for (const RigCamera* c : {&rig.rgb, &rig.thermal}) {
    sync.setTimeOffset(c->imageTopic, c->timeOffset);
    sync.setTimeOffset(c->infoTopic, c->timeOffset);
  }
}

bool isCameraMessage(const SensorMessage& message) {
  return std::holds_alternative<Image>(message.data) || std::holds_alternative<CameraInfo>(message.data);
}

struct SensorSync::Impl {
  SensorSyncOptions opt;
  std::map<std::string, Nanoseconds> offsets;
  std::map<std::string, StreamCounters> counters;
  std::map<std::string, std::multiset<Nanoseconds>> heldStamps;  // per stream, for duplicates
  std::map<std::string, Nanoseconds> lastReleased;                // per stream
  std::map<Key, SensorMessage> state, camera;
  std::uint64_t sequence = 0;
  Nanoseconds newest = kNever;
  Nanoseconds releasedState = kNever, releasedCamera = kNever;  // the order each class must keep
  Nanoseconds watermark = kNever;
  bool flushed = false;

  // The live rule (setLiveStreams): per stream its counters, hold-back and last arrival.
  struct LiveState {
    Nanoseconds holdBack;
    WallClock::time_point lastArrival;  // before the first message: startGrace - silence after the declaration
    bool holding;
    bool ended = false;
  };
  bool live = false;
  std::vector<LiveStreamCounters> liveCounters;
  std::vector<LiveState> liveStates;
  std::map<std::string, std::size_t> liveOf;  // topic -> stream
  WallClock::duration silence{};
  std::function<WallClock::time_point()> clock;

  Nanoseconds left() const { return std::max(releasedState, releasedCamera); }  // the newest released stamp

  // The smallest latest stamp, less its hold-back, over the streams still delivering; kAlways
  // when none holds the others back. A stream that falls silent is counted here.
  Nanoseconds liveWatermark(WallClock::time_point now) {
    Nanoseconds w = kAlways;
    for (std::size_t i = 0; i < liveStates.size(); ++i) {
      LiveState& st = liveStates[i];
      if (st.ended) continue;
      const bool active = now - st.lastArrival <= silence;
      if (st.holding && !active) ++liveCounters[i].silences;
      st.holding = active;
      if (!active) continue;
      w = std::min(w, liveCounters[i].messages == 0 ? kNever : liveCounters[i].latest - st.holdBack);
    }
    return w;
  }

  Nanoseconds horizon() {
    if (flushed) return kAlways;
    // What is already behind a released message waits for nothing more.
    if (live) return std::max(liveWatermark(clock()), left());
    return newest == kNever ? kNever : newest - opt.maxLatency;
  }

  // A live stream's arrival: it delivers (holds the others back again), and its progress.
  void noteArrival(const SensorMessage& message, Nanoseconds stamp) {
    const auto it = liveOf.find(message.topic);
    if (it == liveOf.end()) return;
    LiveStreamCounters& c = liveCounters[it->second];
    const auto* cloud = std::get_if<PointCloud>(&message.data);
    const Nanoseconds progress = cloud ? cloud->endStamp() : stamp;
    c.latest = c.messages == 0 ? progress : std::max(c.latest, progress);
    ++c.messages;
    liveStates[it->second].lastArrival = clock();
    if (left() != kNever && stamp < left()) ++c.outOfOrder;
  }

  // Beyond maxHeldFrames camera messages (with live streams: of those the release watermark has
  // reached), the oldest are dropped.
  void boundHeldFrames() {
    std::size_t held = camera.size();
    if (live) {
      const Nanoseconds h = horizon();
      held = 0;
      for (auto it = camera.begin(); it != camera.end() && it->first.stamp <= h; ++it) ++held;
    }
    for (; held > opt.maxHeldFrames; --held) {
      auto oldest = camera.begin();
      ++counters[oldest->second.topic].stateLag;
      auto& h = heldStamps[oldest->second.topic];
      h.erase(h.find(oldest->first.stamp));
      releasedCamera = std::max(releasedCamera, oldest->first.stamp);
      camera.erase(oldest);
    }
  }

  SensorMessage take(std::map<Key, SensorMessage>& queue, Nanoseconds& released) {
    auto it = queue.begin();
    SensorMessage message = std::move(it->second);
    released = std::max(released, it->first.stamp);
    lastReleased[message.topic] = it->first.stamp;
    auto& held = heldStamps[message.topic];
    held.erase(held.find(it->first.stamp));
    ++counters[message.topic].released;
    queue.erase(it);
    return message;
  }
};

SensorSync::SensorSync(SensorSyncOptions options) : impl_(std::make_unique<Impl>()) { impl_->opt = options; }
SensorSync::~SensorSync() = default;
SensorSync::SensorSync(SensorSync&&) noexcept = default;
SensorSync& SensorSync::operator=(SensorSync&&) noexcept = default;

void SensorSync::setTimeOffset(const std::string& topic, Nanoseconds offset) { impl_->offsets[topic] = offset; }

void SensorSync::setLiveStreams(LiveStreamOptions live) {
  Impl& s = *impl_;
  s.live = true;
  s.silence = live.silence;
  s.clock = live.clock ? std::move(live.clock) : [] { return WallClock::now(); };
  const WallClock::time_point now = s.clock();
  s.liveCounters.clear();
  s.liveStates.clear();
  s.liveOf.clear();
  for (const LiveStream& stream : live.streams) {
    LiveStreamCounters c;
    c.name = stream.name;
    s.liveCounters.push_back(c);
    // Before its first message a stream counts as last heard startGrace - silence from now on.
    s.liveStates.push_back({stream.holdBack, now + (stream.startGrace - s.silence), true});
    for (const std::string& topic : stream.topics) s.liveOf[topic] = s.liveCounters.size() - 1;
  }
}

void SensorSync::endLiveStream(const std::string& name) {
  Impl& s = *impl_;
  for (std::size_t i = 0; i < s.liveCounters.size(); ++i)
    if (s.liveCounters[i].name == name) s.liveStates[i].ended = true;
}

bool SensorSync::push(SensorMessage message) {
  Impl& s = *impl_;
  const auto offset = s.offsets.find(message.topic);
  const Nanoseconds stamp = stampOf(message) - (offset == s.offsets.end() ? 0 : offset->second);
  setStamp(message, stamp);
  if (s.live) s.noteArrival(message, stamp);
  StreamCounters& c = s.counters[message.topic];
  auto& held = s.heldStamps[message.topic];
  const auto last = s.lastReleased.find(message.topic);
  if (held.count(stamp) > 0 || (last != s.lastReleased.end() && last->second == stamp)) {
    ++c.duplicate;
    return false;
  }
  const bool isCamera = isCameraMessage(message);
  if (stamp < (isCamera ? s.releasedCamera : s.releasedState)) {
    ++c.late;
    return false;
  }
  ++c.accepted;
  s.newest = std::max(s.newest, stamp);
  held.insert(stamp);
  auto& queue = isCamera ? s.camera : s.state;
  queue.emplace(Key{stamp, s.sequence++}, std::move(message));
  if (isCamera) s.boundHeldFrames();
  return true;
}

void SensorSync::setStateWatermark(Nanoseconds t) { impl_->watermark = std::max(impl_->watermark, t); }

std::optional<SensorMessage> SensorSync::pop() {
  Impl& s = *impl_;
  const Nanoseconds horizon = s.horizon();
  const bool full = s.state.size() > s.opt.maxBuffered;
  const bool stateReady = !s.state.empty() && (s.state.begin()->first.stamp <= horizon || full);
  const bool cameraReady = !s.camera.empty() && s.camera.begin()->first.stamp <= horizon &&
                           s.camera.begin()->first.stamp <= s.watermark;
  if (stateReady && (!cameraReady || s.state.begin()->first < s.camera.begin()->first)) {
    if (s.state.begin()->first.stamp > horizon) ++s.counters[s.state.begin()->second.topic].forcedEarly;
    return s.take(s.state, s.releasedState);
  }
  if (cameraReady) return s.take(s.camera, s.releasedCamera);
  return std::nullopt;
}

void SensorSync::flush() { impl_->flushed = true; }

std::size_t SensorSync::discardHeld() {
  Impl& s = *impl_;
  const std::size_t n = s.camera.size();
  for (auto& [key, message] : s.camera) {
    ++s.counters[message.topic].discarded;
    auto& h = s.heldStamps[message.topic];
    h.erase(h.find(key.stamp));
    s.releasedCamera = std::max(s.releasedCamera, key.stamp);
  }
  s.camera.clear();
  return n;
}

std::size_t SensorSync::buffered() const { return impl_->state.size() + impl_->camera.size(); }

const std::map<std::string, StreamCounters>& SensorSync::counters() const { return impl_->counters; }

const std::vector<LiveStreamCounters>& SensorSync::liveStreams() const { return impl_->liveCounters; }

}  // namespace thermomap::drivers
