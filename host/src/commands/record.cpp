// thermomap record: live sensors (an Ouster LiDAR+IMU over UDP, cameras over Aravis) into a ROS1
// bag that the mapper replays unchanged. The bag is written as OUT.active and renamed to OUT
// once closed, also after Ctrl-C (SIGINT) or SIGTERM, so a bag under its final name is always
// complete; the counters of every sensor go to OUT.json.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "core/error.hpp"
#include "drivers/aravis_camera.hpp"
#include "drivers/atomic_file.hpp"
#include "drivers/bag_writer.hpp"
#include "drivers/live_ouster.hpp"
#include "drivers/rig_yaml.hpp"
#include "host/commands.hpp"
#include "record_summary.hpp"

namespace thermomap::host {
namespace {

namespace fs = std::filesystem;

struct RecordArgs {
  std::string rig, out, pixelFormat;
  std::vector<std::string> cameras;
  double duration = 0;
  double frameRate = 0, exposureUs = 0, gain = -1;
  int buffers = 8;
  bool json = false;
};

struct LiveCamera {
  std::string topic, frameId, infoTopic;
  std::optional<CameraModel> model;  // from the rig: CameraInfo beside each image
  std::unique_ptr<drivers::AravisCamera> camera;
  std::uint64_t written = 0;
};

struct LiveLidar {
  std::string frameId, imuFrameId;
  RecordedLidar report;
  std::unique_ptr<drivers::LiveOuster> ouster;
};

volatile std::sig_atomic_t gInterrupted = 0;
extern "C" void onInterrupt(int) { gInterrupted = 1; }

std::string aravisDevice(const std::string& spec, const std::string& where) {
  if (spec.rfind("aravis:", 0) != 0 || spec.size() == 7)
    throw InputError(where + ": expected aravis:ADDRESS_OR_SERIAL, got '" + spec + "'");
  return spec.substr(7);
}

drivers::AravisCameraOptions cameraOptions(const RecordArgs& a, const std::string& device, const std::string& topic) {
  drivers::AravisCameraOptions o;
  o.device = device;
  o.topic = topic;
  o.bufferCount = a.buffers;
  o.queueCapacity = 64;
  if (a.frameRate > 0) o.frameRateHz = a.frameRate;
  if (a.exposureUs > 0) o.exposureUs = a.exposureUs;
  if (a.gain >= 0) o.gainDb = a.gain;
  if (!a.pixelFormat.empty()) o.pixelFormat = pixelFormatFromEncoding(a.pixelFormat);
  return o;
}

std::vector<LiveCamera> openCameras(const RecordArgs& a, const std::optional<Rig>& rig) {
  std::vector<LiveCamera> cams;
  if (rig) {
    for (const auto& [name, c] : {std::pair{"rgb", &rig->rgb}, std::pair{"thermal", &rig->thermal}}) {
      if (c->device.empty()) continue;
      LiveCamera live{c->imageTopic, c->frameId, c->infoTopic, c->model, nullptr, 0};
      drivers::AravisCameraOptions o = cameraOptions(a, aravisDevice(c->device, a.rig + ": " + name + ".device"), c->imageTopic);
      o.pixelFormat = c->encoding;
      if (!o.frameRateHz) o.frameRateHz = c->rateHz;
      live.camera = std::make_unique<drivers::AravisCamera>(o);
      cams.push_back(std::move(live));
    }
    return cams;
  }
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    const std::string n = std::to_string(i);
    LiveCamera live{"/camera" + n + "/image_raw", "camera" + n, "", std::nullopt, nullptr, 0};
    live.camera = std::make_unique<drivers::AravisCamera>(
        cameraOptions(a, aravisDevice(a.cameras[i], "--camera"), live.topic));
    cams.push_back(std::move(live));
  }
  return cams;
}

// The rig's lidar.ouster: its metadata (relative to the rig file) and ports; errors name the field.
std::optional<LiveLidar> openLidar(const std::string& rigPath, const Rig& rig) {
  const RigOuster& o = rig.lidar.ouster;
  if (o.metadata.empty()) return std::nullopt;
  fs::path meta(o.metadata);
  if (meta.is_relative()) meta = fs::path(rigPath).parent_path() / meta;
  const std::string field = rigPath + ": lidar.ouster";
  if (!fs::is_regular_file(meta))
    throw InputError(field + ".metadata: no sensor metadata file '" + meta.string() + "'");
  drivers::ouster::Metadata metadata;
  try {
    metadata = drivers::ouster::loadMetadata(meta.string());
  } catch (const InputError& e) {
    throw InputError(field + ".metadata: " + e.what());
  }
  drivers::LiveOusterOptions options;
  options.udp.bindAddress = o.bindAddress;
  options.udp.lidarPort = o.lidarPort;
  options.udp.imuPort = o.imuPort;
  options.udp.topics.lidarTopic = rig.lidar.topic;
  options.udp.topics.imuTopic = rig.imu.topic;
  LiveLidar live;
  live.frameId = rig.lidar.frameId;
  live.imuFrameId = rig.imu.frameId;
  live.report.topic = rig.lidar.topic;
  live.report.imuTopic = rig.imu.topic;
  try {
    live.ouster = std::make_unique<drivers::LiveOuster>(metadata, options);
  } catch (const InputError& e) {
    throw InputError(field + ": " + e.what());
  }
  live.report.source = "Ouster " + metadata.productLine + " " + std::to_string(metadata.columnsPerFrame) + "x" +
                       std::to_string(metadata.pixelsPerColumn) + " on " + o.bindAddress + ":" +
                       std::to_string(live.ouster->lidarPort()) + "/" + std::to_string(live.ouster->imuPort());
  return live;
}

// Writes what the cameras have queued; true when anything was written.
bool drainCameras(std::vector<LiveCamera>& cams, drivers::BagWriter& bag) {
  bool any = false;
  for (LiveCamera& c : cams)
    while (std::optional<drivers::SensorMessage> m = c.camera->pop(std::chrono::milliseconds(0))) {
      const Image& image = std::get<Image>(m->data);
      bag.writeImage(c.topic, c.frameId, image);
      if (c.model && !c.infoTopic.empty()) bag.writeCameraInfo(c.infoTopic, c.frameId, image.stamp, *c.model);
      ++c.written;
      any = true;
    }
  return any;
}

// Writes up to `limit` queued scans and IMU samples (waiting up to `wait` for the first), in
// the one PointCloud2 / Imu layout that `thermomap convert` writes too.
bool drainLidar(LiveLidar& l, drivers::BagWriter& bag, std::chrono::milliseconds wait, std::size_t limit) {
  bool any = false;
  for (std::size_t i = 0; i < limit; ++i) {
    std::optional<drivers::SensorMessage> m = l.ouster->pop(any ? std::chrono::milliseconds(0) : wait);
    if (!m) break;
    any = true;
    if (const auto* cloud = std::get_if<PointCloud>(&m->data)) {
      bag.writePointCloud(m->topic, l.frameId, *cloud);
      ++l.report.scansWritten;
    } else if (const auto* imu = std::get_if<ImuSample>(&m->data)) {
      bag.writeImu(m->topic, l.imuFrameId, *imu);
      ++l.report.imuWritten;
    }
  }
  return any;
}

class SignalGuard {
 public:
  SignalGuard() {
    gInterrupted = 0;
    struct sigaction action {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &int_);
    sigaction(SIGTERM, &action, &term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &int_, nullptr);
    sigaction(SIGTERM, &term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction int_ {}, term_ {};
};

int record(const RecordArgs& a) {
  if (a.rig.empty() == a.cameras.empty()) throw UsageError("record: give --rig RIG.yaml or one or more --camera aravis:ADDRESS");
  if (a.duration < 0) throw UsageError("record: --duration must be positive");
  if (a.buffers < 1) throw UsageError("record: --buffers must be at least 1");
  std::optional<Rig> rig;
  if (!a.rig.empty()) rig = drivers::readRigYaml(a.rig);
  if (rig && rig->lidar.ouster.metadata.empty() && rig->rgb.device.empty() && rig->thermal.device.empty())
    throw InputError(a.rig + ": no live sensor: set lidar.ouster (metadata, ports), rgb.device or thermal.device "
                             "(aravis:ADDRESS_OR_SERIAL)");
  std::vector<LiveCamera> cams = openCameras(a, rig);
  // After the cameras (opening one takes a while): what the LiDAR sends from here on is recorded.
  std::optional<LiveLidar> lidar;
  if (rig) lidar = openLidar(a.rig, *rig);
  if (lidar)
    std::cerr << "record: " << lidar->report.topic << ", " << lidar->report.imuTopic << " <- " << lidar->report.source
              << "\n";
  for (const LiveCamera& c : cams) std::cerr << "record: " << c.topic << " <- " << c.camera->description() << "\n";

  const auto start = std::chrono::steady_clock::now();  // the LiDAR is receiving from here on
  const std::string active = a.out + ".active";
  drivers::BagWriter bag(active);
  RecordSummary summary;
  summary.bag = a.out;
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::cerr << "record: writing " << a.out << (a.duration > 0 ? "" : " until Ctrl-C") << "\n";
  {
    SignalGuard signals;
    while (!gInterrupted && (a.duration <= 0 || elapsed() < a.duration)) {
      if (lidar) drainLidar(*lidar, bag, std::chrono::milliseconds(5), 256);  // waits for the LiDAR
      if (!drainCameras(cams, bag) && !lidar) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    summary.interrupted = gInterrupted != 0;
  }
  summary.seconds = elapsed();
  if (lidar) {  // stop receiving, then write what was already decoded
    lidar->ouster->stop();
    while (drainLidar(*lidar, bag, std::chrono::milliseconds(0), SIZE_MAX)) {
    }
    lidar->report.counters = lidar->ouster->counters();
    lidar->ouster.reset();
    summary.lidar = lidar->report;
  }
  drainCameras(cams, bag);
  for (LiveCamera& c : cams) {
    summary.cameras.push_back({c.topic, c.camera->description(), c.written, c.camera->counters()});
    c.camera.reset();  // stop streaming before the bag is sealed
  }
  bag.close();
  std::error_code error;
  fs::rename(active, a.out, error);
  if (error) throw InputError(a.out + ": cannot rename " + active + ": " + error.message());
  const nlohmann::json report = toJson(summary);
  drivers::writeFileAtomically(a.out + ".json", [&](std::ostream& out) { out << report.dump(2) << "\n"; });
  printSummary(summary);
  if (a.json) std::cout << report.dump(2) << "\n";
  return 0;
}

}  // namespace

Command addRecordCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  auto args = std::make_shared<RecordArgs>();
  Command c;
  c.app = app.add_subcommand("record", "Record live sensors (Ouster LiDAR+IMU over UDP; cameras over Aravis: GigE "
                                       "Vision, USB3 Vision) into a ROS1 bag");
  auto* rig = c.app->add_option("--rig", args->rig, "Rig YAML: records lidar.ouster (LiDAR and IMU) and the rgb and "
                                                    "thermal cameras that have a device: field");
  c.app->add_option("--camera", args->cameras, "aravis:ADDRESS_OR_SERIAL, recorded as /camera<N>/image_raw; repeatable")
      ->excludes(rig);
  c.app->add_option("--out", args->out, "Output bag (written as OUT.active, renamed when closed; counters in OUT.json)")
      ->required();
  c.app->add_option("--duration", args->duration, "Seconds to record (default: until Ctrl-C)");
  c.app->add_option("--pixel-format", args->pixelFormat, "mono8, mono16, rgb8 or bayer_rggb8 (default: the camera's; "
                                                         "with --rig: the rig's encoding)");
  c.app->add_option("--frame-rate", args->frameRate, "Frames per second (default: the camera's; with --rig: rate_hz)");
  c.app->add_option("--exposure", args->exposureUs, "Exposure time in microseconds (default: the camera's)");
  c.app->add_option("--gain", args->gain, "Gain in dB (default: the camera's)");
  c.app->add_option("--buffers", args->buffers, "Frame buffers per camera")->capture_default_str();
  c.app->add_flag("--json", args->json, "Also print the counters (as in OUT.json) as JSON on stdout");
  c.run = [args] { return record(*args); };
  return c;
}

}  // namespace thermomap::host
