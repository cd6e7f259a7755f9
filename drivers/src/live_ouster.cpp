#include "drivers/live_ouster.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <string>
#include <thread>

#include "core/error.hpp"
#include "drivers/host_clock.hpp"

namespace thermomap::drivers {
namespace {

// A sensor clock stepping back by more than this restarted (reboot, PTP re-lock); less is the
// usual reordering between the two streams (an IMU sample read before the scan's last column
// but sent after it), which must not throw away the offset estimate.
constexpr Nanoseconds kClockStep = 1'000'000'000;

}  // namespace

struct LiveOuster::Impl {
  LiveOusterOptions options;
  ouster::UdpSource source;

  // Receive thread only (and stop() after joining it).
  struct Pending {
    SensorMessage message;
    Nanoseconds device;  // the sensor stamp the clock mapping is applied to
  };
  HostClockMapper clock;
  Nanoseconds lastDevice = 0;
  std::deque<Pending> pending;  // waiting clockSettle for the offset estimate to settle

  mutable std::mutex mutex;  // everything below
  std::condition_variable ready;
  std::deque<SensorMessage> queue;
  std::size_t queuedScans = 0, queuedImu = 0;
  LiveOusterCounters counts;
  std::string error;  // what stopped the receive thread
  std::atomic<bool> stopping{false};
  std::thread receiver;

  Impl(const ouster::Metadata& m, const LiveOusterOptions& o) : options(o), source(m, o.udp) {}

  static Nanoseconds deviceStamp(const SensorMessage& m) {
    if (const auto* cloud = std::get_if<PointCloud>(&m.data)) return cloud->endStamp();
    return std::get<ImuSample>(m.data).stamp;
  }

  bool take(const SensorMessage& m) {
    if (!std::holds_alternative<PointCloud>(m.data) && !std::holds_alternative<ImuSample>(m.data)) return true;
    const Nanoseconds device = deviceStamp(m);
    if (clock.valid() && device < lastDevice && lastDevice - device > kClockStep) {
      release(std::numeric_limits<Nanoseconds>::max());  // on the old mapping
      clock.reset();
      std::lock_guard lock(mutex);
      ++counts.clockSteps;
    }
    if (!clock.valid() || device >= lastDevice) {
      clock.map(device, source.arrival());
      lastDevice = device;
    }  // else: the usual small reordering between the streams; it only waits for its stamp
    pending.push_back({m, device});
    release(lastDevice - options.clockSettle);
    return true;
  }

  // Stamps and queues the pending messages up to the sensor time `upTo`.
  void release(Nanoseconds upTo) {
    while (!pending.empty() && pending.front().device <= upTo) {
      Pending p = std::move(pending.front());
      pending.pop_front();
      const Nanoseconds host = p.device + clock.offset();
      if (auto* cloud = std::get_if<PointCloud>(&p.message.data))
        cloud->stamp = host - (p.device - cloud->stamp);
      else
        std::get<ImuSample>(p.message.data).stamp = host;
      enqueue(std::move(p.message));
    }
  }

  void enqueue(SensorMessage m) {
    const bool scan = std::holds_alternative<PointCloud>(m.data);
    std::lock_guard lock(mutex);
    std::size_t& queued = scan ? queuedScans : queuedImu;
    if (queued >= (scan ? options.maxQueuedScans : options.maxQueuedImu)) {
      ++counts.droppedQueueFull;
      return;
    }
    ++queued;
    queue.push_back(std::move(m));
    ready.notify_one();
  }

  void snapshot() {
    const ouster::RecordedStats s = source.stats();
    std::uint64_t bad = 0;
    for (const auto& [reason, n] : s.skipped) bad += n;
    std::lock_guard lock(mutex);
    counts.stream = s;
    counts.badPackets = bad;
    counts.droppedDatagrams = source.droppedDatagrams();
    counts.clockOffset = clock.offset();
  }

  void receive() {
    try {
      const auto sink = [this](const SensorMessage& m) { return take(m); };
      while (!stopping) {
        source.poll(std::chrono::milliseconds(50), sink);
        snapshot();
      }
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex);
      error = e.what();
      ready.notify_all();
    }
  }
};

LiveOuster::LiveOuster(const ouster::Metadata& metadata, const LiveOusterOptions& options)
    : impl_(std::make_unique<Impl>(metadata, options)) {
  impl_->receiver = std::thread([this] { impl_->receive(); });
}

LiveOuster::~LiveOuster() { stop(); }

void LiveOuster::stop() {
  impl_->stopping = true;
  if (!impl_->receiver.joinable()) return;
  impl_->receiver.join();
  impl_->release(std::numeric_limits<Nanoseconds>::max());
  impl_->snapshot();
}

std::optional<SensorMessage> LiveOuster::pop(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mutex);
  impl_->ready.wait_for(lock, timeout, [this] { return !impl_->queue.empty() || !impl_->error.empty(); });
  if (impl_->queue.empty()) {
    if (!impl_->error.empty()) throw InputError("Ouster UDP receiver stopped: " + impl_->error);
    return std::nullopt;
  }
  SensorMessage m = std::move(impl_->queue.front());
  impl_->queue.pop_front();
  --(std::holds_alternative<PointCloud>(m.data) ? impl_->queuedScans : impl_->queuedImu);
  return m;
}

LiveOusterCounters LiveOuster::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counts;
}

int LiveOuster::lidarPort() const { return impl_->source.lidarPort(); }
int LiveOuster::imuPort() const { return impl_->source.imuPort(); }

}  // namespace thermomap::drivers
