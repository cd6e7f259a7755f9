#pragma once
// A live Ouster LiDAR+IMU for recording: the UDP source on a receive thread of its own (so a
// slow consumer, e.g. a bag being written, does not make the kernel drop packets), its scans and
// IMU samples stamped on the host clock and handed over through a bounded queue.
//
// Stamps: the sensor's clock (its internal oscillator or PTP) mapped onto the host clock by one
// HostClockMapper for both streams, fed with the kernel receive time of each datagram: an IMU
// sample with its own packet, a scan's last column with the packet that completed the scan.
// Each message is stamped clockSettle (sensor time) after it arrived, with the estimate that the
// packets of that interval refined: the first packets of a run are often the late ones (a host
// busy starting up), and stamping them at once would leave a step in the stamps a moment later.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

#include "drivers/ouster/udp_source.hpp"

namespace thermomap::drivers {

struct LiveOusterOptions {
  ouster::UdpOptions udp;
  std::size_t maxQueuedScans = 32;      // more waiting for pop(): dropped and counted
  std::size_t maxQueuedImu = 4096;
  Nanoseconds clockSettle = 1'000'000'000;  // delay before a message is stamped and queued
};

struct LiveOusterCounters {
  ouster::RecordedStats stream;            // packets, scans, incomplete scans, IMU samples, skipped
  std::uint64_t badPackets = 0;            // sum of stream.skipped
  std::uint64_t droppedDatagrams = 0;      // by the kernel: socket buffer full
  std::uint64_t droppedQueueFull = 0;      // decoded, but pop() did not keep up
  std::uint64_t clockSteps = 0;            // the sensor clock jumped back: the mapping restarted
  Nanoseconds clockOffset = 0;             // host - sensor clock, ns
};

class LiveOuster {
 public:
  // Binds the ports (throws InputError naming address and port) and starts receiving.
  LiveOuster(const ouster::Metadata& metadata, const LiveOusterOptions& options);
  ~LiveOuster();
  LiveOuster(const LiveOuster&) = delete;
  LiveOuster& operator=(const LiveOuster&) = delete;

  // Stops receiving (the scan in progress is discarded); what is queued can still be popped.
  void stop();
  // Throws InputError when the receive thread failed.
  std::optional<SensorMessage> pop(std::chrono::milliseconds timeout);
  LiveOusterCounters counters() const;
  int lidarPort() const;
  int imuPort() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::drivers
