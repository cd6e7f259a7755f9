// Ouster packets: the real captures in shared/data/ouster (OS-1-32-G legacy profile, OS-0-128
// low-data-rate profile, the packet bag, IMU-only and empty captures) and synthetic packets of
// the RNG19_RFL8_SIG16_NIR16 profile built from a known scene.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>

#include "core/error.hpp"
#include "drivers/ouster/decoder.hpp"
#include "drivers/ouster/metadata.hpp"
#include "drivers/ouster/recorded.hpp"
#include "drivers/pcap_reader.hpp"
#include "support/shared_data.hpp"

using namespace thermomap;
using namespace thermomap::drivers;
namespace fs = std::filesystem;

namespace {

struct Recorded {
  std::vector<PointCloud> scans;
  std::vector<ImuSample> imu;
  ouster::RecordedStats stats;
};

Recorded readPcap(const std::string& pcap, const std::string& json) {
  Recorded r;
  r.stats = ouster::readPcap(pcap, ouster::loadMetadata(json), {}, [&](const SensorMessage& m) {
    if (const auto* c = std::get_if<PointCloud>(&m.data)) r.scans.push_back(*c);
    if (const auto* s = std::get_if<ImuSample>(&m.data)) r.imu.push_back(*s);
    return true;
  });
  return r;
}

// The ground: the plane with the most points within 5 cm among the points below the sensor and
// within 15 m (RANSAC with a fixed seed), refitted by least squares to its inliers.
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0, rms = 0;
  std::size_t inliers = 0;
};

PlaneFit groundPlane(const PointCloud& c) {
  std::vector<Eigen::Vector3d> low;
  for (const auto& p : c.points)
    if (std::hypot(p.x(), p.y()) < 15.0f && p.z() < -0.3f) low.push_back(p.cast<double>());
  PlaneFit best;
  if (low.size() < 3) return best;
  std::uint64_t state = 42;
  auto pick = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return low[(state >> 33) % low.size()];
  };
  for (int it = 0; it < 500; ++it) {
    const Eigen::Vector3d a = pick(), b = pick(), d = pick();
    Eigen::Vector3d n = (b - a).cross(d - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    std::size_t inliers = 0;
    for (const auto& q : low) inliers += std::abs(n.dot(q - a)) < 0.05;
    if (inliers > best.inliers) best = {n, -n.dot(a), 0, inliers};
  }
  std::vector<Eigen::Vector3d> in;
  for (const auto& q : low)
    if (std::abs(best.normal.dot(q) + best.offset) < 0.05) in.push_back(q);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : in) mean += q / static_cast<double>(in.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& q : in) cov += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  best.normal = es.eigenvectors().col(0);
  best.offset = -best.normal.dot(mean);
  double ss = 0;
  for (const auto& q : in) ss += std::pow(best.normal.dot(q) + best.offset, 2);
  best.rms = std::sqrt(ss / static_cast<double>(in.size()));
  best.inliers = in.size();
  return best;
}

void expectGroundPlane(const PointCloud& c, std::size_t minInliers) {
  const PlaneFit f = groundPlane(c);
  std::printf("ground plane: %zu inliers, RMS %.4f m, normal (%.4f %.4f %.4f), height %.3f m\n", f.inliers, f.rms,
              f.normal.x(), f.normal.y(), f.normal.z(), std::abs(f.offset / f.normal.z()));
  EXPECT_GT(f.inliers, minInliers);
  EXPECT_LT(f.rms, 0.025) << "ground plane RMS (m)";
  EXPECT_GT(std::abs(f.normal.z()), 0.99) << "ground normal " << f.normal.transpose();
  const double height = std::abs(f.offset / f.normal.z());
  EXPECT_GT(height, 0.5) << "sensor height above the ground (m)";
  EXPECT_LT(height, 3.0) << "sensor height above the ground (m)";
}

}  // namespace

