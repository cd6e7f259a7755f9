#include "live_map_input.hpp"

#include <algorithm>
#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"
#include "cli/live_rig.hpp"
#include "record_summary.hpp"

namespace thermomap::host {
namespace {

using Clock = std::chrono::steady_clock;

// What play() leaves for describe() and counters().
struct LiveReport {
  std::string lidarSource;
  std::uint64_t scans = 0, imu = 0;
  drivers::LiveOusterCounters lidar;
  std::vector<LiveCameraReport> cameras;
  double seconds = 0;
  bool interrupted = false;
};

struct Live {
  std::string rigPath;
  Rig rig;
  LiveMapOptions options;
  LiveReport report;
  Clock::time_point taken;  // when the messages being fed were taken from the sensors: the merge's clock

  void play(drivers::SensorSync& merger, const MapRunInput::Feed& feed) {
    InterruptGuard signals;  // from here on Ctrl-C ends the run with its outputs
    std::vector<LiveCamera> cams = openRigCameras(rigPath, rig, LiveCameraSettings{});
    const drivers::LiveOusterOptions lidarOptions;
    LiveLidar lidar = *openRigLidar(rigPath, rig, lidarOptions);  // after the cameras, which take a while
    report.lidarSource = lidar.source;
    std::cerr << "map: " << lidar.topic << ", " << lidar.imuTopic << " <- " << lidar.source << "\n";
    for (const LiveCamera& c : cams) std::cerr << "map: " << c.topic << " <- " << c.camera->description() << "\n";

    // What the sensors delivered is taken first and then fed as one batch (mapping it takes a
    // while), at the time it was taken: the merge's silence rule sees when the sensors delivered.
    taken = Clock::now();
    const auto start = taken;
    // The pipeline's merger orders the streams: a scan is stamped at its start and handed out
    // after its end; the Ouster's first message comes clockSettle after its packets.
    drivers::LiveStreamOptions streams;
    streams.silence = options.silence;
    streams.clock = [this] { return taken; };
    const Nanoseconds scanSpan = Nanoseconds(1.5e9 / rig.lidar.rateHz);
    streams.streams.push_back({lidar.topic, {lidar.topic, lidar.imuTopic}, scanSpan,
                               std::chrono::nanoseconds(lidarOptions.clockSettle) + options.silence});
    for (const LiveCamera& c : cams) streams.streams.push_back({c.topic, {c.topic, c.infoTopic}, 0, options.silence});
    merger.setLiveStreams(std::move(streams));
    const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    std::cerr << "map: mapping live ";
    if (options.duration > 0) std::cerr << "for " << options.duration << " s\n";
    else std::cerr << "until Ctrl-C\n";

    using Batch = std::vector<drivers::SensorMessage>;
    const auto takeLidar = [&](std::chrono::milliseconds wait, std::size_t limit, Batch& batch) {
      while (batch.size() < limit) {
        std::optional<drivers::SensorMessage> m = lidar.ouster->pop(batch.empty() ? wait : std::chrono::milliseconds(0));
        if (!m) break;
        ++(std::holds_alternative<PointCloud>(m->data) ? report.scans : report.imu);
        batch.push_back(std::move(*m));
      }
    };
    const auto takeCameras = [&](Batch& batch) {
      for (LiveCamera& c : cams)
        while (std::optional<drivers::SensorMessage> m = c.camera->pop(std::chrono::milliseconds(0))) {
          ++c.delivered;
          batch.push_back(std::move(*m));
        }
    };
    // The frames first: a LiDAR batch that takes long to map then never makes a camera look silent.
    const auto feedBatch = [&](Batch& batch) {
      std::stable_partition(batch.begin(), batch.end(),
                            [](const drivers::SensorMessage& m) { return drivers::isCameraMessage(m); });
      for (drivers::SensorMessage& m : batch) feed(std::move(m));
      batch.clear();
    };
    Batch batch;
    while (!InterruptGuard::interrupted() && (options.duration <= 0 || elapsed() < options.duration)) {
      takeLidar(std::chrono::milliseconds(5), 512, batch);  // waits for the LiDAR
      takeCameras(batch);
      taken = Clock::now();
      feedBatch(batch);
    }
    if (report.scans + report.imu == 0)
      std::cerr << "map: warning: nothing came from " << lidar.source
                << " (is the sensor's udp_dest this host, are the ports right?)\n";
    report.seconds = elapsed();
    report.interrupted = InterruptGuard::interrupted();
    // Stop receiving, the cameras together with the LiDAR (frames taken while its last queued
    // second is mapped would have no pose); what they delivered is mapped too.
    lidar.ouster->stop();
    takeCameras(batch);
    for (LiveCamera& c : cams) {
      report.cameras.push_back({c.topic, c.camera->description(), c.delivered, c.camera->counters()});
      c.camera.reset();
    }
    takeLidar(std::chrono::milliseconds(0), SIZE_MAX, batch);
    report.lidar = lidar.ouster->counters();
    lidar.ouster.reset();
    taken = Clock::now();
    for (const LiveCamera& c : cams) merger.endLiveStream(c.topic);
    feedBatch(batch);
  }

