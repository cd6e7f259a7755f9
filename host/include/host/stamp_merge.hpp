#pragma once
// Merges live streams that hand out their messages with different delays (the live Ouster about
// 1 s after arrival, so that its host-clock stamps are settled; cameras at once) into one stamp
// order. Messages wait in a reorder buffer keyed by stamp and leave up to the watermark: the
// smallest "latest stamp" over the streams still delivering, each less its hold-back (a scan is
// stamped at its start but handed out after its end). A stream silent for longer than `silence`
// (or, before its first message, than its start grace) stops holding the others back, and that is
// counted. A message older than what already left is passed on at the next release and counted
// as out of order; beyond maxBuffered messages the oldest leave early (counted as forced).
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "drivers/sensor_message.hpp"

namespace thermomap::host {

struct StampMergeStream {
  std::string name;
  std::uint64_t messages = 0;
  std::uint64_t outOfOrder = 0;  // stamp before the watermark that had already left
  std::uint64_t silences = 0;    // times it stopped holding the others back
  Nanoseconds latest = 0;        // newest progress stamp (a scan's end, else the stamp)
};

class StampMerge {
 public:
  using Clock = std::chrono::steady_clock;
  using Sink = std::function<void(drivers::SensorMessage)>;

  explicit StampMerge(Clock::duration silence = std::chrono::seconds(2), std::size_t maxBuffered = 8192);

  // holdBack: how far before its latest stamp a later message of this stream may still be
  // stamped; startGrace: how long it holds the others back before its first message.
  int addStream(const std::string& name, Nanoseconds holdBack, Clock::duration startGrace, Clock::time_point now);
  void push(int stream, drivers::SensorMessage message, Clock::time_point now);
  // Hands the messages up to the watermark to sink, in stamp order.
  void release(Clock::time_point now, const Sink& sink);
  void flush(const Sink& sink);  // end of input: everything, in stamp order

  Nanoseconds watermark(Clock::time_point now);  // max() when no stream holds the others back
  const std::vector<StampMergeStream>& streams() const { return streams_; }
  std::uint64_t released() const { return released_; }
  std::uint64_t forced() const { return forced_; }
  std::size_t buffered() const { return buffer_.size(); }

 private:
  struct State {
    Nanoseconds holdBack;
    Clock::time_point created, lastArrival;
    bool holding = true;
  };
  void emit(const Sink& sink);

  Clock::duration silence_;
  std::size_t maxBuffered_;
  std::vector<StampMergeStream> streams_;
  std::vector<State> state_;
  std::multimap<Nanoseconds, drivers::SensorMessage> buffer_;
  Nanoseconds left_ = 0;  // the newest stamp that left
  bool anyLeft_ = false;
  std::uint64_t released_ = 0, forced_ = 0;
};

}  // namespace thermomap::host
