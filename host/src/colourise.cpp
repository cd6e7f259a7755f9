#include "host/colourise.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "gpu/context.hpp"
#include "host/cloud_io.hpp"

namespace thermomap::host {

namespace {

cv::Mat readImage(const std::filesystem::path& path, int flags) {
  if (!std::filesystem::exists(path)) throw InputError("cannot open image '" + path.string() + "'");
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty() || m.cols < 1 || m.rows < 1) throw InputError("image '" + path.string() + "': cannot decode (corrupt or not an image)");
  return m;
}

void checkSize(const cv::Mat& m, const CameraModel& c, const std::filesystem::path& image,
               const std::filesystem::path& camera) {
  if (m.cols != c.width || m.rows != c.height)
    throw InputError("image '" + image.string() + "' is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                     " but camera '" + camera.string() + "' says " + std::to_string(c.width) + "x" +
                     std::to_string(c.height));
}

// The counts of the passes after `before` (the counters are running totals).
gpu::VoxelMapCounters difference(const gpu::VoxelMapCounters& after, const gpu::VoxelMapCounters& before) {
  gpu::VoxelMapCounters d = after;
  d.points -= before.points;
  d.inserted -= before.inserted;
  d.updated -= before.updated;
  d.dropped -= before.dropped;
  d.projected -= before.projected;
  d.visible -= before.visible;
  d.occluded -= before.occluded;
  d.outOfView -= before.outOfView;
  d.oblique -= before.oblique;
  d.rgbSamples -= before.rgbSamples;
  d.temperatureSamples -= before.temperatureSamples;
  d.hotSamples -= before.hotSamples;
  d.saturated -= before.saturated;
  return d;
}

}  // namespace

ColouriseInputs loadColouriseInputs(const ColouriseFiles& f) {
  ColouriseInputs in;
  in.points = readCloud(f.cloud);
  for (auto& p : in.points) p.w = 1.0f;
  in.camera = readCameraYaml(f.camera);
  in.T_W_C = readTransformYaml(f.extrinsic).inverse();  // T_lidar_camera
  const cv::Mat bgr = readImage(f.image, cv::IMREAD_COLOR);
  checkSize(bgr, in.camera, f.image, f.camera);
  in.rgb.resize(std::size_t(bgr.cols) * bgr.rows);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      in.rgb[std::size_t(y) * bgr.cols + x] = std::uint32_t(c[2]) | (std::uint32_t(c[1]) << 8) |
                                              (std::uint32_t(c[0]) << 16) | 0xff000000u;
    }
  const bool anyThermal = !f.thermal.empty() || !f.thermalCamera.empty() || !f.thermalExtrinsic.empty();
  if (!anyThermal) {
    if (f.thermalScale) throw UsageError("--thermal-scale needs a thermal image (--thermal)");
    if (f.thermalOffset) throw UsageError("--thermal-offset needs a thermal image (--thermal)");
    if (f.hotThreshold) throw UsageError("--hot-threshold needs a thermal image (--thermal)");
  }
  if (anyThermal) {
    if (f.thermal.empty() || f.thermalCamera.empty() || f.thermalExtrinsic.empty())
      throw UsageError("--thermal, --thermal-camera and --thermal-extrinsic go together");
    in.thermalCamera = readCameraYaml(f.thermalCamera);
    in.T_W_T = readTransformYaml(f.thermalExtrinsic, "T_camera_lidar").inverse();
    const cv::Mat t = readImage(f.thermal, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
    checkSize(t, *in.thermalCamera, f.thermal, f.thermalCamera);
    const bool sixteen = t.depth() == CV_16U;
    const double scale = f.thermalScale.value_or(sixteen ? 0.01 : 1.0);
    const double offset = f.thermalOffset.value_or(sixteen ? -273.15 : 0.0);
    in.temperature.resize(std::size_t(t.cols) * t.rows);
    for (int y = 0; y < t.rows; ++y)
      for (int x = 0; x < t.cols; ++x) {
        const double v = sixteen ? t.at<std::uint16_t>(y, x) : t.at<std::uint8_t>(y, x);
        in.temperature[std::size_t(y) * t.cols + x] = static_cast<float>(scale * v + offset);
      }
    if (f.hotThreshold) {
      in.hotLabel.resize(in.temperature.size());
      for (std::size_t i = 0; i < in.temperature.size(); ++i) in.hotLabel[i] = double(in.temperature[i]) >= *f.hotThreshold;
    }
  }
  return in;
}

ColouriseResult colourise(gpu::Context& context, const ColouriseInputs& in, float voxelSize,
                          const gpu::ColouriseSettings& settings) {
  if (in.points.empty()) throw InputError("colourise: the cloud has no points");
  const std::size_t n = in.points.size();
  gpu::Buffer<glm::vec4> points(context, n, "cloud");
  points.upload(in.points);
  gpu::Buffer<std::uint32_t> rgb(context, in.rgb.size(), "rgb image");
  rgb.upload(in.rgb);
  gpu::VoxelMapConfig cfg;
  cfg.voxelSize = voxelSize;
  cfg.initialCapacity = std::size_t(double(n * (in.thermalCamera ? 2 : 1)) / 0.75) + 1;  // no growth
  gpu::GpuVoxelMap map(context, cfg);
  gpu::Colouriser rgbColouriser(context, in.camera, n);
  // One submission per camera, so that each camera's counters stand on their own: both passes
  // count the scan's points.
  ColouriseResult r;
  gpu::Stream stream(context);
  stream.begin();
  rgbColouriser.record(stream, map, points, n, in.T_W_C, {&rgb, nullptr, nullptr}, 0, settings);
  stream.run();
  map.sync();
  r.stages = stream.stageTimes();
  r.rgbCounters = map.counters();
  std::optional<gpu::Buffer<float>> temperature;
  std::optional<gpu::Buffer<std::uint32_t>> label;
  std::optional<gpu::Colouriser> thermal;
  if (in.thermalCamera) {  // the same scan seen by the thermal camera: samples only
    temperature.emplace(context, in.temperature.size(), "temperature image");
    temperature->upload(in.temperature);
    if (!in.hotLabel.empty()) {
      label.emplace(context, in.hotLabel.size(), "hot label");
      label->upload(in.hotLabel);
    }
    thermal.emplace(context, *in.thermalCamera, n);
    gpu::ColouriseSettings samplesOnly = settings;
    samplesOnly.insertGeometry = false;
    stream.begin();
    thermal->record(stream, map, points, n, in.T_W_T, {nullptr, &*temperature, label ? &*label : nullptr}, 0,
                    samplesOnly);
    stream.run();
    map.sync();
    for (gpu::StageTime st : stream.stageTimes()) {
      st.name = "thermal " + st.name;
      r.stages.push_back(st);
    }
    r.thermalCounters = difference(map.counters(), r.rgbCounters);
  }
  r.voxels = map.download();
  r.counters = map.counters();
  return r;
}

}  // namespace thermomap::host
