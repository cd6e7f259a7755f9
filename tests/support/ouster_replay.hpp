#pragma once
// A real Ouster capture replayed to local UDP ports at the sensor's pace, as the live sensor
// would send it (thermomap record --rig, thermomap map --live), and free UDP ports to send to.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <thread>
#include <vector>

#include "drivers/ouster/metadata.hpp"
#include "drivers/pcap_reader.hpp"

namespace thermomap::test {

// The real capture the live tests replay (shared/data/ouster: its .pcap and .json).
inline constexpr const char* kOusterCapture = "OS-0-128-U1_v2.3.0_1024x10";

// A UDP port on 127.0.0.1 that nothing holds now, below the kernel's ephemeral range (32768 and
// up): an ephemeral port, once released, may be handed to Aravis' stream socket, which would
// then receive the replayed Ouster packets as GVSP.
inline int freeUdpPort() {
  static int next = 20000 + static_cast<int>(::getpid() % 500) * 20;
  for (int tries = 0; tries < 1000; ++tries) {
    const int port = next++;
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool free = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
    ::close(fd);
    if (free) return port;
  }
  ADD_FAILURE() << "no free UDP port";
  return 0;
}

template <class T>
void addTo(std::vector<std::uint8_t>& p, std::size_t offset, T delta) {
  T v;
  std::memcpy(&v, p.data() + offset, sizeof v);
  v = static_cast<T>(v + delta);
  std::memcpy(p.data() + offset, &v, sizeof v);
}

// Sends the capture's datagrams at their captured pace, over and over. Loop k adds k to the
// lidar frame ids and k frame periods to every lidar column and IMU timestamp, so the decoder
// sees one continuous sensor. Each loop ends with one 100-byte datagram that is no Ouster packet.
// With `lateStart`, the datagrams of the first 200 ms leave that much late and the next ones
// catch up at once: what a host still busy starting up does to the first packets.
class OusterReplay {
 public:
  OusterReplay(const std::filesystem::path& pcap, const drivers::ouster::Metadata& m, int lidarPort, int imuPort,
               std::chrono::milliseconds lateStart = std::chrono::milliseconds(0))
      : meta_(m), lateStart_(lateStart) {
    drivers::PcapReader reader(pcap.string());
    drivers::UdpDatagram d;
    while (reader.next(d)) datagrams_.push_back(d);
    to_[0] = address(lidarPort);
    to_[1] = address(imuPort);
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    thread_ = std::thread([this] { run(); });
  }
  ~OusterReplay() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  OusterReplay(const OusterReplay&) = delete;
  OusterReplay& operator=(const OusterReplay&) = delete;

 private:
  static sockaddr_in address(int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
  }

  void send(const std::vector<std::uint8_t>& p, int stream) {
    ::sendto(fd_, p.data(), p.size(), 0, reinterpret_cast<const sockaddr*>(&to_[stream]), sizeof to_[stream]);
  }

  void run() {
    const auto period = std::chrono::nanoseconds(static_cast<Nanoseconds>(1e9 / meta_.framesPerSecond));
    const auto start = std::chrono::steady_clock::now();
    const std::size_t columnBytes = (meta_.lidarPacketSize() - 64) / static_cast<std::size_t>(meta_.columnsPerPacket);
    for (std::uint16_t k = 0; !stop_; ++k) {
      const std::uint64_t shift = static_cast<std::uint64_t>(period.count()) * k;
      for (const drivers::UdpDatagram& d : datagrams_) {
        if (stop_) return;
        const std::chrono::nanoseconds sinceFirst(d.captureTime - datagrams_[0].captureTime);
        const bool late = k == 0 && sinceFirst < std::chrono::milliseconds(200);
        std::this_thread::sleep_until(start + period * k + sinceFirst + (late ? lateStart_ : std::chrono::milliseconds(0)));
        std::vector<std::uint8_t> p = d.payload;
        const bool imu = p.size() == meta_.imuPacketSize();
        if (imu) {
          for (std::size_t o : {0, 8, 16}) addTo<std::uint64_t>(p, o, shift);
        } else {
          addTo<std::uint16_t>(p, 2, k);
          for (int c = 0; c < meta_.columnsPerPacket; ++c)
            addTo<std::uint64_t>(p, 32 + static_cast<std::size_t>(c) * columnBytes, shift);
        }
        send(p, imu ? 1 : 0);
      }
      send(std::vector<std::uint8_t>(100, 0xab), 0);
    }
  }

  drivers::ouster::Metadata meta_;
  std::chrono::milliseconds lateStart_;
  std::vector<drivers::UdpDatagram> datagrams_;
  sockaddr_in to_[2];
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace thermomap::test
