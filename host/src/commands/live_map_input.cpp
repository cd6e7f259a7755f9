#include "live_map_input.hpp"

#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"
#include "host/stamp_merge.hpp"
#include "live_rig.hpp"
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
  std::vector<StampMergeStream> streams;
  std::uint64_t released = 0, forced = 0;
  double seconds = 0;
  bool interrupted = false;
};

struct Live {
  std::string rigPath;
  Rig rig;
  LiveMapOptions options;
  LiveReport report;

  void play(const std::function<void(drivers::SensorMessage)>& feed) {
    InterruptGuard signals;  // from here on Ctrl-C ends the run with its outputs
    std::vector<LiveCamera> cams = openRigCameras(rigPath, rig, LiveCameraSettings{});
    const drivers::LiveOusterOptions lidarOptions;
    LiveLidar lidar = *openRigLidar(rigPath, rig, lidarOptions);  // after the cameras, which take a while
    report.lidarSource = lidar.source;
    std::cerr << "map: " << lidar.topic << ", " << lidar.imuTopic << " <- " << lidar.source << "\n";
    for (const LiveCamera& c : cams) std::cerr << "map: " << c.topic << " <- " << c.camera->description() << "\n";

    const auto start = Clock::now();
    StampMerge merge(options.silence);
    // A scan is stamped at its start and handed out after its end; the Ouster's first message
    // comes clockSettle after its packets.
    const Nanoseconds scanSpan = Nanoseconds(1.5e9 / rig.lidar.rateHz);
    const int lidarStream = merge.addStream(lidar.topic, scanSpan,
                                            std::chrono::nanoseconds(lidarOptions.clockSettle) + options.silence, start);
    std::vector<int> camStream;
    for (const LiveCamera& c : cams) camStream.push_back(merge.addStream(c.topic, 0, options.silence, start));
    const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    std::cerr << "map: mapping live ";
    if (options.duration > 0) std::cerr << "for " << options.duration << " s\n";
    else std::cerr << "until Ctrl-C\n";

    const auto takeLidar = [&](std::chrono::milliseconds wait, std::size_t limit) {
      bool any = false;
      for (std::size_t i = 0; i < limit; ++i) {
        std::optional<drivers::SensorMessage> m = lidar.ouster->pop(any ? std::chrono::milliseconds(0) : wait);
        if (!m) break;
        any = true;
        ++(std::holds_alternative<PointCloud>(m->data) ? report.scans : report.imu);
        merge.push(lidarStream, std::move(*m), Clock::now());
      }
      return any;
    };
    const auto takeCameras = [&] {
      for (std::size_t i = 0; i < cams.size(); ++i)
        while (std::optional<drivers::SensorMessage> m = cams[i].camera->pop(std::chrono::milliseconds(0))) {
          ++cams[i].delivered;
          merge.push(camStream[i], std::move(*m), Clock::now());
        }
    };
    while (!InterruptGuard::interrupted() && (options.duration <= 0 || elapsed() < options.duration)) {
      takeLidar(std::chrono::milliseconds(5), 512);  // waits for the LiDAR
      takeCameras();
      merge.release(Clock::now(), feed);
    }
    if (report.scans + report.imu == 0)
      std::cerr << "map: warning: nothing came from " << lidar.source
                << " (is the sensor's udp_dest this host, are the ports right?)\n";
    report.seconds = elapsed();
    report.interrupted = InterruptGuard::interrupted();
    // Stop receiving; what the sensors had already delivered is mapped too.
    lidar.ouster->stop();
    while (takeLidar(std::chrono::milliseconds(0), SIZE_MAX)) {
    }
    report.lidar = lidar.ouster->counters();
    lidar.ouster.reset();
    takeCameras();
    for (LiveCamera& c : cams) {
      report.cameras.push_back({c.topic, c.camera->description(), c.delivered, c.camera->counters()});
      c.camera.reset();
    }
    merge.flush(feed);
    report.streams = merge.streams();
    report.released = merge.released();
    report.forced = merge.forced();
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

  nlohmann::json counters() const {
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
    std::uint64_t outOfOrder = 0;
    nlohmann::json silences = nlohmann::json::object(), late = nlohmann::json::object();
    for (const StampMergeStream& s : report.streams) {
      outOfOrder += s.outOfOrder;
      late[s.name] = s.outOfOrder;
      silences[s.name] = s.silences;
    }
    live["merge"] = {{"released", report.released},
                     {"out_of_order", outOfOrder},
                     {"out_of_order_by_stream", late},
                     {"released_early_buffer_full", report.forced},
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
  input.play = [live](const std::function<void(drivers::SensorMessage)>& feed) { live->play(feed); };
  input.describe = [live] { return live->describe(); };
  input.counters = [live] { return live->counters(); };
  return input;
}

}  // namespace thermomap::host
