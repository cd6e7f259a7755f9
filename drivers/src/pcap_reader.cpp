#include "drivers/pcap_reader.hpp"

#include <pcap/pcap.h>

#include <cstring>
#include <filesystem>
#include <tuple>

#include "core/error.hpp"

namespace thermomap::drivers {
namespace {

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] << 8 | p[1]); }

// IPv4 fragments of one datagram, until the last one arrives and the bytes are contiguous.
struct Fragments {
  std::map<std::uint32_t, std::vector<std::uint8_t>> pieces;  // by offset
  std::uint32_t total = 0;                                    // known once the last fragment arrived
};
using FragmentKey = std::tuple<std::uint32_t, std::uint32_t, std::uint16_t, std::uint8_t>;

}  // namespace

struct PcapReader::Impl {
  std::string path;
  pcap_t* pcap = nullptr;
  int link = 0;
  std::map<std::string, std::uint64_t> skipped;
  std::map<FragmentKey, Fragments> fragments;

  ~Impl() {
    if (pcap) pcap_close(pcap);
  }

  // The UDP datagram in an IP packet, or false (counted).
  bool fromIp(const std::uint8_t* ip, std::size_t n, Nanoseconds t, UdpDatagram& out) {
    if (n < 1) return skip("empty IP packet");
    const int version = ip[0] >> 4;
    const std::uint8_t* udp = nullptr;
    std::size_t udpSize = 0;
    std::vector<std::uint8_t> reassembled;
    if (version == 4) {
      if (n < 20) return skip("truncated IPv4 header");
      const std::size_t ihl = static_cast<std::size_t>(ip[0] & 15) * 4;
      const std::size_t total = be16(ip + 2);
      if (ihl < 20 || total < ihl || total > n) return skip("IPv4 packet longer than its record");
      if (ip[9] != 17) return skip("IP packet that is not UDP");
      const std::uint16_t flags = be16(ip + 6);
      const bool more = (flags & 0x2000) != 0;
      const std::uint32_t offset = static_cast<std::uint32_t>(flags & 0x1FFF) * 8;
      udp = ip + ihl;
      udpSize = total - ihl;
      if (more || offset > 0) {
        std::uint32_t src, dst;
        std::memcpy(&src, ip + 12, 4);
        std::memcpy(&dst, ip + 16, 4);
        // Fragments whose datagram never completes must not pile up without bound.
        if (fragments.size() > 256) {
          skipped["IPv4 fragments of datagrams that never completed"] += fragments.size();
          fragments.clear();
        }
        Fragments& f = fragments[{src, dst, be16(ip + 4), ip[9]}];
        f.pieces[offset].assign(udp, udp + udpSize);
        if (!more) f.total = offset + static_cast<std::uint32_t>(udpSize);
        if (f.total == 0) return false;
        std::uint32_t covered = 0;
        for (const auto& [o, piece] : f.pieces) {
          if (o > covered) return false;  // a gap: more fragments to come
          covered = std::max(covered, o + static_cast<std::uint32_t>(piece.size()));
        }
        if (covered < f.total) return false;
        reassembled.assign(f.total, 0);
        for (const auto& [o, piece] : f.pieces)
          std::memcpy(reassembled.data() + o, piece.data(), std::min<std::size_t>(piece.size(), f.total - o));
        fragments.erase({src, dst, be16(ip + 4), ip[9]});
        udp = reassembled.data();
        udpSize = reassembled.size();
      }
    } else if (version == 6) {
      if (n < 40) return skip("truncated IPv6 header");
      if (ip[6] != 17) return skip("IP packet that is not UDP");
      const std::size_t payload = be16(ip + 4);
      if (40 + payload > n) return skip("IPv6 packet longer than its record");
      udp = ip + 40;
      udpSize = payload;
    } else {
      return skip("not IP");
    }
    if (udpSize < 8) return skip("truncated UDP header");
    const std::size_t length = be16(udp + 4);
    if (length < 8 || length > udpSize) return skip("UDP datagram longer than its packet");
    out.captureTime = t;
    out.sourcePort = be16(udp);
    out.destinationPort = be16(udp + 2);
    out.payload.assign(udp + 8, udp + length);
    return true;
  }

  bool skip(const char* reason) {
    ++skipped[reason];
    return false;
  }
};

PcapReader::PcapReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such capture file");
  char error[PCAP_ERRBUF_SIZE] = {};
  impl_->pcap = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, error);
  if (!impl_->pcap) throw InputError(path + ": not a pcap capture: " + error);
  impl_->link = pcap_datalink(impl_->pcap);
  if (impl_->link != DLT_EN10MB && impl_->link != DLT_LINUX_SLL && impl_->link != DLT_RAW && impl_->link != DLT_NULL &&
      impl_->link != DLT_LOOP && impl_->link != DLT_IPV4 && impl_->link != DLT_IPV6)
    throw InputError(path + ": pcap link type " + std::to_string(impl_->link) + " is not supported");
}

PcapReader::~PcapReader() = default;

bool PcapReader::next(UdpDatagram& out) {
  for (;;) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(impl_->pcap, &header, &data);
    if (rc == PCAP_ERROR_BREAK) return false;
    if (rc != 1) throw InputError(impl_->path + ": corrupt capture: " + pcap_geterr(impl_->pcap));
    const std::size_t n = header->caplen;
    if (header->caplen < header->len) {
      ++impl_->skipped["record cut short by the capture's snap length"];
      continue;
    }
    const Nanoseconds t = static_cast<Nanoseconds>(header->ts.tv_sec) * kNanosecondsPerSecond + header->ts.tv_usec;
    const std::uint8_t* p = data;
    std::size_t off = 0;
    switch (impl_->link) {
      case DLT_EN10MB: {
        if (n < 14) {
          impl_->skip("truncated Ethernet header");
          continue;
        }
        std::uint16_t type = be16(p + 12);
        off = 14;
        while ((type == 0x8100 || type == 0x88A8) && n >= off + 4) {  // VLAN tags
          type = be16(p + off + 2);
          off += 4;
        }
        if (type != 0x0800 && type != 0x86DD) {
          impl_->skip("not IP");
          continue;
        }
        break;
      }
      case DLT_LINUX_SLL: off = 16; break;
      case DLT_NULL:
      case DLT_LOOP: off = 4; break;
      default: off = 0; break;
    }
    if (off > n) {
      impl_->skip("truncated link header");
      continue;
    }
    if (impl_->fromIp(p + off, n - off, t, out)) return true;
  }
}

const std::map<std::string, std::uint64_t>& PcapReader::skipped() const { return impl_->skipped; }

}  // namespace thermomap::drivers
