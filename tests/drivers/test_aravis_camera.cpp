// AravisCamera against Aravis' fake GigE Vision camera over real GVCP/GVSP on loopback: the
// test pattern arrives intact, settings reach the camera, packet loss never delivers a broken
// frame, and a camera that vanishes and comes back is reopened.
//
// The fake camera's Mono8 pattern is pixel(x, y) = (x + y + block id) mod 255, scaled by
// 1 + gain + log10(exposure / 10 ms) and clamped to 255; it stamps frames with the host's
// real-time clock, so the mapped stamps must agree with the host clock.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "drivers/aravis_camera.hpp"
#include "drivers/test_aravis_fake_camera.hpp"

using namespace thermomap;
using namespace std::chrono_literals;

namespace {

Nanoseconds hostNow() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::vector<Image> grab(drivers::AravisCamera& camera, std::size_t count, std::chrono::milliseconds limit) {
  std::vector<Image> frames;
  const auto end = std::chrono::steady_clock::now() + limit;
  while (frames.size() < count && std::chrono::steady_clock::now() < end)
    if (auto m = camera.pop(100ms)) frames.push_back(std::get<Image>(std::move(m->data)));
  return frames;
}

// Pixels that break the fake camera's Mono8 pattern (gain 0, exposure 10 ms: scale 1).
int patternErrors(const Image& image) {
  const int base = image.row<std::uint8_t>(0)[0];
  int errors = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) errors += image.row<std::uint8_t>(y)[x] != (x + y + base) % 255;
  return errors;
}

// Frames the camera sent from the first delivered frame to the last, read from the pattern:
// its ramp advances by one per block id.
long blockSpan(const std::vector<Image>& frames) {
  long span = frames.empty() ? 0 : 1;
  for (std::size_t i = 1; i < frames.size(); ++i)
    span += (frames[i].row<std::uint8_t>(0)[0] - frames[i - 1].row<std::uint8_t>(0)[0] + 255) % 255;
  return span;
}

void expectConsistent(const drivers::AravisCameraCounters& c) {
  EXPECT_EQ(c.received, c.ok + c.incomplete + c.dropped);
  EXPECT_EQ(c.dropped, c.droppedNoBuffer + c.droppedQueueFull);
}

}  // namespace

TEST(AravisCamera, StreamsTheTestPatternOnTheHostClock) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake;
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.topic = "/rgb/image_raw";
  o.pixelFormat = PixelFormat::Gray8;
  o.frameRateHz = 50;
  o.queueCapacity = 200;
  drivers::AravisCamera camera(o);
  EXPECT_NE(camera.description().find("Fake GV01 at 127.0.0.1: 512x512 Mono8"), std::string::npos)
      << camera.description();
  std::optional<drivers::SensorMessage> first = camera.pop(3000ms);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->topic, "/rgb/image_raw");
  std::vector<Image> frames = grab(camera, 40, 5000ms);
  ASSERT_GE(frames.size(), 30u);
  for (const Image& f : frames) {
    ASSERT_EQ(f.width, 512);
    ASSERT_EQ(f.height, 512);
    ASSERT_EQ(f.format, PixelFormat::Gray8);
    EXPECT_EQ(patternErrors(f), 0);
  }
  for (std::size_t i = 1; i < frames.size(); ++i) {
    SCOPED_TRACE(i);
    const Nanoseconds dt = frames[i].stamp - frames[i - 1].stamp;
    ASSERT_GT(dt, 0);
    // The ramp advances once per frame the camera makes, the device clock once per 20 ms period:
    // content and timestamps tell the same story, frame by frame. A loaded machine can make the
    // fake camera late (one frame over several periods) and then quick (the next one early), so
    // the content advances by at least one frame and by no more than the periods that passed.
    const long periods = std::lround(static_cast<double>(dt) / 20e6);
    const int ramp = (frames[i].row<std::uint8_t>(0)[0] - frames[i - 1].row<std::uint8_t>(0)[0] + 255) % 255;
    EXPECT_GE(ramp, 1);
    EXPECT_LE(ramp, std::max(1L, periods));
  }
  // Device stamps mapped onto the host clock: the offset is the smallest transfer latency.
  EXPECT_GE(camera.clockOffset(), 0);
  EXPECT_LT(camera.clockOffset(), 100'000'000);
  EXPECT_LT(std::abs(hostNow() - frames.back().stamp), 2 * kNanosecondsPerSecond);
  const drivers::AravisCameraCounters c = camera.counters();
  expectConsistent(c);
  EXPECT_GE(c.ok, frames.size() + 1);
  EXPECT_GE(static_cast<double>(c.ok), 0.9 * static_cast<double>(c.received));
  EXPECT_GE(static_cast<long>(c.received), blockSpan(frames) + 1);  // + the first frame, popped apart
  EXPECT_LE(static_cast<long>(c.received), blockSpan(frames) + 20);
  EXPECT_EQ(c.reconnects, 0u);
}