TEST(OusterMetadata, ReadsBothLayouts) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const ouster::Metadata os1 = ouster::loadMetadata((dir / "OS-1-32-G_v2.1.1_1024x10.json").string());
  EXPECT_EQ(os1.columnsPerFrame, 1024);
  EXPECT_EQ(os1.pixelsPerColumn, 32);
  EXPECT_EQ(os1.lidarProfile, ouster::LidarProfile::Legacy);
  EXPECT_EQ(os1.lidarPacketSize(), 6464u);
  EXPECT_DOUBLE_EQ(os1.beamAltitudeDeg[0], 12.75);
  EXPECT_DOUBLE_EQ(os1.lidarOriginToBeamOriginMm, 15.806);
  EXPECT_EQ(os1.lidarToSensor(0, 0), -1);
  const ouster::Metadata os0 = ouster::loadMetadata((dir / "OS-0-128-U1_v2.3.0_1024x10.json").string());
  EXPECT_EQ(os0.lidarProfile, ouster::LidarProfile::Rng15Rfl8Nir8);
  EXPECT_EQ(os0.lidarPacketSize(), 8448u);
  EXPECT_EQ(os0.imuPacketSize(), 48u);
  const ouster::Metadata zm = ouster::loadMetadata((dir / "imu_zm_no_lidar_0.json").string());
  EXPECT_EQ(zm.imuProfile, ouster::ImuProfile::Accel32Gyro32Nmea);
  EXPECT_EQ(zm.columnsPerFrame, 2048);
  EXPECT_EQ(zm.imuPacketSize(), 452u);
  EXPECT_DOUBLE_EQ(zm.lidarOriginToBeamOriginMm, 27.116);
  // Bad metadata: one clear error naming the source and the field.
  try {
    ouster::parseMetadata(R"({"data_format": {"columns_per_frame": 1024, "columns_per_packet": 16,
        "pixels_per_column": 32}, "beam_altitude_angles": [1, 2]})", "meta.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("meta.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("beam_altitude_angles"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ouster::parseMetadata("not json", "x"), InputError);
}

TEST(OusterPcap, Os1LegacyScanHasTheRightShapeAndGeometry) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const Recorded r = readPcap((dir / "OS-1-32-G_v2.1.1_1024x10.pcap").string(),
                              (dir / "OS-1-32-G_v2.1.1_1024x10.json").string());
  EXPECT_EQ(r.stats.lidarPackets, 64u);
  ASSERT_EQ(r.scans.size(), 1u);
  EXPECT_EQ(r.stats.incompleteScans, 0u);  // 64 packets x 16 columns = one whole 1024-column frame
  EXPECT_TRUE(r.stats.skipped.empty()) << r.stats.skipped.begin()->first;
  const PointCloud& c = r.scans[0];
  // Points: at most 1024 x 32, every ring present; ranges above the 0.25 m minimum, 99.5% within
  // the OS-1's rated 120 m (a few far returns go beyond), none beyond 250 m.
  EXPECT_LE(c.size(), 1024u * 32u);
  EXPECT_GT(c.size(), 1024u * 32u / 2);
  std::vector<int> perRing(32, 0);
  std::size_t far = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_LT(c.ring[i], 32);
    ++perRing[c.ring[i]];
    const float range = c.points[i].norm();
    ASSERT_GT(range, 0.25f);
    ASSERT_LT(range, 250.0f);
    far += range > 120.0f;
  }
  EXPECT_LT(static_cast<double>(far), 0.005 * static_cast<double>(c.size()));
  for (int b = 0; b < 32; ++b) EXPECT_GT(perRing[b], 100) << "ring " << b;
  // One frame takes 0.1 s at 10 Hz: the last column comes (1023/1024) * 100 ms after the first.
  const std::uint32_t last = *std::max_element(c.timeOffset.begin(), c.timeOffset.end());
  EXPECT_NEAR(static_cast<double>(last), 0.1e9 * 1023 / 1024, 1e6);
  expectGroundPlane(c, 2000);
}

TEST(OusterPcap, Os0LowDataRateScanAndLegacyImu) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const Recorded r = readPcap((dir / "OS-0-128-U1_v2.3.0_1024x10.pcap").string(),
                              (dir / "OS-0-128-U1_v2.3.0_1024x10.json").string());
  ASSERT_EQ(r.scans.size(), 1u);
  EXPECT_EQ(r.stats.incompleteScans, 0u);
  const PointCloud& c = r.scans[0];
  std::set<std::uint16_t> rings(c.ring.begin(), c.ring.end());
  EXPECT_GT(rings.size(), 100u);
  // The OS-0 is rated for 50 m: 99.5% of the returns lie within it, none beyond the format's 262 m.
  std::size_t far = 0;
  for (const auto& p : c.points) {
    ASSERT_LT(p.norm(), 262.0f);
    far += p.norm() > 50.0f;
  }
  EXPECT_LT(static_cast<double>(far), 0.005 * static_cast<double>(c.size()));
  expectGroundPlane(c, 5000);
  // IMU: the legacy profile at 100 Hz, at rest: |accel| near g.
  ASSERT_EQ(r.imu.size(), 10u);
  const double span = toSeconds(r.imu.back().stamp - r.imu.front().stamp);
  EXPECT_NEAR(9 / span, 100.0, 2.0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const ImuSample& s : r.imu) mean += s.accel / static_cast<double>(r.imu.size());
  EXPECT_NEAR(mean.norm(), 9.81, 0.3);
  for (const ImuSample& s : r.imu) EXPECT_LT(s.gyro.norm(), 0.05) << "rad/s at rest";
}

