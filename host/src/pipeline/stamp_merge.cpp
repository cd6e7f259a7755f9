#include "host/stamp_merge.hpp"

#include <algorithm>
#include <limits>

namespace thermomap::host {

StampMerge::StampMerge(Clock::duration silence, std::size_t maxBuffered)
    : silence_(silence), maxBuffered_(std::max<std::size_t>(maxBuffered, 1)) {}

int StampMerge::addStream(const std::string& name, Nanoseconds holdBack, Clock::duration startGrace,
                          Clock::time_point now) {
  StampMergeStream s;
  s.name = name;
  streams_.push_back(s);
  // Before its first message a stream counts as last heard startGrace - silence from now on.
  state_.push_back({holdBack, now, now + (startGrace - silence_), true});
  return int(streams_.size() - 1);
}

void StampMerge::push(int stream, drivers::SensorMessage message, Clock::time_point now) {
  StampMergeStream& s = streams_[std::size_t(stream)];
  const Nanoseconds stamp = drivers::stampOf(message);
  const auto* cloud = std::get_if<PointCloud>(&message.data);
  const Nanoseconds progress = cloud ? cloud->endStamp() : stamp;
  s.latest = s.messages == 0 ? progress : std::max(s.latest, progress);
  ++s.messages;
  state_[std::size_t(stream)].lastArrival = now;
  if (anyLeft_ && stamp < left_) ++s.outOfOrder;
  buffer_.emplace(stamp, std::move(message));
}

Nanoseconds StampMerge::watermark(Clock::time_point now) {
  Nanoseconds w = std::numeric_limits<Nanoseconds>::max();
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    State& st = state_[i];
    const bool active = now - st.lastArrival <= silence_;
    if (st.holding && !active) ++streams_[i].silences;
    st.holding = active;
    if (!active) continue;
    w = std::min(w, streams_[i].messages == 0 ? std::numeric_limits<Nanoseconds>::min()
                                              : streams_[i].latest - st.holdBack);
  }
  return w;
}

void StampMerge::emit(const Sink& sink) {
  auto first = buffer_.begin();
  drivers::SensorMessage m = std::move(first->second);
  left_ = anyLeft_ ? std::max(left_, first->first) : first->first;
  anyLeft_ = true;
  buffer_.erase(first);
  ++released_;
  sink(std::move(m));
}

void StampMerge::release(Clock::time_point now, const Sink& sink) {
  // What is already behind the messages that left waits for nothing more.
  const Nanoseconds limit = anyLeft_ ? std::max(watermark(now), left_) : watermark(now);
  while (!buffer_.empty()) {
    const bool due = buffer_.begin()->first <= limit;
    if (!due && buffer_.size() <= maxBuffered_) break;
    if (!due) ++forced_;
    emit(sink);
  }
}

void StampMerge::flush(const Sink& sink) {
  while (!buffer_.empty()) emit(sink);
}

}  // namespace thermomap::host
