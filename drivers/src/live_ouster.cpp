#include "drivers/live_ouster.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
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

  // Receive thread only.
  HostClockMapper clock;
  Nanoseconds lastDevice = 0;

  mutable std::mutex mutex;  // everything below
  std::condition_variable ready;
  std::deque<SensorMessage> queue;
  std::size_t queuedScans = 0, queuedImu = 0;
  LiveOusterCounters counts;
  std::string error;  // what stopped the receive thread
  std::atomic<bool> stopping{false};
  std::thread receiver;

  Impl(const ouster::Metadata& m, const LiveOusterOptions& o) : options(o), source(m, o.udp) {}

  Nanoseconds toHost(Nanoseconds device, Nanoseconds arrival, std::uint64_t& steps) {
    if (clock.valid() && device < lastDevice) {
      if (lastDevice - device <= kClockStep) return device + clock.offset();
      clock.reset();
      ++steps;
    }
    lastDevice = device;
    return clock.map(device, arrival);
  }

  bool take(const SensorMessage& m) {
    SensorMessage copy = m;
    std::uint64_t steps = 0;
    if (auto* cloud = std::get_if<PointCloud>(&copy.data)) {
      const Nanoseconds end = cloud->endStamp();
      cloud->stamp = toHost(end, source.arrival(), steps) - (end - cloud->stamp);
    } else if (auto* imu = std::get_if<ImuSample>(&copy.data)) {
      imu->stamp = toHost(imu->stamp, source.arrival(), steps);
    }
    const bool scan = std::holds_alternative<PointCloud>(copy.data);
    std::lock_guard lock(mutex);
    counts.clockSteps += steps;
    std::size_t& queued = scan ? queuedScans : queuedImu;
    if (queued >= (scan ? options.maxQueuedScans : options.maxQueuedImu)) {
      ++counts.droppedQueueFull;
      return true;
    }
    ++queued;
    queue.push_back(std::move(copy));
    ready.notify_one();
    return true;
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