TEST(OusterPcap, ImuOnlyCaptureOfTheNewImuProfile) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const Recorded r = readPcap((dir / "imu_zm_no_lidar.pcap").string(), (dir / "imu_zm_no_lidar_0.json").string());
  EXPECT_TRUE(r.scans.empty());
  EXPECT_EQ(r.stats.imuPackets, 8u);
  ASSERT_EQ(r.imu.size(), 64u);  // 8 packets x 8 measurements
  // The zone-monitoring packet (680 bytes) is neither lidar nor IMU: skipped and counted.
  EXPECT_EQ(r.stats.skipped.size(), 1u);
  // imu_packets_per_frame 8 at 10 fps with 8 measurements each: 640 Hz.
  for (std::size_t i = 1; i < r.imu.size(); ++i) ASSERT_GT(r.imu[i].stamp, r.imu[i - 1].stamp);
  const double rate = static_cast<double>(r.imu.size() - 1) / toSeconds(r.imu.back().stamp - r.imu.front().stamp);
  EXPECT_NEAR(rate, 640.0, 10.0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const ImuSample& s : r.imu) {
    EXPECT_NEAR(s.accel.norm(), 9.81, 0.5);  // single samples: noise
    EXPECT_LT(s.gyro.norm(), 0.05);
    mean += s.accel / static_cast<double>(r.imu.size());
  }
  EXPECT_NEAR(mean.norm(), 9.81, 0.15);
}

TEST(OusterPcap, EmptyCaptureAndBadFiles) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const Recorded r = readPcap((dir / "empty_pcap.pcap").string(), (dir / "OS-1-32-G_v2.1.1_1024x10.json").string());
  EXPECT_TRUE(r.scans.empty());
  EXPECT_TRUE(r.imu.empty());
  EXPECT_THROW(PcapReader("/nonexistent.pcap"), InputError);
  // A capture cut mid-record: the packets before the cut, then one clear error.
  const fs::path cut = fs::temp_directory_path() / ("thermomap_cut_" + std::to_string(::getpid()) + ".pcap");
  {
    std::ifstream in(dir / "OS-1-32-G_v2.1.1_1024x10.pcap", std::ios::binary);
    std::vector<char> bytes(200000);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  std::size_t n = 0;
  try {
    PcapReader p(cut.string());
    UdpDatagram d;
    while (p.next(d)) ++n;
    ADD_FAILURE() << "no error for a cut capture";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(cut.string()), std::string::npos);
  }
  EXPECT_EQ(n, 30u);  // 30 whole records of 6506 bytes fit into 200000 bytes
  fs::remove(cut);
}

TEST(OusterBag, PacketBagDecodesWithItsOwnMetadata) {
  const fs::path bag = test::sharedData("ouster") / "512x10_raw.bag";
  THERMOMAP_REQUIRE_SHARED_DATA(bag);
  const ouster::Metadata m = ouster::metadataFromBag(bag.string());
  EXPECT_EQ(m.columnsPerFrame, 512);
  EXPECT_EQ(m.pixelsPerColumn, 128);
  std::vector<PointCloud> scans;
  std::vector<ImuSample> imu;
  const ouster::RecordedStats s = ouster::readPacketBag(bag.string(), std::nullopt, {}, [&](const SensorMessage& msg) {
    if (const auto* c = std::get_if<PointCloud>(&msg.data)) scans.push_back(*c);
    if (const auto* i = std::get_if<ImuSample>(&msg.data)) imu.push_back(*i);
    return true;
  });
  EXPECT_EQ(s.lidarPackets, 32u);  // 32 x 16 = 512 columns: one frame
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(s.incompleteScans, 0u);
  EXPECT_EQ(imu.size(), 10u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const ImuSample& i : imu) mean += i.accel / static_cast<double>(imu.size());
  // This OS-0's accelerometer reads 1.04 g at rest (an uncalibrated MEMS scale error).
  EXPECT_NEAR(mean.norm(), 9.81, 0.5);
  for (const ImuSample& i : imu) EXPECT_LT(i.gyro.norm(), 0.05) << "rad/s at rest";
  for (const auto& p : scans[0].points) ASSERT_LT(p.norm(), 262.0f);
  EXPECT_GT(scans[0].size(), 512u * 128u / 4);
}

