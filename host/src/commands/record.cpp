// thermomap record: live cameras into a ROS1 bag that the mapper replays unchanged. The bag is
// written as OUT.active and renamed to OUT once closed, also after Ctrl-C (SIGINT), so a bag
// under its final name is always complete.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "core/error.hpp"
#include "drivers/aravis_camera.hpp"
#include "drivers/bag_writer.hpp"
#include "drivers/rig_yaml.hpp"
#include "host/commands.hpp"

namespace thermomap::host {
namespace {

struct RecordArgs {
  std::string rig, out, pixelFormat;
  std::vector<std::string> cameras;
  double duration = 0;
  double frameRate = 0, exposureUs = 0, gain = -1;
  int buffers = 8;
};

struct LiveCamera {
  std::string topic, frameId, infoTopic;
  std::optional<CameraModel> model;  // from the rig: CameraInfo beside each image
  std::unique_ptr<drivers::AravisCamera> camera;
  std::uint64_t written = 0;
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

std::vector<LiveCamera> openCameras(const RecordArgs& a) {
  std::vector<LiveCamera> cams;
  if (!a.rig.empty()) {
    const Rig rig = drivers::readRigYaml(a.rig);
    for (const auto& [name, c] : {std::pair{"rgb", &rig.rgb}, std::pair{"thermal", &rig.thermal}}) {
      if (c->device.empty()) continue;
      LiveCamera live{c->imageTopic, c->frameId, c->infoTopic, c->model, nullptr, 0};
      drivers::AravisCameraOptions o = cameraOptions(a, aravisDevice(c->device, a.rig + ": " + name + ".device"), c->imageTopic);
      o.pixelFormat = c->encoding;
      if (!o.frameRateHz) o.frameRateHz = c->rateHz;
      live.camera = std::make_unique<drivers::AravisCamera>(o);
      cams.push_back(std::move(live));
    }
    if (cams.empty())
      throw InputError(a.rig + ": no live camera: set rgb.device or thermal.device (aravis:ADDRESS_OR_SERIAL)");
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

// Writes what the cameras have queued; true when anything was written.
bool drain(std::vector<LiveCamera>& cams, drivers::BagWriter& bag) {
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

int record(const RecordArgs& a) {
  if (a.rig.empty() == a.cameras.empty()) throw UsageError("record: give --rig RIG.yaml or one or more --camera aravis:ADDRESS");
  if (a.duration < 0) throw UsageError("record: --duration must be positive");
  if (a.buffers < 1) throw UsageError("record: --buffers must be at least 1");
  std::vector<LiveCamera> cams = openCameras(a);
  for (const LiveCamera& c : cams) std::cerr << "record: " << c.topic << " <- " << c.camera->description() << "\n";

  const std::string active = a.out + ".active";
  drivers::BagWriter bag(active);
  gInterrupted = 0;
  struct sigaction action {}, previous {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::cerr << "record: writing " << a.out << (a.duration > 0 ? "" : " until Ctrl-C") << "\n";
  try {
    while (!gInterrupted && (a.duration <= 0 || elapsed() < a.duration))
      if (!drain(cams, bag)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    drain(cams, bag);
  } catch (...) {
    sigaction(SIGINT, &previous, nullptr);
    throw;
  }
  sigaction(SIGINT, &previous, nullptr);
  const double seconds = elapsed();
  std::vector<drivers::AravisCameraCounters> counters;
  for (LiveCamera& c : cams) {
    counters.push_back(c.camera->counters());
    c.camera.reset();  // stop streaming before the bag is sealed
  }
  bag.close();
  std::error_code error;
  std::filesystem::rename(active, a.out, error);
  if (error) throw InputError(a.out + ": cannot rename " + active + ": " + error.message());

  std::uint64_t total = 0;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const drivers::AravisCameraCounters& k = counters[i];
    total += cams[i].written;
    std::fprintf(stderr,
                 "record: %s: %llu frames written (%.1f/s); camera: received %llu, ok %llu, incomplete %llu, dropped "
                 "%llu (no buffer %llu, queue full %llu), repeated %llu, resend requests %llu, resent packets %llu, "
                 "reconnects %llu\n",
                 cams[i].topic.c_str(), static_cast<unsigned long long>(cams[i].written),
                 static_cast<double>(cams[i].written) / seconds, static_cast<unsigned long long>(k.received),
                 static_cast<unsigned long long>(k.ok), static_cast<unsigned long long>(k.incomplete),
                 static_cast<unsigned long long>(k.dropped), static_cast<unsigned long long>(k.droppedNoBuffer),
                 static_cast<unsigned long long>(k.droppedQueueFull), static_cast<unsigned long long>(k.repeated),
                 static_cast<unsigned long long>(k.resendRequests),
                 static_cast<unsigned long long>(k.resentPackets), static_cast<unsigned long long>(k.reconnects));
  }
  std::fprintf(stderr, "record: wrote %s: %llu frames in %.1f s%s\n", a.out.c_str(),
               static_cast<unsigned long long>(total), seconds, gInterrupted ? " (interrupted)" : "");
  return 0;
}

}  // namespace

Command addRecordCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  auto args = std::make_shared<RecordArgs>();
  Command c;
  c.app = app.add_subcommand("record", "Record live cameras (Aravis: GigE Vision, USB3 Vision) into a ROS1 bag");
  auto* rig = c.app->add_option("--rig", args->rig, "Rig YAML: records rgb and thermal where they have a device: field");
  c.app->add_option("--camera", args->cameras, "aravis:ADDRESS_OR_SERIAL, recorded as /camera<N>/image_raw; repeatable")
      ->excludes(rig);
  c.app->add_option("--out", args->out, "Output bag (written as OUT.active, renamed when closed)")->required();
  c.app->add_option("--duration", args->duration, "Seconds to record (default: until Ctrl-C)");
  c.app->add_option("--pixel-format", args->pixelFormat, "mono8, mono16, rgb8 or bayer_rggb8 (default: the camera's; "
                                                         "with --rig: the rig's encoding)");
  c.app->add_option("--frame-rate", args->frameRate, "Frames per second (default: the camera's; with --rig: rate_hz)");
  c.app->add_option("--exposure", args->exposureUs, "Exposure time in microseconds (default: the camera's)");
  c.app->add_option("--gain", args->gain, "Gain in dB (default: the camera's)");
  c.app->add_option("--buffers", args->buffers, "Frame buffers per camera")->capture_default_str();
  c.run = [args] { return record(*args); };
  return c;
}

}  // namespace thermomap::host