TEST(AravisCamera, SetsPixelFormatRegionGainAndExposure) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake;
  struct Case {
    PixelFormat format;
    std::size_t bytes;
  };
  for (const Case& k : {Case{PixelFormat::Gray16, 2}, Case{PixelFormat::Rgb8, 3}, Case{PixelFormat::BayerRggb8, 1}}) {
    SCOPED_TRACE(encodingName(k.format));
    drivers::AravisCameraOptions o;
    o.device = "127.0.0.1";
    o.pixelFormat = k.format;
    o.width = 320;
    o.height = 240;
    drivers::AravisCamera camera(o);
    const std::vector<Image> frames = grab(camera, 2, 4000ms);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0].format, k.format);
    EXPECT_EQ(frames[0].width, 320);
    EXPECT_EQ(frames[0].height, 240);
    EXPECT_EQ(frames[0].data.size(), 320u * 240u * k.bytes);
    if (k.format == PixelFormat::Gray16) {  // the Mono16 ramp sits in the high byte
      const auto* row = frames[0].row<std::uint16_t>(5);
      EXPECT_EQ(((row[7] >> 8) - (row[0] >> 8) + 255) % 255, 7);
    }
  }
  // Gain 1 doubles the ramp (scale 1 + gain); exposure 10 ms keeps log10(1) = 0.
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.pixelFormat = PixelFormat::Gray8;
  o.gainDb = 1.0;
  o.exposureUs = 10000.0;
  drivers::AravisCamera camera(o);
  const std::vector<Image> frames = grab(camera, 1, 4000ms);
  ASSERT_EQ(frames.size(), 1u);
  const Image& f = frames[0];
  // Where the ramp is small (below 128) the doubled value is exact and even.
  int checked = 0, wrong = 0;
  for (int x = 1; x < f.width; ++x) {
    const int v0 = f.row<std::uint8_t>(0)[x - 1], v1 = f.row<std::uint8_t>(0)[x];
    if (v0 < 250 && v1 < 250 && v1 > v0) {
      ++checked;
      wrong += (v1 - v0 != 2) || (v1 % 2 != 0);
    }
  }
  EXPECT_GT(checked, 50);
  EXPECT_EQ(wrong, 0);
}

TEST(AravisCamera, SoftwareTriggerExposesOneFramePerTrigger) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake;
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.trigger = drivers::TriggerMode::Software;
  drivers::AravisCamera camera(o);
  // Sized before the first frame (Aravis itself sizes it only when a frame begins): the asked
  // size or the kernel's cap, whichever is less; Linux reports twice what it grants.
  // Without the sysctl (a network namespace of its own), at least more than the usual default.
  std::size_t rmemMax = 0;
  std::ifstream("/proc/sys/net/core/rmem_max") >> rmemMax;
  if (rmemMax > 0) EXPECT_GE(camera.receiveBufferBytes(), std::min(o.socketBufferBytes, rmemMax)) << "rmem_max " << rmemMax;
  else EXPECT_GT(camera.receiveBufferBytes(), 212992u);
  EXPECT_FALSE(camera.pop(700ms)) << "a triggered camera streamed without a trigger";
  int delivered = 0;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(camera.softwareTrigger());
    delivered += camera.pop(2000ms) ? 1 : 0;
  }
  EXPECT_EQ(delivered, 3);
  EXPECT_FALSE(camera.pop(500ms));
  EXPECT_EQ(camera.counters().ok, 3u);
}

TEST(AravisCamera, HardwareTriggerWaitsForTheLine) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake;
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.trigger = drivers::TriggerMode::Hardware;
  o.triggerLine = "Line0";
  {
    drivers::AravisCamera camera(o);
    EXPECT_FALSE(camera.pop(700ms)) << "the camera streamed without a pulse on Line0";
    EXPECT_TRUE(camera.connected());  // no frames is not a lost camera when triggered
  }
  o.triggerLine = "Line7";
  try {
    drivers::AravisCamera other(o);
    ADD_FAILURE() << "accepted a trigger line the camera does not have";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hardware trigger on Line7"), std::string::npos) << e.what();
  }
}