namespace {

// A small sensor of the RNG19_RFL8_SIG16_NIR16 profile: 64 columns, 16 per packet, 8 beams, a
// beam origin 20 mm off the axis, lidar_to_sensor with a rotation and a translation.
const char* kSyntheticMetadata = R"({
  "lidar_data_format": {"columns_per_frame": 64, "columns_per_packet": 16, "pixels_per_column": 8,
                        "udp_profile_lidar": "RNG19_RFL8_SIG16_NIR16", "udp_profile_imu": "LEGACY", "fps": 10},
  "beam_intrinsics": {"beam_altitude_angles": [20, 14, 8, 2, -4, -10, -16, -22],
                      "beam_azimuth_angles": [3, 1, -1, -3, 3, 1, -1, -3],
                      "lidar_origin_to_beam_origin_mm": 20.0},
  "lidar_intrinsics": {"lidar_to_sensor_transform": [-1, 0, 0, 5, 0, -1, 0, -7, 0, 0, 1, 36.18, 0, 0, 0, 1]},
  "config_params": {"lidar_mode": "64x10"}
})";

std::uint32_t syntheticRange(int column, int beam) { return 1000u + 37u * static_cast<std::uint32_t>(column) + 111u * static_cast<std::uint32_t>(beam); }

std::vector<std::uint8_t> rng19Packet(int frame, int firstColumn, std::uint64_t t0, bool validColumns = true) {
  const std::size_t column = 12 + 12 * 8;
  std::vector<std::uint8_t> p(32 + 16 * column + 32, 0);
  const std::uint16_t type = 1, f = static_cast<std::uint16_t>(frame);
  std::memcpy(p.data(), &type, 2);
  std::memcpy(p.data() + 2, &f, 2);
  for (int c = 0; c < 16; ++c) {
    std::uint8_t* b = p.data() + 32 + static_cast<std::size_t>(c) * column;
    const int mid = firstColumn + c;
    const std::uint64_t ts = t0 + static_cast<std::uint64_t>(mid) * 1'562'500;  // 0.1 s / 64
    const std::uint16_t m = static_cast<std::uint16_t>(mid), status = validColumns ? 1 : 0;
    std::memcpy(b, &ts, 8);
    std::memcpy(b + 8, &m, 2);
    std::memcpy(b + 10, &status, 2);
    for (int beam = 0; beam < 8; ++beam) {
      std::uint8_t* px = b + 12 + 12 * beam;
      // Bits above the 19 range bits are not range: set them to check the mask.
      const std::uint32_t range = syntheticRange(mid, beam) | 0xFFF80000u * (beam == 3);
      const std::uint16_t signal = static_cast<std::uint16_t>(100 + beam);
      std::memcpy(px, &range, 4);
      px[4] = 55;  // reflectivity
      std::memcpy(px + 6, &signal, 2);
    }
  }
  return p;
}

// The Ouster manual's formula, written out independently of the decoder's tables.
Eigen::Vector3d expectedPoint(const ouster::Metadata& m, int column, int beam) {
  const double pi = 3.14159265358979323846;
  const double r = syntheticRange(column, beam), n = m.lidarOriginToBeamOriginMm;
  const double enc = 2 * pi * (1 - column / 64.0), az = -m.beamAzimuthDeg[static_cast<std::size_t>(beam)] * pi / 180;
  const double alt = m.beamAltitudeDeg[static_cast<std::size_t>(beam)] * pi / 180;
  const Eigen::Vector4d lidar((r - n) * std::cos(enc + az) * std::cos(alt) + n * std::cos(enc),
                              (r - n) * std::sin(enc + az) * std::cos(alt) + n * std::sin(enc), (r - n) * std::sin(alt), 1);
  return (m.lidarToSensor * lidar).head<3>() * 1e-3;
}

}  // namespace

