#pragma once
// Internal: routes Ouster packets by size to the lidar decoder or the IMU decoder and forwards
// what they give as SensorMessages. Shared by the pcap and bag readers and the UDP source.
#include <functional>
#include <optional>

#include "drivers/ouster/decoder.hpp"
#include "drivers/ouster/recorded.hpp"

namespace thermomap::drivers::ouster {

class Router {
 public:
  using Sink = std::function<bool(const SensorMessage&)>;

  Router(const Metadata& m, const RecordedOptions& o)
      : meta_(m), options_(o),
        lidar_(m.lidarProfile == LidarProfile::Unsupported ? std::nullopt : std::make_optional<LidarDecoder>(m)) {}

  // False once the sink asked to stop.
  bool packet(const std::uint8_t* data, std::size_t size, const Sink& sink) {
    if (lidar_ && size == meta_.lidarPacketSize()) {
      ++stats_.lidarPackets;
      lidar_->addPacket(data, size, [&](PointCloud&& c) { deliver(options_.lidarTopic, std::move(c), sink); });
    } else if (size == meta_.imuPacketSize()) {
      ++stats_.imuPackets;
      for (ImuSample& s : decodeImuPacket(meta_, data, size)) {
        ++stats_.imuSamples;
        deliver(options_.imuTopic, s, sink);
      }
    } else if (!lidar_ && size > meta_.imuPacketSize()) {
      ++stats_.skipped["lidar packet of the unsupported profile " + meta_.lidarProfileName];
    } else {
      ++stats_.skipped["packet of " + std::to_string(size) + " bytes, neither an Ouster lidar (" +
                       std::to_string(meta_.lidarPacketSize()) + ") nor IMU (" + std::to_string(meta_.imuPacketSize()) +
                       ") packet"];
    }
    return !stopped_;
  }

  void flush(const Sink& sink) {
    if (lidar_ && !stopped_) lidar_->flush([&](PointCloud&& c) { deliver(options_.lidarTopic, std::move(c), sink); });
  }

  RecordedStats stats() const {
    RecordedStats s = stats_;
    if (!lidar_) return s;
    s.scans = lidar_->scans();
    s.incompleteScans = lidar_->incompleteScans();
    for (const auto& [reason, n] : lidar_->skipped()) s.skipped[reason] += n;
    return s;
  }

 private:
  template <class T>
  void deliver(const std::string& topic, T&& data, const Sink& sink) {
    if (stopped_) return;
    SensorMessage m;
    m.topic = topic;
    m.data = std::forward<T>(data);
    if (!sink(m)) stopped_ = true;
  }

  Metadata meta_;
  RecordedOptions options_;
  std::optional<LidarDecoder> lidar_;  // none for an unsupported lidar profile: IMU only
  RecordedStats stats_;
  bool stopped_ = false;
};

}  // namespace thermomap::drivers::ouster
