#pragma once
// A live Ouster sensor over UDP: POSIX sockets on the lidar and IMU ports, feeding the same
// decoder as the pcap and bag readers. Single-threaded: the caller polls.
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "core/time.hpp"
#include "drivers/ouster/metadata.hpp"
#include "drivers/ouster/recorded.hpp"
#include "drivers/sensor_message.hpp"

namespace thermomap::drivers::ouster {

struct UdpOptions {
  std::string bindAddress = "0.0.0.0";  // IPv4 address to listen on
  int lidarPort = -1, imuPort = -1;     // -1: the metadata's ports; 0: any free port
  int receiveBufferBytes = 8 << 20;     // a full frame of the largest sensors, so bursts are not dropped
  RecordedOptions topics;
};

class UdpSource {
 public:
  // Throws InputError naming the address and port when a socket cannot be bound.
  UdpSource(const Metadata& metadata, const UdpOptions& options = {});
  ~UdpSource();
  UdpSource(const UdpSource&) = delete;
  UdpSource& operator=(const UdpSource&) = delete;

  int lidarPort() const;  // the ports actually bound
  int imuPort() const;

  // Waits up to `timeout` for the first datagram, then takes every datagram already queued,
  // decodes them and delivers what completes. Returns the number of datagrams taken.
  std::size_t poll(std::chrono::milliseconds timeout, const std::function<bool(const SensorMessage&)>& sink);
  void flush(const std::function<bool(const SensorMessage&)>& sink);  // the scan in progress
  RecordedStats stats() const;
  // Inside the sink: the kernel's receive time (host clock, ns since the epoch) of the datagram
  // whose decoding delivered the message (for a scan: the first packet of the next frame).
  Nanoseconds arrival() const;
  // Datagrams the kernel dropped because a socket's receive buffer was full (SO_RXQ_OVFL).
  std::uint64_t droppedDatagrams() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::drivers::ouster