TEST(OusterDecoder, Rng19ProfilePointsTimesAndFrames) {
  const ouster::Metadata m = ouster::parseMetadata(kSyntheticMetadata, "synthetic");
  ASSERT_EQ(m.lidarProfile, ouster::LidarProfile::Rng19Rfl8Sig16Nir16);
  ouster::LidarDecoder decoder(m);
  std::vector<PointCloud> scans;
  auto sink = [&](PointCloud&& c) { scans.push_back(std::move(c)); };
  const std::uint64_t t0 = 5'000'000'000ULL;
  for (int k = 0; k < 4; ++k) {
    const auto p = rng19Packet(7, 16 * k, t0);
    decoder.addPacket(p.data(), p.size(), sink);
  }
  EXPECT_TRUE(scans.empty());  // the frame completes only when the next one starts
  const auto next = rng19Packet(8, 0, t0 + 100'000'000);
  decoder.addPacket(next.data(), next.size(), sink);
  ASSERT_EQ(scans.size(), 1u);
  const PointCloud& c = scans[0];
  ASSERT_EQ(c.size(), 64u * 8u);
  EXPECT_EQ(c.stamp, static_cast<Nanoseconds>(t0));
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int column = static_cast<int>(i / 8), beam = static_cast<int>(i % 8);
    ASSERT_EQ(c.ring[i], beam);
    ASSERT_EQ(c.timeOffset[i], static_cast<std::uint32_t>(column) * 1'562'500u);
    ASSERT_EQ(c.intensity[i], static_cast<float>(100 + beam));
    ASSERT_LT((c.points[i].cast<double>() - expectedPoint(m, column, beam)).norm(), 1e-5) << column << "/" << beam;
  }
  // The second frame got one packet of four: incomplete, still delivered, and counted.
  decoder.flush(sink);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[1].size(), 16u * 8u);
  EXPECT_EQ(decoder.scans(), 2u);
  EXPECT_EQ(decoder.incompleteScans(), 1u);
  EXPECT_TRUE(decoder.skipped().empty());
}

TEST(OusterDecoder, BadPacketsAreSkippedAndCounted) {
  const ouster::Metadata m = ouster::parseMetadata(kSyntheticMetadata, "synthetic");
  ouster::LidarDecoder decoder(m);
  std::vector<PointCloud> scans;
  auto sink = [&](PointCloud&& c) { scans.push_back(std::move(c)); };
  auto good = rng19Packet(1, 0, 1000);
  decoder.addPacket(good.data(), good.size() - 1, sink);  // wrong size
  auto imuType = good;
  imuType[0] = 2;  // an IMU packet on the lidar stream
  decoder.addPacket(imuType.data(), imuType.size(), sink);
  auto invalid = rng19Packet(1, 16, 1000, false);
  decoder.addPacket(invalid.data(), invalid.size(), sink);
  auto beyond = rng19Packet(1, 60, 1000);  // measurement ids 60..75: 64..75 out of range
  decoder.addPacket(beyond.data(), beyond.size(), sink);
  decoder.addPacket(good.data(), good.size(), sink);
  decoder.addPacket(good.data(), good.size(), sink);  // the same columns again
  decoder.flush(sink);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].size(), (4u + 16u) * 8u);  // columns 60..63 and 0..15
  std::map<std::string, std::uint64_t> want = {
      {"Ouster lidar packet of 1791 bytes, expected 1792 for RNG19_RFL8_SIG16_NIR16", 1},
      {"Ouster packet of a type other than lidar on the lidar stream", 1},
      {"Ouster column marked invalid", 16},
      {"Ouster column with a measurement id beyond columns_per_frame", 12},
      {"Ouster column repeated within a frame", 16}};
  EXPECT_EQ(decoder.skipped(), want);
  // IMU: the wrong size is one clear error.
  EXPECT_THROW(ouster::decodeImuPacket(m, good.data(), 47), InputError);
  // An unsupported lidar profile is refused by the lidar decoder, by name.
  std::string meta = kSyntheticMetadata;
  meta.replace(meta.find("RNG19_RFL8_SIG16_NIR16"), 22, "RNG19_RFL8_SIG16_NIR16_DUAL");
  EXPECT_THROW(ouster::LidarDecoder{ouster::parseMetadata(meta, "dual")}, InputError);
}

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "drivers/ouster/udp_source.hpp"

