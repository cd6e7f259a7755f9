#pragma once
// UDP datagrams from a pcap capture (libpcap; Ethernet, VLAN, Linux cooked and raw IP links;
// IPv4 with fragment reassembly, IPv6). What is not UDP is skipped and counted; a file that is
// not a capture, or one cut off mid-record, is one InputError naming the path. The pcap headers
// stay in the .cpp.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/time.hpp"

namespace thermomap::drivers {

struct UdpDatagram {
  Nanoseconds captureTime = 0;
  std::uint16_t sourcePort = 0, destinationPort = 0;
  std::vector<std::uint8_t> payload;
};

class PcapReader {
 public:
  explicit PcapReader(const std::string& path);
  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;

  // The next UDP datagram; false at the end of the capture.
  bool next(UdpDatagram& datagram);
  // Records that were not UDP datagrams, by reason ("not IP", "truncated record").
  const std::map<std::string, std::uint64_t>& skipped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::drivers
