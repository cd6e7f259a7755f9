// Frame pairs per second of the whole thermal-visible fusion chain: the GPU path
// (gpu::ThermalFusion, one submission per pair) and an OpenCV CPU path doing the same stages
// with OpenCV's optimised functions (precomputed remap tables, as a CPU implementation would),
// side by side, at the paper's sizes (640x512 thermal + 1280x1024 RGB) and at 1280x1024 +
// 3840x2160. GPU milliseconds per stage come from the timestamp queries.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <ctime>
#include <map>

#include "bench_main.hpp"
#include "gpu/context.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_fusion.hpp"
#include "core/colormap.hpp"

namespace {

using namespace thermomap;

struct Pair {
  int vw, vh, tw, th;
};

gpu::FusionGeometry geometry(const Pair& p) {
  gpu::FusionGeometry g;
  g.visible = {p.vw, p.vh, 0.9 * p.vw, 0.9 * p.vw, p.vw / 2.0, p.vh / 2.0, -0.12, 0.03, 0.0004, -0.0003, 0.0};
  g.thermal = {p.tw, p.th, 1.0 * p.tw, 1.0 * p.tw, p.tw / 2.0, p.th / 2.0, -0.2, 0.05, 0.0, 0.0, 0.0};
  g.T_T_V.translation() = Eigen::Vector3d(0.05, -0.01, 0.0);
  return g;
}

gpu::FusionConfig config() {
  gpu::FusionConfig c;
  c.radiometry.model = gpu::RadiometricModel::Linear;
  c.radiometry.gain = 0.01;
  c.radiometry.offset = -20.0;
  c.colormap = colormapLut(Colormap::Ironbow);
  return c;
}

// A textured visible frame and thermal counts with warm spots, as in the tests.
void makeFrames(const Pair& p, cv::Mat& rgb, cv::Mat& counts) {
  rgb.create(p.vh, p.vw, CV_8UC3);
  cv::randu(rgb, 0, 255);
  cv::GaussianBlur(rgb, rgb, cv::Size(5, 5), 2.0);
  counts.create(p.th, p.tw, CV_16U);
  cv::Mat t(p.th, p.tw, CV_32F);
  cv::randn(t, 21.0, 0.3);
  for (int i = 0; i < 6; ++i)
    cv::circle(t, cv::Point(p.tw * (i + 1) / 7, p.th / 2 + (i % 2) * p.th / 5), p.tw / 40 + 2, cv::Scalar(35 + 3 * i), -1);
  t.convertTo(counts, CV_16U, 100.0, 2000.0);  // count = (T + 20) / 0.01
}

Image toImage(const cv::Mat& m, PixelFormat f) {
  Image img(m.cols, m.rows, f);
  for (int y = 0; y < m.rows; ++y) std::memcpy(img.row<std::uint8_t>(y), m.ptr(y), img.stride);
  return img;
}

double processCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

gpu::Context& context() {
  static gpu::Context ctx;
  return ctx;
}

void gpuFusion(benchmark::State& state, Pair p) {
  cv::Mat rgb, counts;
  makeFrames(p, rgb, counts);
  const Image visible = toImage(rgb, PixelFormat::Rgb8);
  Image thermal = toImage(counts, PixelFormat::Gray16);
  gpu::ThermalFusion fusion(context(), p.vw, p.vh, p.tw, p.th, config(), geometry(p));
  gpu::Stream stream(context());
  std::map<std::string, double> stageMs;
  stream.begin();  // the first frame also builds the registration maps: not timed
  fusion.record(stream, visible, thermal);
  stream.run();
  const double cpu0 = processCpuMs();
  for (auto _ : state) {
    stream.begin();
    fusion.record(stream, visible, thermal);
    stream.run();
    for (const auto& s : stream.stageTimes()) stageMs[s.name] += s.gpuMs;
  }
  // CPU time of all threads (lavapipe's workers included): on a CPU device the work itself,
  // and a figure that other load on the machine disturbs less than wall time.
  state.counters["cpu_ms_all_threads"] = (processCpuMs() - cpu0) / double(state.iterations());
  double total = 0;
  for (const auto& [name, ms] : stageMs) {
    state.counters[name.substr(name.find('_') + 1) + "_ms"] = ms / double(state.iterations());
    total += ms;
  }
  state.counters["gpu_ms"] = total / double(state.iterations());
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["regions"] = fusion.threshold().regions;
  state.SetLabel(context().device().name);
}

// The same stages with OpenCV on the CPU.
struct OpenCvFusion {
  cv::Mat rgbMap1, rgbMap2, tMapX, tMapY, tValid, lut, smoothed;
  float thresholdSmoothed = 0;
  bool first = true;
  gpu::FusionConfig c = config();