TEST(OusterUdp, ReplayedCaptureDecodesLikeThePcapReader) {
  const fs::path dir = test::sharedData("ouster");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const std::string pcap = (dir / "OS-0-128-U1_v2.3.0_1024x10.pcap").string();
  const ouster::Metadata meta = ouster::loadMetadata((dir / "OS-0-128-U1_v2.3.0_1024x10.json").string());
  const Recorded reference = readPcap(pcap, (dir / "OS-0-128-U1_v2.3.0_1024x10.json").string());

  ouster::UdpOptions o;
  o.bindAddress = "127.0.0.1";
  o.lidarPort = o.imuPort = 0;  // any free ports
  ouster::UdpSource source(meta, o);
  const int sender = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(sender, 0);
  std::vector<PointCloud> scans;
  std::vector<ImuSample> imu;
  auto sink = [&](const SensorMessage& m) {
    if (const auto* c = std::get_if<PointCloud>(&m.data)) scans.push_back(*c);
    if (const auto* s = std::get_if<ImuSample>(&m.data)) imu.push_back(*s);
    return true;
  };
  PcapReader reader(pcap);
  UdpDatagram d;
  std::size_t sent = 0, received = 0;
  while (reader.next(d)) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(d.destinationPort == 7503 ? source.imuPort() : source.lidarPort()));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::sendto(sender, d.payload.data(), d.payload.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(d.payload.size()));
    ++sent;
    received += source.poll(std::chrono::milliseconds(0), sink);
  }
  for (int tries = 0; received < sent && tries < 100; ++tries) received += source.poll(std::chrono::milliseconds(20), sink);
  ::close(sender);
  source.flush(sink);
  EXPECT_EQ(received, sent);
  ASSERT_EQ(scans.size(), reference.scans.size());
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].stamp, reference.scans[0].stamp);
  ASSERT_EQ(scans[0].size(), reference.scans[0].size());
  for (std::size_t i = 0; i < scans[0].size(); ++i) ASSERT_EQ(scans[0].points[i], reference.scans[0].points[i]);
  EXPECT_EQ(scans[0].timeOffset, reference.scans[0].timeOffset);
  ASSERT_EQ(imu.size(), reference.imu.size());
  for (std::size_t i = 0; i < imu.size(); ++i) EXPECT_EQ(imu[i].accel, reference.imu[i].accel);
  // A bad address, and a port that is taken: one clear error naming them.
  try {
    ouster::UdpOptions bad;
    bad.bindAddress = "not-an-address";
    ouster::UdpSource broken(meta, bad);
    FAIL() << "no error for a bad address";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not-an-address"), std::string::npos);
  }
  const int taken = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(taken, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  socklen_t n = sizeof a;
  ::getsockname(taken, reinterpret_cast<sockaddr*>(&a), &n);
  ouster::UdpOptions clash = o;
  clash.lidarPort = ntohs(a.sin_port);
  try {
    ouster::UdpSource second(meta, clash);
    ADD_FAILURE() << "no error for a taken port";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(clash.lidarPort)), std::string::npos) << e.what();
  }
  ::close(taken);
}

