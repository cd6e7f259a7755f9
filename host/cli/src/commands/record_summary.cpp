#include "record_summary.hpp"

#include <cstdio>

namespace thermomap::host {
namespace {

using ull = unsigned long long;

double rate(std::uint64_t n, double seconds) { return seconds > 0 ? static_cast<double>(n) / seconds : 0.0; }

}  // namespace

nlohmann::json ousterCountersJson(const drivers::LiveOusterCounters& c) {
  return {{"scans", c.stream.scans},
          {"incomplete_scans", c.stream.incompleteScans},
          {"lidar_packets", c.stream.lidarPackets},
          {"imu_packets", c.stream.imuPackets},
          {"imu_samples", c.stream.imuSamples},
          {"bad_packets", c.badPackets},
          {"skipped", c.stream.skipped},
          {"dropped_datagrams", c.droppedDatagrams},
          {"dropped_queue_full", c.droppedQueueFull},
          {"clock_offset_ns", c.clockOffset},
          {"clock_steps", c.clockSteps}};
}

nlohmann::json cameraCountersJson(const drivers::AravisCameraCounters& k) {
  return {{"received", k.received},
          {"ok", k.ok},
          {"incomplete", k.incomplete},
          {"dropped", k.dropped},
          {"dropped_no_buffer", k.droppedNoBuffer},
          {"dropped_queue_full", k.droppedQueueFull},
          {"repeated", k.repeated},
          {"resend_requests", k.resendRequests},
          {"resent_packets", k.resentPackets},
          {"missing_packets", k.missingPackets},
          {"reconnects", k.reconnects}};
}

nlohmann::json toJson(const RecordSummary& s) {
  nlohmann::json j;
  j["bag"] = s.bag;
  j["seconds"] = s.seconds;
  j["interrupted"] = s.interrupted;
  if (s.lidar) {
    const RecordedLidar& l = *s.lidar;
    j["lidar"] = ousterCountersJson(l.counters);
    j["lidar"].update({{"topic", l.topic}, {"source", l.source}, {"scans_written", l.scansWritten}});
    j["imu"] = {{"topic", l.imuTopic}, {"samples_written", l.imuWritten}, {"samples", l.counters.stream.imuSamples}};
  }
  j["cameras"] = nlohmann::json::array();
  for (const LiveCameraReport& cam : s.cameras) {
    nlohmann::json c = cameraCountersJson(cam.counters);
    c.update({{"topic", cam.topic}, {"device", cam.device}, {"frames_written", cam.frames}});
    j["cameras"].push_back(c);
  }
  return j;
}

void printSummary(const RecordSummary& s) {
  std::uint64_t total = 0;
  if (s.lidar) {
    const RecordedLidar& l = *s.lidar;
    const drivers::LiveOusterCounters& c = l.counters;
    total += l.scansWritten + l.imuWritten;
    std::fprintf(stderr,
                 "record: %s: %llu scans written (%.1f/s); %s: %llu lidar packets, %llu scans (%llu incomplete), "
                 "%llu bad packets, %llu datagrams dropped by the kernel, %llu messages dropped (queue full), "
                 "clock offset %.6f s\n",
                 l.topic.c_str(), static_cast<ull>(l.scansWritten), rate(l.scansWritten, s.seconds), l.source.c_str(),
                 static_cast<ull>(c.stream.lidarPackets), static_cast<ull>(c.stream.scans),
                 static_cast<ull>(c.stream.incompleteScans), static_cast<ull>(c.badPackets),
                 static_cast<ull>(c.droppedDatagrams), static_cast<ull>(c.droppedQueueFull),
                 1e-9 * static_cast<double>(c.clockOffset));
    std::fprintf(stderr, "record: %s: %llu IMU samples written (%.1f/s) from %llu IMU packets\n", l.imuTopic.c_str(),
                 static_cast<ull>(l.imuWritten), rate(l.imuWritten, s.seconds), static_cast<ull>(c.stream.imuPackets));
    for (const auto& [reason, n] : c.stream.skipped)
      std::fprintf(stderr, "record: skipped %llu: %s\n", static_cast<ull>(n), reason.c_str());
  }
  for (const LiveCameraReport& cam : s.cameras) {
    const drivers::AravisCameraCounters& k = cam.counters;
    total += cam.frames;
    std::fprintf(stderr,
                 "record: %s: %llu frames written (%.1f/s); camera: received %llu, ok %llu, incomplete %llu, dropped "
                 "%llu (no buffer %llu, queue full %llu), repeated %llu, resend requests %llu, resent packets %llu, "
                 "reconnects %llu\n",
                 cam.topic.c_str(), static_cast<ull>(cam.frames), rate(cam.frames, s.seconds),
                 static_cast<ull>(k.received), static_cast<ull>(k.ok), static_cast<ull>(k.incomplete),
                 static_cast<ull>(k.dropped), static_cast<ull>(k.droppedNoBuffer),
                 static_cast<ull>(k.droppedQueueFull), static_cast<ull>(k.repeated),
                 static_cast<ull>(k.resendRequests), static_cast<ull>(k.resentPackets),
                 static_cast<ull>(k.reconnects));
  }
  std::fprintf(stderr, "record: wrote %s: %llu messages in %.1f s%s\n", s.bag.c_str(), static_cast<ull>(total),
               s.seconds, s.interrupted ? " (interrupted)" : "");
}

}  // namespace thermomap::host