TEST(AravisCamera, PacketLossNeverDeliversABrokenFrame) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake(50);  // 5 % of the GVSP packets lost
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.pixelFormat = PixelFormat::Gray8;
  o.width = 64;  // a few packets per frame: some frames arrive whole, some do not
  o.height = 64;
  o.frameRateHz = 100;  // the fake camera's 16-bit block ids start near 65400: they wrap within 2 s
  o.queueCapacity = 500;
  drivers::AravisCamera camera(o);
  const std::vector<Image> frames = grab(camera, 500, 2500ms);
  const drivers::AravisCameraCounters c = camera.counters();
  expectConsistent(c);
  EXPECT_GT(c.ok, 20u);
  EXPECT_GT(c.incomplete + c.droppedNoBuffer, 0u);
  // Lost frames are counted from block-id gaps; neither the wrap nor stale ids in broken
  // buffers may count as thousands of lost frames.
  // Checked against the image content: every frame between the first and the last delivered
  // one is counted once (repeats are not), plus the few sent before and after them.
  const long span = blockSpan(frames);
  EXPECT_GT(span, 150);
  EXPECT_GE(static_cast<long>(c.received), span - 2);
  EXPECT_LE(static_cast<long>(c.received), span + 40);
  EXPECT_GT(c.resendRequests, 0u);
  EXPECT_GT(c.missingPackets, 0u);
  for (const Image& f : frames) EXPECT_EQ(patternErrors(f), 0);
  RecordProperty("ok", static_cast<int>(c.ok));
  RecordProperty("incomplete", static_cast<int>(c.incomplete));
  RecordProperty("resend_requests", static_cast<int>(c.resendRequests));
  std::cout << "lossy fake camera: received " << c.received << ", ok " << c.ok << ", incomplete " << c.incomplete
            << ", dropped " << c.dropped << " (no buffer " << c.droppedNoBuffer << "), repeated " << c.repeated
            << ", resend requests " << c.resendRequests << ", resent packets "
            << c.resentPackets << ", missing packets " << c.missingPackets << "\n";
}

TEST(AravisCamera, ReconnectsWhenTheCameraComesBack) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake;
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.frameTimeout = 1000ms;
  o.reconnectBackoffMax = 500ms;
  drivers::AravisCamera camera(o);
  ASSERT_EQ(grab(camera, 5, 3000ms).size(), 5u);
  fake.stop();
  const auto lostBy = std::chrono::steady_clock::now() + 10s;
  while (camera.connected() && std::chrono::steady_clock::now() < lostBy) camera.pop(100ms);
  EXPECT_FALSE(camera.connected()) << "the camera vanished but the link was not declared lost";
  while (camera.pop(0ms)) {
  }
  fake.start();
  const Nanoseconds restarted = hostNow();
  std::vector<Image> after;
  const auto backBy = std::chrono::steady_clock::now() + 20s;
  while (after.size() < 5 && std::chrono::steady_clock::now() < backBy)
    if (auto m = camera.pop(100ms)) after.push_back(std::get<Image>(std::move(m->data)));
  ASSERT_EQ(after.size(), 5u) << "no frames after the camera came back";
  EXPECT_GT(after.front().stamp, restarted);
  for (const Image& f : after) EXPECT_EQ(patternErrors(f), 0);
  const drivers::AravisCameraCounters c = camera.counters();
  EXPECT_EQ(c.reconnects, 1u);
  expectConsistent(c);
}

TEST(AravisCamera, BadSettingsAndMissingCamerasAreOneClearError) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  {
    drivers::AravisCameraOptions o;
    o.device = "127.0.0.1";  // nothing listens there yet
    try {
      drivers::AravisCamera camera(o);
      ADD_FAILURE() << "opened a camera that is not there";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("aravis:127.0.0.1: cannot open camera"), std::string::npos) << e.what();
    }
  }
  test::FakeGvCamera fake;
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.pixelFormat = PixelFormat::Float32;
  try {
    drivers::AravisCamera camera(o);
    ADD_FAILURE() << "accepted a pixel format no camera has";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("32FC1 has no camera equivalent"), std::string::npos) << e.what();
  }
}