namespace {

// A pcap file written byte by byte: Ethernet frames with IPv4 (plain, fragmented, VLAN-tagged),
// IPv6 and TCP, so the reader's link and IP handling is checked against a known layout.
struct PcapWriter {
  std::vector<std::uint8_t> bytes;
  PcapWriter() {
    put<std::uint32_t>(0xa1b2c3d4);
    put<std::uint16_t>(2);
    put<std::uint16_t>(4);
    put<std::uint32_t>(0);
    put<std::uint32_t>(0);
    put<std::uint32_t>(65535);
    put<std::uint32_t>(1);  // Ethernet
  }
  template <class T>
  void put(T v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    append(bytes, std::vector<std::uint8_t>(p, p + sizeof v));
  }
  // resize + memcpy: GCC 12 at -O3 warns falsely (-Warray-bounds) on vector::insert here.
  static void append(std::vector<std::uint8_t>& to, const std::vector<std::uint8_t>& from) {
    const std::size_t n = to.size();
    to.resize(n + from.size());
    if (!from.empty()) std::memcpy(to.data() + n, from.data(), from.size());
  }
  static void be16(std::vector<std::uint8_t>& b, std::size_t at, std::uint16_t v) {
    b[at] = static_cast<std::uint8_t>(v >> 8);
    b[at + 1] = static_cast<std::uint8_t>(v);
  }
  void frame(const std::vector<std::uint8_t>& f, std::uint32_t usec) {
    put<std::uint32_t>(1000);
    put<std::uint32_t>(usec);
    put<std::uint32_t>(static_cast<std::uint32_t>(f.size()));
    put<std::uint32_t>(static_cast<std::uint32_t>(f.size()));
    append(bytes, f);
  }
  static std::vector<std::uint8_t> ethernet(std::uint16_t type, bool vlan) {
    std::vector<std::uint8_t> e(12, 0x11);
    if (vlan) append(e, {0x81, 0x00, 0x00, 0x05});
    e.push_back(static_cast<std::uint8_t>(type >> 8));
    e.push_back(static_cast<std::uint8_t>(type));
    return e;
  }
  // IPv4 carrying `l4` (protocol `proto`), as fragment (offset in 8-byte units, more flag).
  void ipv4(const std::vector<std::uint8_t>& l4, std::uint8_t proto, std::uint16_t fragOffset, bool more, bool vlan,
            std::uint32_t usec) {
    std::vector<std::uint8_t> f = ethernet(0x0800, vlan);
    std::vector<std::uint8_t> ip(20, 0);
    ip[0] = 0x45;
    be16(ip, 2, static_cast<std::uint16_t>(20 + l4.size()));
    be16(ip, 4, 0x1234);
    be16(ip, 6, static_cast<std::uint16_t>((more ? 0x2000 : 0) | fragOffset));
    ip[8] = 64;
    ip[9] = proto;
    append(f, ip);
    append(f, l4);
    frame(f, usec);
  }
  void ipv6(const std::vector<std::uint8_t>& l4, std::uint32_t usec) {
    std::vector<std::uint8_t> f = ethernet(0x86DD, false);
    std::vector<std::uint8_t> ip(40, 0);
    ip[0] = 0x60;
    be16(ip, 4, static_cast<std::uint16_t>(l4.size()));
    ip[6] = 17;
    append(f, ip);
    append(f, l4);
    frame(f, usec);
  }
  static std::vector<std::uint8_t> udp(std::uint16_t port, const std::vector<std::uint8_t>& payload) {
    std::vector<std::uint8_t> u(8, 0);
    be16(u, 0, 40000);
    be16(u, 2, port);
    be16(u, 4, static_cast<std::uint16_t>(8 + payload.size()));
    append(u, payload);
    return u;
  }
};

}  // namespace

TEST(PcapReader, LinkLayersFragmentsAndNonUdp) {
  std::vector<std::uint8_t> payload(48);
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(i * 7);
  const std::vector<std::uint8_t> datagram = PcapWriter::udp(7503, payload);  // 56 bytes
  PcapWriter w;
  w.ipv4(datagram, 17, 0, false, false, 1);                                   // plain
  w.ipv4(datagram, 17, 0, false, true, 2);                                    // VLAN-tagged
  w.ipv4({datagram.begin() + 24, datagram.end()}, 17, 3, false, false, 3);    // second fragment first
  w.ipv4({datagram.begin(), datagram.begin() + 24}, 17, 0, true, false, 4);   // then the first
  w.ipv6(datagram, 5);
  w.ipv4(std::vector<std::uint8_t>(40, 0), 6, 0, false, false, 6);            // TCP: skipped
  const fs::path path = fs::temp_directory_path() / ("thermomap_layers_" + std::to_string(::getpid()) + ".pcap");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(w.bytes.data()),
                                              static_cast<std::streamsize>(w.bytes.size()));
  PcapReader reader(path.string());
  UdpDatagram d;
  std::vector<Nanoseconds> times;
  while (reader.next(d)) {
    EXPECT_EQ(d.destinationPort, 7503);
    EXPECT_EQ(d.sourcePort, 40000);
    EXPECT_EQ(d.payload, payload);
    times.push_back(d.captureTime);
  }
  // Microsecond captures read at nanosecond precision: 1000 s + k us.
  EXPECT_EQ(times, (std::vector<Nanoseconds>{1000'000'001'000, 1000'000'002'000, 1000'000'004'000, 1000'000'005'000}));
  EXPECT_EQ(reader.skipped(), (std::map<std::string, std::uint64_t>{{"IP packet that is not UDP", 1}}));
  fs::remove(path);
}
