#include "drivers/ouster/udp_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <vector>

#include "core/error.hpp"
#include "ouster/router.hpp"

namespace thermomap::drivers::ouster {
namespace {

int bindUdp(const std::string& address, int port, int bufferBytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InputError(std::string("cannot create a UDP socket: ") + std::strerror(errno));
  // No SO_REUSEADDR: a second receiver on the same port would silently take half the packets.
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &bufferBytes, sizeof bufferBytes);
  // Kernel receive times (so a batch drained at once keeps its true arrival times) and the
  // count of datagrams dropped on a full buffer.
  ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);
  ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    ::close(fd);
    throw InputError("Ouster UDP: '" + address + "' is not an IPv4 address");
  }
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd);
    throw InputError("Ouster UDP: cannot bind " + address + ":" + std::to_string(port) + ": " + std::strerror(e));
  }
  return fd;
}

int boundPort(int fd) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  return ntohs(a.sin_port);
}

}  // namespace

struct UdpSource::Impl {
  Router router;
  int lidarFd = -1, imuFd = -1;
  std::vector<std::uint8_t> buffer = std::vector<std::uint8_t>(65536);
  Nanoseconds arrival = 0;
  std::uint32_t overflow[2] = {0, 0};  // SO_RXQ_OVFL: the kernel's running drop count per socket

  // One datagram into `buffer`, with its receive time and the socket's drop count; -1 if none.
  ssize_t receive(int fd, int index) {
    iovec io{buffer.data(), buffer.size()};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &io;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT);
    if (n < 0) return n;
    arrival = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec t{};
        std::memcpy(&t, CMSG_DATA(c), sizeof t);
        arrival = static_cast<Nanoseconds>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::memcpy(&overflow[index], CMSG_DATA(c), sizeof(std::uint32_t));
      }
    }
    if (arrival == 0) {
      timespec t{};
      ::clock_gettime(CLOCK_REALTIME, &t);
      arrival = static_cast<Nanoseconds>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
    }
    return n;
  }

  Impl(const Metadata& m, const UdpOptions& o) : router(m, o.topics) {}
  ~Impl() {
    if (lidarFd >= 0) ::close(lidarFd);
    if (imuFd >= 0) ::close(imuFd);
  }
};

UdpSource::UdpSource(const Metadata& metadata, const UdpOptions& o) : impl_(std::make_unique<Impl>(metadata, o)) {
  impl_->lidarFd = bindUdp(o.bindAddress, o.lidarPort >= 0 ? o.lidarPort : metadata.udpPortLidar, o.receiveBufferBytes);
  impl_->imuFd = bindUdp(o.bindAddress, o.imuPort >= 0 ? o.imuPort : metadata.udpPortImu, o.receiveBufferBytes);
}

UdpSource::~UdpSource() = default;

int UdpSource::lidarPort() const { return boundPort(impl_->lidarFd); }
int UdpSource::imuPort() const { return boundPort(impl_->imuFd); }

std::size_t UdpSource::poll(std::chrono::milliseconds timeout, const std::function<bool(const SensorMessage&)>& sink) {
  pollfd fds[2] = {{impl_->lidarFd, POLLIN, 0}, {impl_->imuFd, POLLIN, 0}};
  const int ready = ::poll(fds, 2, static_cast<int>(timeout.count()));
  if (ready < 0 && errno != EINTR) throw InputError(std::string("Ouster UDP: poll failed: ") + std::strerror(errno));
  if (ready <= 0) return 0;
  std::size_t taken = 0;
  // Drain both sockets; the lidar and IMU streams are decoded independently, so their order
  // between sockets does not matter.
  for (bool any = true; any;) {
    any = false;
    for (int index : {0, 1}) {
      const ssize_t n = impl_->receive(index == 0 ? impl_->lidarFd : impl_->imuFd, index);
      if (n < 0) continue;  // EAGAIN: nothing queued
      any = true;
      ++taken;
      if (!impl_->router.packet(impl_->buffer.data(), static_cast<std::size_t>(n), sink)) return taken;
    }
  }
  return taken;
}

void UdpSource::flush(const std::function<bool(const SensorMessage&)>& sink) { impl_->router.flush(sink); }
RecordedStats UdpSource::stats() const { return impl_->router.stats(); }
Nanoseconds UdpSource::arrival() const { return impl_->arrival; }
std::uint64_t UdpSource::droppedDatagrams() const {
  return std::uint64_t{impl_->overflow[0]} + impl_->overflow[1];
}

}  // namespace thermomap::drivers::ouster