// Aravis itself opens by address, device id or "Vendor-Serial", not by the bare serial number
// on the camera's label: AravisCamera finds that one among the devices discovery lists (GigE
// Vision discovery does reach the fake camera on loopback).
TEST(AravisCamera, OpensBySerialNumberAndNamesTheDevicesFoundWhenNoneMatches) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake;  // serial GV01
  {
    drivers::AravisCameraOptions o;
    o.device = "GV01";
    o.pixelFormat = PixelFormat::Gray8;
    drivers::AravisCamera camera(o);
    EXPECT_NE(camera.description().find("Fake GV01 at GV01: 512x512 Mono8"), std::string::npos) << camera.description();
    std::optional<drivers::SensorMessage> frame = camera.pop(3000ms);
    ASSERT_TRUE(frame);
    EXPECT_EQ(patternErrors(std::get<Image>(frame->data)), 0);
  }
  drivers::AravisCameraOptions o;
  o.device = "NOSUCH42";
  try {
    drivers::AravisCamera camera(o);
    ADD_FAILURE() << "opened a camera with a serial number nobody has";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("aravis:NOSUCH42: cannot open camera"), std::string::npos) << what;
    EXPECT_NE(what.find("no camera has the address, serial number or device id 'NOSUCH42'"), std::string::npos) << what;
    EXPECT_NE(what.find("Aravis-Fake-GV01 (serial GV01, GigEVision at 127.0.0.1)"), std::string::npos) << what;
  }
}

namespace {

// RFC 1071 checksum.
std::uint16_t internetChecksum(const std::uint8_t* data, std::size_t n) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 1 < n; i += 2) sum += std::uint32_t(data[i]) << 8 | data[i + 1];
  if (n % 2) sum += std::uint32_t(data[n - 1]) << 8;
  while (sum >> 16) sum = (sum & 0xffff) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum);
}

// ICMP port-unreachable errors on loopback, as a LiDAR streaming to a port nobody has bound yet
// causes. Each quotes a UDP datagram 127.0.0.1 -> 127.0.0.1 whose IP id's high byte is 0x82: read
// as GVSP (Aravis' packet socket before its filter is attached), that is a trailer with the
// extended-id flag and packet id 0x7F000001 (the quoted destination address).
class IcmpErrorFlood {
 public:
  IcmpErrorFlood() : socket_(::socket(AF_INET, SOCK_RAW, IPPROTO_ICMP)) {
    if (socket_ >= 0) sender_ = std::thread([this] { run(); });
  }
  ~IcmpErrorFlood() {
    stop_ = true;
    if (sender_.joinable()) sender_.join();
    if (socket_ >= 0) ::close(socket_);
  }
  bool running() const { return socket_ >= 0; }
  std::uint64_t sent() const { return sent_; }

 private:
  void run() {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::uint8_t id = 0;
    for (std::uint64_t tries = 1; !stop_; ++tries) {
      std::uint8_t p[36] = {3, 3};  // type 3 code 3, checksum, unused; then the quoted datagram
      std::uint8_t* ip = p + 8;
      const std::uint8_t quoted[20] = {0x45, 0, 0, 36, 0x82, id++, 0x40, 0, 64, 17, 0, 0, 127, 0, 0, 1, 127, 0, 0, 1};
      std::memcpy(ip, quoted, sizeof(quoted));
      const std::uint16_t ipSum = internetChecksum(ip, 20);
      ip[10] = std::uint8_t(ipSum >> 8);
      ip[11] = std::uint8_t(ipSum);
      const std::uint8_t udp[8] = {0x9c, 0x40, 0x4e, 0x20, 0, 16, 0, 0};  // 40000 -> 20000
      std::memcpy(ip + 20, udp, sizeof(udp));
      const std::uint16_t sum = internetChecksum(p, sizeof(p));
      p[2] = std::uint8_t(sum >> 8);
      p[3] = std::uint8_t(sum);
      if (::sendto(socket_, p, sizeof(p), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)) > 0) ++sent_;
      if (tries % 8 == 0) std::this_thread::sleep_for(1ms);  // about 8000 a second: a flood, not a load
    }
  }

  int socket_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0};
  std::thread sender_;
};

}  // namespace

// Stray packets on the link while a stream starts are not frames. (With Aravis' packet-socket
// receiver, AravisCameraOptions::packetSocket, this aborted the process within a few openings.)
TEST(AravisCamera, IcmpErrorsOnTheLinkWhileTheStreamStartsAreNotFrames) {
  THERMOMAP_REQUIRE_FAKE_GV_CAMERA();
  test::FakeGvCamera fake;
  IcmpErrorFlood flood;
  if (!flood.running()) GTEST_SKIP() << "no raw ICMP socket (needs CAP_NET_RAW)";
  drivers::AravisCameraOptions o;
  o.device = "127.0.0.1";
  o.pixelFormat = PixelFormat::Gray8;
  o.frameRateHz = 50;
  for (int i = 0; i < 8; ++i) {
    drivers::AravisCamera camera(o);
    const std::vector<Image> frames = grab(camera, 2, 3000ms);
    ASSERT_EQ(frames.size(), 2u) << "opening " << i;
    for (const Image& f : frames) EXPECT_EQ(patternErrors(f), 0);
  }
  EXPECT_GT(flood.sent(), 1000u);
}