  explicit OpenCvFusion(const Pair& p) {
    const gpu::FusionGeometry g = geometry(p);
    const cv::Matx33d Kv(g.visible.fx, 0, g.visible.cx, 0, g.visible.fy, g.visible.cy, 0, 0, 1);
    const cv::Vec<double, 5> Dv(g.visible.k1, g.visible.k2, g.visible.p1, g.visible.p2, g.visible.k3);
    cv::initUndistortRectifyMap(Kv, Dv, cv::Mat(), Kv, cv::Size(p.vw, p.vh), CV_16SC2, rgbMap1, rgbMap2);
    // Thermal pixel of every undistorted visible pixel at the scene depth.
    std::vector<cv::Point3d> rays;
    for (int v = 0; v < p.vh; ++v)
      for (int u = 0; u < p.vw; ++u)
        rays.emplace_back((u - g.visible.cx) / g.visible.fx * double(c.sceneDepth),
                          (v - g.visible.cy) / g.visible.fy * double(c.sceneDepth), double(c.sceneDepth));
    const cv::Matx33d Kt(g.thermal.fx, 0, g.thermal.cx, 0, g.thermal.fy, g.thermal.cy, 0, 0, 1);
    const cv::Vec<double, 5> Dt(g.thermal.k1, g.thermal.k2, g.thermal.p1, g.thermal.p2, g.thermal.k3);
    std::vector<cv::Point2d> uv;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(g.T_T_V.translation().x(), g.T_T_V.translation().y(), g.T_T_V.translation().z()), Kt, Dt, uv);
    cv::Mat mx(p.vh, p.vw, CV_32F), my(p.vh, p.vw, CV_32F);
    for (int i = 0; i < p.vw * p.vh; ++i) {
      mx.at<float>(i) = float(uv[std::size_t(i)].x);
      my.at<float>(i) = float(uv[std::size_t(i)].y);
    }
    cv::convertMaps(mx, my, tMapX, tMapY, CV_16SC2);
    cv::Mat ones(p.th, p.tw, CV_8U, cv::Scalar(255));
    cv::remap(ones, tValid, tMapX, tMapY, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    lut.create(256, 1, CV_8UC3);
    for (int i = 0; i < 256; ++i)
      for (int ch = 0; ch < 3; ++ch) lut.at<cv::Vec3b>(i)[ch] = std::uint8_t(c.colormap[std::size_t(i)] >> (8 * ch));
  }

  int run(const cv::Mat& rgbIn, const cv::Mat& counts) {
    cv::Mat rgb, thermalC, temperature, valid;
    cv::remap(rgbIn, rgb, rgbMap1, rgbMap2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    counts.convertTo(thermalC, CV_32F, c.radiometry.gain, c.radiometry.offset);
    cv::remap(thermalC, temperature, tMapX, tMapY, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    valid = tValid;
    cv::Scalar mean, stddev;
    cv::meanStdDev(temperature, mean, stddev, valid);
    double lo, hi;
    cv::minMaxLoc(temperature, &lo, &hi, nullptr, nullptr, valid);
    cv::Mat hist;
    const int bins = 1024;
    const float range[] = {float(lo), float(hi) + 1e-6f};
    const float* ranges[] = {range};
    cv::calcHist(&temperature, 1, nullptr, valid, hist, 1, &bins, ranges);
    const double n = cv::sum(hist)[0];
    auto quantile = [&](double q) {
      double cum = 0;
      for (int b = 0; b < bins; ++b)
        if ((cum += double(hist.at<float>(b))) >= q * n) return lo + (b + 0.5) * (hi - lo) / bins;
      return hi;
    };
    const double tmin = quantile(double(c.pLow)), tmax = quantile(double(c.pHigh));
    const float ta = float(std::clamp((mean[0] + double(c.k) * stddev[0] - tmin) / (tmax - tmin), 0.0, 1.0));
    thresholdSmoothed = first ? ta : c.alpha * ta + (1 - c.alpha) * thresholdSmoothed;
    cv::Mat norm;
    temperature.convertTo(norm, CV_32F, 1.0 / (tmax - tmin), -tmin / (tmax - tmin));
    cv::min(cv::max(norm, 0.0), 1.0, norm);
    if (first) smoothed = norm.clone();
    else cv::accumulateWeighted(norm, smoothed, c.alpha);
    first = false;
    cv::Mat mask = (smoothed > thresholdSmoothed) & valid;
    cv::Mat labels, stats, centroids;
    const int regions = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    cv::Mat levels, thermal, hot, base;
    smoothed.convertTo(levels, CV_8U, 255.0);
    cv::applyColorMap(levels, thermal, lut);
    cv::addWeighted(thermal, double(c.wHot), rgb, 1.0 - double(c.wHot), 0.0, hot);
    cv::addWeighted(thermal, double(c.wBase), rgb, 1.0 - double(c.wBase), 0.0, base);
    hot.copyTo(base, mask);
    rgb.copyTo(base, ~valid);
    benchmark::DoNotOptimize(base.data);
    return regions - 1;
  }
};

void opencvFusion(benchmark::State& state, Pair p) {
  cv::Mat rgb, counts;
  makeFrames(p, rgb, counts);
  OpenCvFusion fusion(p);
  int regions = fusion.run(rgb, counts);
  const double cpu0 = processCpuMs();
  for (auto _ : state) regions = fusion.run(rgb, counts);
  state.counters["cpu_ms_all_threads"] = (processCpuMs() - cpu0) / double(state.iterations());
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["regions"] = regions;
  state.SetLabel(std::to_string(cv::getNumThreads()) + " OpenCV threads");
}

}  // namespace

int main(int argc, char** argv) {
  for (const Pair p : {Pair{1280, 1024, 640, 512}, Pair{3840, 2160, 1280, 1024}}) {
    const std::string size = std::to_string(p.tw) + "x" + std::to_string(p.th) + "+" + std::to_string(p.vw) + "x" +
                             std::to_string(p.vh);
    benchmark::RegisterBenchmark(("fusion/" + size + "/gpu").c_str(), gpuFusion, p)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("fusion/" + size + "/opencv").c_str(), opencvFusion, p)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  return thermomap::bench::runRegisteredBenchmarks(argc, argv);
}