  nlohmann::json describe() const {
    nlohmann::json sensors = nlohmann::json::array();
    sensors.push_back({{"topics", {rig.lidar.topic, rig.imu.topic}}, {"source", report.lidarSource}});
    for (const LiveCameraReport& c : report.cameras) sensors.push_back({{"topics", {c.topic}}, {"source", c.device}});
    return {{"live", rigPath},
            {"sensors", sensors},
            {"seconds", report.seconds},
            {"duration_s", options.duration},
            {"interrupted", report.interrupted}};
  }

  nlohmann::json counters(const drivers::SensorSync& merger) const {
    const drivers::LiveOusterCounters& l = report.lidar;
    nlohmann::json live;
    live["lidar"] = ousterCountersJson(l);
    live["lidar"].update({{"topic", rig.lidar.topic}, {"scans_delivered", report.scans}, {"imu_delivered", report.imu}});
    live["cameras"] = nlohmann::json::array();
    for (const LiveCameraReport& c : report.cameras) {
      nlohmann::json cam = cameraCountersJson(c.counters);
      cam.update({{"topic", c.topic}, {"device", c.device}, {"frames_delivered", c.frames}});
      live["cameras"].push_back(cam);
    }
    std::uint64_t released = 0, forced = 0, outOfOrder = 0;
    for (const auto& [topic, c] : merger.counters()) {
      released += c.released;
      forced += c.forcedEarly;
    }
    nlohmann::json silences = nlohmann::json::object(), late = nlohmann::json::object();
    for (const drivers::LiveStreamCounters& s : merger.liveStreams()) {
      outOfOrder += s.outOfOrder;
      late[s.name] = s.outOfOrder;
      silences[s.name] = s.silences;
    }
    live["merge"] = {{"released", released},
                     {"out_of_order", outOfOrder},
                     {"out_of_order_by_stream", late},
                     {"released_early_buffer_full", forced},
                     {"silences_by_stream", silences}};
    return {{"live", live}};
  }
};

}  // namespace

MapRunInput liveMapInput(const std::filesystem::path& rigPath, const LiveMapOptions& options) {
  auto live = std::make_shared<Live>();
  live->rigPath = rigPath.string();
  live->rig = drivers::readRigYaml(live->rigPath);
  live->options = options;
  requireLiveSensor(live->rigPath, live->rig);
  if (live->rig.lidar.ouster.metadata.empty())
    throw InputError(live->rigPath + ": no live LiDAR: map --live needs lidar.ouster (metadata, ports) for the odometry");
  MapRunInput input;
  input.rig = live->rig;
  input.play = [live](drivers::SensorSync& merger, const MapRunInput::Feed& feed) { live->play(merger, feed); };
  input.describe = [live] { return live->describe(); };
  input.counters = [live](const drivers::SensorSync& merger) { return live->counters(merger); };
  return input;
}

}  // namespace thermomap::host
