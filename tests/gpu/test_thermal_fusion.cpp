// gpu::ThermalFusion against the CPU reference (tests/reference/fusion.*), stage by stage and as a
// chain over 20 frames, on synthetic frames with known hot spots and on the real pairs in
// ../shared/data/thermal_visible_pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_fusion.hpp"
#include "core/colormap.hpp"
#include "reference/fusion.hpp"
#include "reference/image_stats.hpp"
#include "support/gpu_test.hpp"
#include "support/shared_data.hpp"

namespace thermomap::gpu {
namespace {

Image toImage(const cv::Mat& m, PixelFormat f, std::int64_t stamp = 0) {
  Image img(m.cols, m.rows, f, stamp);
  for (int y = 0; y < m.rows; ++y) std::memcpy(img.row<std::uint8_t>(y), m.ptr(y), img.stride);
  return img;
}

cv::Mat asMat(const Image& img) {
  const int type = img.format == PixelFormat::Float32 ? CV_32F : img.format == PixelFormat::Rgb8 ? CV_8UC3 : CV_8U;
  return cv::Mat(img.height, img.width, type, const_cast<std::uint8_t*>(img.data.data()), img.stride).clone();
}

FusionGeometry testGeometry(int vw, int vh, int tw, int th) {
  FusionGeometry g;
  g.visible = {vw, vh, 0.9 * vw, 0.9 * vw, vw / 2.0 - 0.3, vh / 2.0 + 0.4, -0.12, 0.03, 0.0004, -0.0003, 0.0};
  g.thermal = {tw, th, 1.0 * tw, 1.0 * tw, tw / 2.0 + 0.2, th / 2.0 - 0.3, -0.2, 0.05, 0.0, 0.0, 0.0};
  g.T_T_V.linear() = (Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.008, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
  g.T_T_V.translation() = Eigen::Vector3d(0.05, -0.01, 0.0);
  return g;
}

FusionConfig testConfig() {
  FusionConfig c;
  c.radiometry.model = RadiometricModel::Linear;
  c.radiometry.gain = 0.01;    // 10 mK per count
  c.radiometry.offset = -20.0;  // count 4000 = 20 C
  c.minRegionArea = 12;
  c.colormap = colormapLut(Colormap::Ironbow);
  return c;
}

// A textured visible frame and a thermal frame of 16-bit counts: 18-24 C background with a
// gradient and noise, plus hot spots that move a little from frame to frame.
struct Frames {
  Image visible, thermal;
};
Frames syntheticFrames(int vw, int vh, int tw, int th, int frame, PixelFormat visibleFormat = PixelFormat::Rgb8) {
  std::mt19937 rng(std::uint32_t(1000 + frame));
  std::normal_distribution<float> noise(0.0f, 0.05f);
  cv::Mat rgb(vh, vw, CV_8UC3);
  for (int y = 0; y < vh; ++y)
    for (int x = 0; x < vw; ++x)
      rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(std::uint8_t((x * 7 + y * 3) % 256), std::uint8_t(((x / 8 + y / 8) % 2) * 180 + 30),
                                          std::uint8_t((x * y) % 251));
  cv::Mat counts(th, tw, CV_16U);
  const struct {
    float x, y, r, dT;
  } spots[] = {{0.3f, 0.4f, 0.06f, 18.0f}, {0.7f, 0.6f, 0.04f, 12.0f}, {0.55f, 0.2f, 0.02f, 25.0f}};
  for (int y = 0; y < th; ++y)
    for (int x = 0; x < tw; ++x) {
      float t = 18.0f + 6.0f * float(x) / float(tw) + noise(rng);
      for (const auto& s : spots) {
        const float dx = float(x) / float(tw) - s.x - 0.004f * float(frame), dy = float(y) / float(th) - s.y;
        if (dx * dx + dy * dy < s.r * s.r) t += s.dT;
      }
      counts.at<std::uint16_t>(y, x) = std::uint16_t(std::lround((t + 20.0f) / 0.01f));
    }
  Frames f;
  const std::int64_t stamp = std::int64_t(frame) * 100'000'000;
  if (visibleFormat == PixelFormat::Rgb8) {
    f.visible = toImage(rgb, PixelFormat::Rgb8, stamp);
  } else if (visibleFormat == PixelFormat::Bgr8) {
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    f.visible = toImage(bgr, PixelFormat::Bgr8, stamp);
  } else if (visibleFormat == PixelFormat::Gray8) {
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    f.visible = toImage(grey, PixelFormat::Gray8, stamp);
  } else {  // RGGB mosaic
    cv::Mat raw(vh, vw, CV_8U);
    for (int y = 0; y < vh; ++y)
      for (int x = 0; x < vw; ++x) raw.at<std::uint8_t>(y, x) = rgb.at<cv::Vec3b>(y, x)[(y % 2) + (x % 2)];
    f.visible = toImage(raw, PixelFormat::BayerRggb8, stamp);
  }
  f.thermal = toImage(counts, PixelFormat::Gray16, stamp);
  return f;
}

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = cv::Mat()) {
  cv::Mat da, db;
  a.convertTo(da, CV_64F);
  b.convertTo(db, CV_64F);
  return cv::norm(da, db, cv::NORM_INF, mask);
}

// NaN pattern identical and finite values within tol.
void expectTemperatureClose(const cv::Mat& gpu, const cv::Mat& ref, double tol) {
  ASSERT_EQ(gpu.size(), ref.size());
  std::size_t nanMismatch = 0, valid = 0;
  double worst = 0;
  for (int i = 0; i < int(gpu.total()); ++i) {
    const float g = gpu.at<float>(i), r = ref.at<float>(i);
    if (std::isnan(g) != std::isnan(r)) {
      ++nanMismatch;
      continue;
    }
    if (std::isnan(g)) continue;
    ++valid;
    worst = std::max(worst, std::abs(double(g) - double(r)));
  }
  EXPECT_EQ(nanMismatch, 0u);
  EXPECT_LE(worst, tol);
  EXPECT_GT(valid, gpu.total() / 2);
}

// 255 where the value is NaN.
cv::Mat nanMask(const cv::Mat& m) {
  cv::Mat out(m.size(), CV_8U, cv::Scalar(0));
  for (int i = 0; i < int(m.total()); ++i) out.data[i] = std::isnan(m.at<float>(i)) ? 255 : 0;
  return out;
}

// Pixels whose GPU hot label differs from the reference's (CV_32S, 0 = none).
std::size_t labelMismatches(const std::vector<std::uint32_t>& gpu, const cv::Mat& ref) {
  std::size_t n = gpu.size() == ref.total() ? 0 : std::max(gpu.size(), ref.total());
  for (std::size_t i = 0; i < std::min(gpu.size(), ref.total()); ++i) n += int(gpu[i]) != ref.at<int>(int(i));
  return n;
}

// GPU regions and hot labels against the reference's up to renumbering: the labels must be a
// bijection between the two label sets over the hot pixels (no pixel labelled by one side only),
// and each pair of matched regions must agree in area, bounding box, centroid and temperatures.
void expectRegionsMatch(const std::vector<HotRegion>& gpu, const std::vector<std::uint32_t>& gpuLabels,
                        const reference::Regions& ref, double temperatureTol) {
  ASSERT_EQ(gpu.size(), ref.regions.size());
  ASSERT_EQ(gpuLabels.size(), ref.labels.total());
  std::map<std::uint32_t, int> toRef;
  std::map<int, std::uint32_t> toGpu;
  std::size_t conflicts = 0;
  for (std::size_t i = 0; i < gpuLabels.size(); ++i) {
    const std::uint32_t g = gpuLabels[i];
    const int r = ref.labels.at<int>(int(i));
    if (g == 0 && r == 0) continue;
    if (g == 0 || r == 0) {
      ++conflicts;
      continue;
    }
    conflicts += toRef.emplace(g, r).first->second != r;
    conflicts += toGpu.emplace(r, g).first->second != g;
  }
  EXPECT_EQ(conflicts, 0u) << "hot labels are no renumbering of the reference's";
  EXPECT_EQ(toRef.size(), gpu.size()) << "regions without pixels";
  for (const auto& [g, r] : toRef) {
    ASSERT_LE(g, gpu.size());
    ASSERT_LE(std::size_t(r), ref.regions.size());
    const HotRegion &a = gpu[g - 1], &b = ref.regions[std::size_t(r - 1)];
    SCOPED_TRACE("GPU region " + std::to_string(g) + " = reference region " + std::to_string(r));
    EXPECT_EQ(a.id, g);
    EXPECT_EQ(a.areaPx, b.areaPx);
    EXPECT_EQ(std::tie(a.x, a.y, a.w, a.h), std::tie(b.x, b.y, b.w, b.h));
    EXPECT_NEAR(a.cx, b.cx, 1e-9);
    EXPECT_NEAR(a.cy, b.cy, 1e-9);
    EXPECT_NEAR(a.maxC, b.maxC, temperatureTol);
    EXPECT_NEAR(a.meanC, b.meanC, temperatureTol);
  }
}

// The thermal-grid hot mask (1 hot / 0) as a 0/255 image, as reference::hotMask gives it.
cv::Mat thermalMaskImage(const std::vector<std::uint32_t>& hot, int w, int h) {
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  for (int i = 0; i < std::min(w * h, int(hot.size())); ++i) mask.data[i] = hot[std::size_t(i)] ? 255 : 0;
  return mask;
}

class ThermalFusionTest : public test::GpuTest {
 protected:
  static constexpr int vw = 320, vh = 256, tw = 160, th = 128;
  void run(ThermalFusion& fusion, const Frames& f, const Image* depth = nullptr) {
    Stream s(context());
    s.begin();
    fusion.record(s, f.visible, f.thermal, depth);
    s.run();
  }
};

TEST_F(ThermalFusionTest, VisibleDecodingMatchesCvtColor) {
  for (PixelFormat fmt : {PixelFormat::Rgb8, PixelFormat::Bgr8, PixelFormat::Gray8, PixelFormat::BayerRggb8}) {
    SCOPED_TRACE(encodingName(fmt));
    const Frames f = syntheticFrames(vw, vh, vw, vh, 0, fmt);
    Frames registered = f;
    registered.thermal = syntheticFrames(vw, vh, vw, vh, 0).thermal;
    ThermalFusion fusion(context(), vw, vh, vw, vh, testConfig());  // identity warp: decode only
    run(fusion, registered);
    const cv::Mat gpu = asMat(fusion.visibleUndistorted()), ref = reference::decodeVisible(f.visible);
    // OpenCV fills the outermost pixels of a demosaic differently; compare the interior there.
    const cv::Rect inner = fmt == PixelFormat::BayerRggb8 ? cv::Rect(1, 1, vw - 2, vh - 2) : cv::Rect(0, 0, vw, vh);
    EXPECT_LE(maxAbsDiff(gpu(inner), ref(inner)), 0.0);
    // Rows padded to an odd stride.
    Frames padded = registered;
    const std::size_t row = std::size_t(vw) * bytesPerPixel(fmt);
    padded.visible.stride = row + 3;
    padded.visible.data.assign(padded.visible.stride * std::size_t(vh), 0xa5);
    for (int y = 0; y < vh; ++y)
      std::copy_n(f.visible.data.begin() + std::ptrdiff_t(std::size_t(y) * f.visible.stride), row,
                  padded.visible.data.begin() + std::ptrdiff_t(std::size_t(y) * padded.visible.stride));
    ThermalFusion paddedFusion(context(), vw, vh, vw, vh, testConfig());
    run(paddedFusion, padded);
    EXPECT_LE(maxAbsDiff(asMat(paddedFusion.visibleUndistorted()), gpu), 0.0);
  }
  // A Bayer width that is no multiple of 4 takes the per-pixel path everywhere.
  const int w = vw - 2;
  const Frames f = syntheticFrames(w, vh, w, vh, 0, PixelFormat::BayerRggb8);
  Frames registered = f;
  registered.thermal = syntheticFrames(w, vh, w, vh, 0).thermal;
  ThermalFusion fusion(context(), w, vh, w, vh, testConfig());
  run(fusion, registered);
  const cv::Rect inner(1, 1, w - 2, vh - 2);
  EXPECT_LE(maxAbsDiff(asMat(fusion.visibleUndistorted())(inner), reference::decodeVisible(f.visible)(inner)), 0.0);
}

// rgb8 and bgr8 frames are registered from their raw bytes (3-byte texels) where the device has
// them: every product equals the decode path's bit for bit, with and without camera geometry,
// and rows with padding still take the decode pass.
TEST_F(ThermalFusionTest, RawRgb8FramesRegisterAsTheirDecodedImage) {
  if (!context().device().features.rgb8TexelBuffers) GTEST_SKIP() << "no R8G8B8_UINT texel buffers on this device";
  ContextOptions o = test::validatedOptions();
  o.disableRgb8Texels = true;
  Context decodeOnly(o);
  ASSERT_FALSE(decodeOnly.device().features.rgb8TexelBuffers);
  const FusionConfig c = testConfig();
  for (PixelFormat fmt : {PixelFormat::Rgb8, PixelFormat::Bgr8})
    for (bool geometric : {true, false}) {
      SCOPED_TRACE(std::string(encodingName(fmt)) + (geometric ? ", geometry" : ", registered"));
      const int t_w = geometric ? tw : vw, t_h = geometric ? th : vh;
      std::optional<FusionGeometry> g;
      if (geometric) g = testGeometry(vw, vh, tw, th);
      Frames f = syntheticFrames(vw, vh, t_w, t_h, 0, fmt);
      auto stages = [&](Context& ctx, ThermalFusion& fusion, const Frames& frames) {
        Stream s(ctx);
        s.begin();
        fusion.record(s, frames.visible, frames.thermal);
        s.run();
        std::vector<std::string> names;
        for (const auto& st : s.stageTimes()) names.push_back(st.name);
        return names;
      };
      ThermalFusion raw(context(), vw, vh, t_w, t_h, c, g), decoded(decodeOnly, vw, vh, t_w, t_h, c, g);
      const auto rawStages = stages(context(), raw, f), decodedStages = stages(decodeOnly, decoded, f);
      EXPECT_EQ(std::count(rawStages.begin(), rawStages.end(), "fusion_decode"), 0);
      EXPECT_EQ(std::count(decodedStages.begin(), decodedStages.end(), "fusion_decode"), 1);
      EXPECT_LE(maxAbsDiff(asMat(raw.visibleUndistorted()), asMat(decoded.visibleUndistorted())), 0.0);
      EXPECT_LE(maxAbsDiff(asMat(raw.fused()), asMat(decoded.fused())), 0.0);
      const cv::Mat tr = asMat(raw.temperature()), td = asMat(decoded.temperature());
      EXPECT_EQ(std::memcmp(tr.data, td.data, tr.total() * sizeof(float)), 0);
      EXPECT_EQ(raw.hotLabels(), decoded.hotLabels());
      EXPECT_THROW(raw.visibleDecodedGpu(), std::logic_error);
      EXPECT_NO_THROW(decoded.visibleDecodedGpu());
      // Padded rows: decoded again, the same image.
      Frames padded = f;
      const std::size_t row = std::size_t(vw) * 3;
      padded.visible.stride = row + 4;
      padded.visible.data.assign(padded.visible.stride * std::size_t(vh), 0x5a);
      for (int y = 0; y < vh; ++y)
        std::copy_n(f.visible.data.begin() + std::ptrdiff_t(std::size_t(y) * row), row,
                    padded.visible.data.begin() + std::ptrdiff_t(std::size_t(y) * padded.visible.stride));
      ThermalFusion paddedFusion(context(), vw, vh, t_w, t_h, c, g);
      const auto paddedStages = stages(context(), paddedFusion, padded);
      EXPECT_EQ(std::count(paddedStages.begin(), paddedStages.end(), "fusion_decode"), 1);
      EXPECT_LE(maxAbsDiff(asMat(paddedFusion.fused()), asMat(decoded.fused())), 0.0);
    }
}

TEST_F(ThermalFusionTest, RadiometricModelsMatchTheReference) {
  const Frames f = syntheticFrames(vw, vh, vw, vh, 0);
  FusionConfig c = testConfig();
  Radiometry planck;
  planck.model = RadiometricModel::Planck;
  planck.R1 = 16556.0;  // a typical LWIR camera's factory constants
  planck.R2 = 0.0126;
  planck.B = 1428.0;
  planck.F = 1.0;
  planck.O = -1000.0;  // keeps the synthetic counts (3800..6500) invertible
  planck.emissivity = 0.95;
  planck.reflectedC = 15.0;
  Radiometry identity;
  for (const Radiometry& r : {c.radiometry, planck, identity}) {
    c.radiometry = r;
    ThermalFusion fusion(context(), vw, vh, vw, vh, c);
    run(fusion, f);
    const cv::Mat expected = reference::radiometric(f.thermal, r);
    expectTemperatureClose(asMat(fusion.temperature()), expected, 1e-3);
  }
  // The linear model gives the synthetic temperatures back: 18..24 C plus the spots.
  c.radiometry = testConfig().radiometry;
  ThermalFusion fusion(context(), vw, vh, vw, vh, c);
  run(fusion, f);
  const ImageStats s = reference::imageStats(asMat(fusion.temperature()));
  EXPECT_NEAR(s.min, 18.0, 0.3);
  EXPECT_GT(s.max, 40.0);
}

TEST_F(ThermalFusionTest, RegistrationMatchesRemapAndUndistort) {
  const FusionGeometry g = testGeometry(vw, vh, tw, th);
  const FusionConfig c = testConfig();
  ThermalFusion fusion(context(), vw, vh, tw, th, c, g);
  const Frames f = syntheticFrames(vw, vh, tw, th, 0);
  run(fusion, f);
  const reference::Registered ref = reference::registerPair(reference::decodeVisible(f.visible),
                                                            reference::radiometric(f.thermal, c.radiometry), g,
                                                            c.sceneDepth);
  const cv::Mat rgb = asMat(fusion.visibleUndistorted());
  EXPECT_LE(maxAbsDiff(rgb, ref.rgb), 1.0);
  expectTemperatureClose(asMat(fusion.temperature()), ref.temperature, 1e-3);

  // cv::undistort itself (maps computed in double): the same image up to rare 1/32-pixel
  // rounding differences at strong edges.
  const cv::Matx33d K(g.visible.fx, 0, g.visible.cx, 0, g.visible.fy, g.visible.cy, 0, 0, 1);
  const cv::Vec<double, 5> D(g.visible.k1, g.visible.k2, g.visible.p1, g.visible.p2, g.visible.k3);
  cv::Mat undistorted, diff;
  cv::undistort(reference::decodeVisible(f.visible), undistorted, K, D);
  cv::absdiff(rgb, undistorted, diff);
  diff = diff.reshape(1);
  EXPECT_GE(double(cv::countNonZero(diff <= 1)) / double(diff.total()), 0.995);

  // A per-pixel depth image takes the place of the scene depth.
  cv::Mat depth(vh, vw, CV_32F);
  for (int y = 0; y < vh; ++y)
    for (int x = 0; x < vw; ++x) depth.at<float>(y, x) = 2.0f + 0.02f * float(x);
  depth.at<float>(5, 5) = NAN;  // no depth: no thermal value
  const Image depthImage = toImage(depth, PixelFormat::Float32);
  run(fusion, f, &depthImage);
  const reference::Registered withDepth = reference::registerPair(
      reference::decodeVisible(f.visible), reference::radiometric(f.thermal, c.radiometry), g, c.sceneDepth, &depth);
  const cv::Mat t = asMat(fusion.temperature());
  expectTemperatureClose(t, withDepth.temperature, 1e-3);
  EXPECT_TRUE(std::isnan(t.at<float>(5, 5)));
}

TEST_F(ThermalFusionTest, OddSizesMatchTheReference) {
  // Sizes that are no multiple of 4: the four-pixel kernels' last quad is partly padding and
  // quads run across rows; rows of 16-bit counts take the per-pixel radiometric path.
  const int w = 98, h = 75, tw2 = 49, th2 = 37;
  const FusionConfig c = testConfig();
  const FusionGeometry g = testGeometry(w, h, tw2, th2);
  ThermalFusion fusion(context(), w, h, tw2, th2, c, g);
  const Frames f = syntheticFrames(w, h, tw2, th2, 0);
  run(fusion, f);
  const reference::Registered ref = reference::registerPair(reference::decodeVisible(f.visible),
                                                            reference::radiometric(f.thermal, c.radiometry), g,
                                                            c.sceneDepth);
  EXPECT_LE(maxAbsDiff(asMat(fusion.visibleUndistorted()), ref.rgb), 1.0);
  const cv::Mat temperature = asMat(fusion.temperature());
  expectTemperatureClose(temperature, ref.temperature, 1e-3);
  const FusionThreshold t = fusion.threshold();
  EXPECT_EQ(t.tMin, reference::histogramQuantile(temperature, c.pLow));
  EXPECT_EQ(t.tMax, reference::histogramQuantile(temperature, c.pHigh));
  cv::Mat smoothed;
  reference::smooth(reference::normalise(temperature, t.tMin, t.tMax), temperature, smoothed, c.alpha, true);
  EXPECT_LE(maxAbsDiff(asMat(fusion.normalised()), smoothed), 1e-6);
  const cv::Mat mask = asMat(fusion.hotMask());
  EXPECT_EQ(cv::countNonZero(mask != reference::hotMask(smoothed, temperature, t.tAdaptiveSmoothed)), 0);
  EXPECT_GT(cv::countNonZero(mask), 20);
  // Hot labels across the padded last quad and quads that run across rows: cv's raster numbering.
  const reference::Regions refRegions = reference::hotRegions(mask, temperature, int(c.minRegionArea));
  EXPECT_GE(refRegions.regions.size(), 2u);
  EXPECT_EQ(labelMismatches(fusion.hotLabels(), refRegions.labels), 0u);
  // Mapping mode on the odd thermal grid (its last quad is padding for the histogram).
  FusionConfig mapping = c;
  mapping.visibleGridProducts = false;
  ThermalFusion lean(context(), w, h, tw2, th2, mapping, g);
  run(lean, f);
  const cv::Mat thermalC = reference::radiometric(f.thermal, c.radiometry);
  const reference::ThresholdInputs in = reference::thresholdInputs(thermalC, c);
  EXPECT_NEAR(lean.threshold().mu, in.mu, 1e-3);  // the per-pixel path's partials
  EXPECT_NEAR(lean.threshold().sigma, in.sigma, 1e-3);
  EXPECT_NEAR(lean.threshold().tMin, in.tMin, 1e-3);
  EXPECT_NEAR(lean.threshold().tMax, in.tMax, 1e-3);
  EXPECT_EQ(lean.threshold().validPixels, std::uint32_t(tw2 * th2));
  // Its thermal-grid mask, the padded last quad included, as the reference has it with its threshold.
  const FusionThreshold lt = lean.threshold();
  const cv::Mat leanMask = thermalMaskImage(lean.thermalHotMask(), tw2, th2);
  const cv::Mat refLeanMask =
      reference::hotMask(reference::normalise(thermalC, lt.tMin, lt.tMax), thermalC, lt.tAdaptiveSmoothed);
  EXPECT_EQ(cv::countNonZero(leanMask != refLeanMask), 0);
  EXPECT_GT(cv::countNonZero(leanMask), 5);
}

TEST_F(ThermalFusionTest, ThresholdStatisticsAndPercentiles) {
  const FusionConfig c = testConfig();
  ThermalFusion fusion(context(), vw, vh, tw, th, c, testGeometry(vw, vh, tw, th));
  run(fusion, syntheticFrames(vw, vh, tw, th, 0));
  const FusionThreshold t = fusion.threshold();
  const cv::Mat temperature = asMat(fusion.temperature());
  const ImageStats s = reference::imageStats(temperature);
  EXPECT_EQ(t.validPixels, s.count);
  EXPECT_NEAR(double(t.mu), s.mean, 1e-5 * std::abs(s.mean));
  EXPECT_NEAR(double(t.sigma), s.stddev, 1e-5 * s.stddev + 1e-6);
  EXPECT_EQ(t.tMin, reference::histogramQuantile(temperature, c.pLow));
  EXPECT_EQ(t.tMax, reference::histogramQuantile(temperature, c.pHigh));
  // Within one histogram bin of the exact percentiles.
  std::vector<float> values;
  for (int i = 0; i < int(temperature.total()); ++i)
    if (!std::isnan(temperature.at<float>(i))) values.push_back(temperature.at<float>(i));
  std::sort(values.begin(), values.end());
  const double bin = (double(s.max) - double(s.min)) / 1024.0;
  EXPECT_NEAR(double(t.tMin), double(values[std::size_t(std::ceil(double(c.pLow) * double(values.size()))) - 1]), bin);
  EXPECT_NEAR(double(t.tMax), double(values[std::size_t(std::ceil(double(c.pHigh) * double(values.size()))) - 1]), bin);
  const float expected = reference::adaptiveThreshold({t.mu, t.sigma, t.tMin, t.tMax}, c.k);
  EXPECT_FLOAT_EQ(t.tAdaptive, expected);
  EXPECT_TRUE(t.reset);
  EXPECT_FLOAT_EQ(t.tAdaptiveSmoothed, t.tAdaptive);  // the first frame starts the smoothing
  EXPECT_GT(t.tAdaptive, 0.0f);
  EXPECT_LT(t.tAdaptive, 1.0f);
}

// The histogram's two kernels (per-invocation shared rows on CPU devices, shared atomics
// elsewhere) count alike: the percentiles at eight levels equal the reference's. The shared
// atomics run on every device (forced off the shared rows); the shared rows only where the
// default context has them (DeviceFeatures::privateSharedRows: CPU devices). The property
// "histogram_kernels" says which ran.
TEST_F(ThermalFusionTest, HistogramKernelsGiveTheReferencePercentiles) {
  ContextOptions o = test::validatedOptions();
  o.disablePrivateSharedRows = true;
  Context atomics(o);
  ASSERT_FALSE(atomics.device().features.privateSharedRows);
  std::vector<std::pair<Context*, std::string>> kernels = {{&atomics, "shared atomics"}};
  if (context().device().features.privateSharedRows) kernels.emplace_back(&context(), "private shared rows");
  std::string covered;
  for (const auto& kernel : kernels) covered += (covered.empty() ? "" : ", ") + kernel.second;
  RecordProperty("histogram_kernels", covered);
  const Frames f = syntheticFrames(vw, vh, tw, th, 0);
  for (const auto& [lo, hi] : {std::pair{0.01f, 0.99f}, {0.1f, 0.9f}, {0.3f, 0.7f}, {0.45f, 0.55f}})
    for (const auto& [ctx, kernelName] : kernels) {
      SCOPED_TRACE(std::to_string(lo) + ", " + kernelName + " (covered: " + covered + ")");
      FusionConfig c = testConfig();
      c.pLow = lo;
      c.pHigh = hi;
      ThermalFusion fusion(*ctx, vw, vh, tw, th, c, testGeometry(vw, vh, tw, th));
      Stream s(*ctx);
      s.begin();
      fusion.record(s, f.visible, f.thermal);
      s.run();
      const cv::Mat temperature = asMat(fusion.temperature());
      EXPECT_EQ(fusion.threshold().tMin, reference::histogramQuantile(temperature, lo));
      EXPECT_EQ(fusion.threshold().tMax, reference::histogramQuantile(temperature, hi));
    }
  test::expectNoValidationMessages(atomics);
}

TEST_F(ThermalFusionTest, ThermalGridProductsMatchTheReference) {
  // The mapper samples temperature and the hot mask through the thermal camera itself.
  const FusionConfig c = testConfig();
  const FusionGeometry g = testGeometry(vw, vh, tw, th);
  ThermalFusion fusion(context(), vw, vh, tw, th, c, g);
  for (int frame = 0; frame < 3; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const Frames f = syntheticFrames(vw, vh, tw, th, frame);
    run(fusion, f);
    const cv::Mat thermalC = asMat(fusion.thermalTemperature());
    ASSERT_EQ(thermalC.cols, tw);
    ASSERT_EQ(thermalC.rows, th);
    expectTemperatureClose(thermalC, reference::radiometric(f.thermal, c.radiometry), 1e-3);
    const FusionThreshold t = fusion.threshold();
    const cv::Mat refMask = reference::hotMask(reference::normalise(thermalC, t.tMin, t.tMax), thermalC, t.tAdaptiveSmoothed);
    const std::vector<std::uint32_t> hot = fusion.thermalHotMask();
    ASSERT_EQ(hot.size(), std::size_t(tw) * th);
    cv::Mat mask(th, tw, CV_8U);
    for (int i = 0; i < tw * th; ++i) mask.data[i] = hot[std::size_t(i)] ? 255 : 0;
    EXPECT_EQ(cv::countNonZero(mask != refMask), 0);
    EXPECT_GT(cv::countNonZero(mask), 50);
    EXPECT_LT(cv::countNonZero(mask), tw * th / 2);
  }
  // Without the blend (the mapper's setting) the thermal-grid products are the same, one stage less.
  FusionConfig noBlend = c;
  noBlend.blend = false;
  ThermalFusion lean(context(), vw, vh, tw, th, noBlend, g);
  Stream s(context());
  for (int frame = 0; frame < 3; ++frame) {
    s.begin();
    lean.record(s, syntheticFrames(vw, vh, tw, th, frame).visible, syntheticFrames(vw, vh, tw, th, frame).thermal);
    s.run();
  }
  EXPECT_EQ(lean.thermalHotMask(), fusion.thermalHotMask());
  EXPECT_EQ(cv::countNonZero(asMat(lean.thermalTemperature()) != asMat(fusion.thermalTemperature())), 0);
  for (const auto& st : s.stageTimes()) EXPECT_NE(st.name, "fusion_blend");
  // The decode pass runs only where the rgb8 frame cannot be registered from its raw bytes.
  EXPECT_EQ(s.stageTimes().size(), context().device().features.rgb8TexelBuffers ? 8u : 9u);
}

// A thermal frame without its visible partner (the mapper's thermal-only frames): the same
// radiometric conversion as in a pair, against the CPU reference, and the temporal state as the
// last pair left it.
TEST_F(ThermalFusionTest, AThermalFrameAloneIsConvertedByTheRadiometricKernel) {
  FusionConfig c = testConfig();
  c.visibleGridProducts = false;
  c.radiometry.model = RadiometricModel::Linear;
  c.radiometry.gain = 0.04;
  c.radiometry.offset = -273.15;
  ThermalFusion fusion(context(), vw, vh, tw, th, c, testGeometry(vw, vh, tw, th));
  Stream s(context());
  const Frames first = syntheticFrames(vw, vh, tw, th, 0), second = syntheticFrames(vw, vh, tw, th, 3);
  s.begin();
  fusion.record(s, first.visible, first.thermal);
  s.run();
  const FusionThreshold afterPair = fusion.threshold();
  s.begin();
  fusion.recordThermal(s, second.thermal);
  s.run();
  expectTemperatureClose(asMat(fusion.thermalTemperature()), reference::radiometric(second.thermal, c.radiometry), 1e-3);
  EXPECT_EQ(fusion.threshold().tAdaptiveSmoothed, afterPair.tAdaptiveSmoothed);
  Image wrong = second.thermal;
  wrong.width /= 2;
  EXPECT_THROW(fusion.recordThermal(s, wrong), InputError);
}

TEST_F(ThermalFusionTest, MappingModeThresholdComesFromTheThermalGrid) {
  // The mapper's mode: no visible-grid products; mu, sigma and the percentiles over the thermal
  // grid. Compared with the CPU reference run on the thermal grid, frame after frame (smoothing).
  FusionConfig c = testConfig();
  c.visibleGridProducts = false;
  c.radiometry.model = RadiometricModel::Planck;  // so that a count can be invalid (NaN)
  c.radiometry.R1 = 16556.0;
  c.radiometry.R2 = 0.0126;
  c.radiometry.B = 1428.0;
  c.radiometry.F = 1.0;
  c.radiometry.O = -1000.0;
  const FusionGeometry g = testGeometry(vw, vh, tw, th);
  ThermalFusion fusion(context(), vw, vh, tw, th, c, g);
  Stream s(context());
  float refSmoothed = 0;
  for (int frame = 0; frame < 4; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    Frames f = syntheticFrames(vw, vh, tw, th, frame);
    const bool badColumn = frame == 2;  // counts the Planck model cannot invert: skipped
    if (badColumn)
      for (int y = 0; y < th; ++y) f.thermal.row<std::uint16_t>(y)[7] = 0;
    s.begin();
    fusion.record(s, f.visible, f.thermal);
    s.run();
    const cv::Mat thermalC = reference::radiometric(f.thermal, c.radiometry);
    expectTemperatureClose(asMat(fusion.thermalTemperature()), thermalC, 1e-3);
    const reference::ThresholdInputs in = reference::thresholdInputs(thermalC, c);
    const float ta = reference::adaptiveThreshold(in, c.k);
    refSmoothed = frame == 0 ? ta : c.alpha * ta + (1.0f - c.alpha) * refSmoothed;
    const FusionThreshold t = fusion.threshold();
    EXPECT_EQ(t.validPixels, std::uint32_t(tw * th - (badColumn ? th : 0)));
    EXPECT_NEAR(t.mu, in.mu, 1e-3);
    EXPECT_NEAR(t.sigma, in.sigma, 1e-3);
    EXPECT_NEAR(t.tMin, in.tMin, 1e-3);
    EXPECT_NEAR(t.tMax, in.tMax, 1e-3);
    EXPECT_NEAR(t.tAdaptive, ta, 1e-5);
    EXPECT_NEAR(t.tAdaptiveSmoothed, refSmoothed, 1e-5);
    EXPECT_EQ(t.reset, frame == 0);
    EXPECT_GT(t.tAdaptive, 0.0f);
    EXPECT_LT(t.tAdaptive, 1.0f);
    // The thermal-grid mask against the reference with the GPU's threshold (exact) ...
    const cv::Mat norm = reference::normalise(thermalC, t.tMin, t.tMax);
    const cv::Mat refMask = reference::hotMask(norm, thermalC, t.tAdaptiveSmoothed);
    const std::vector<std::uint32_t> hot = fusion.thermalHotMask();
    ASSERT_EQ(hot.size(), std::size_t(tw) * th);
    cv::Mat mask(th, tw, CV_8U);
    for (int i = 0; i < tw * th; ++i) mask.data[i] = hot[std::size_t(i)] ? 255 : 0;
    EXPECT_EQ(cv::countNonZero(mask != refMask), 0);
    EXPECT_GT(cv::countNonZero(mask), 100);
    // ... and with the reference's own threshold (float vs double statistics may flip a pixel
    // lying exactly at it).
    const cv::Mat ownMask = reference::hotMask(reference::normalise(thermalC, in.tMin, in.tMax), thermalC, refSmoothed);
    EXPECT_LE(cv::countNonZero(mask != ownMask), 2);
  }
  // Only the thermal-grid stages ran; the visible-grid products are a clear error.
  std::vector<std::string> names;
  for (const auto& st : s.stageTimes()) names.push_back(st.name);
  EXPECT_EQ(names, (std::vector<std::string>{"fusion_radiometric", "image_stats", "fusion_threshold",
                                             "fusion_thermal_mask"}));
  EXPECT_THROW(fusion.temperature(), std::logic_error);
  EXPECT_THROW(fusion.regions(), std::logic_error);
  EXPECT_THROW(fusion.temperatureGpu(), std::logic_error);
  EXPECT_THROW(fusion.visibleUndistorted(), std::logic_error);
  EXPECT_THROW(fusion.visibleDecodedGpu(), std::logic_error);  // the colouriser samples the raw frame
  EXPECT_GE(fusion.visibleRawGpu().bytes(), fusion.visibleRawStride() * std::size_t(vh));
  const Image depth(vw, vh, PixelFormat::Float32);
  s.begin();
  const Frames f = syntheticFrames(vw, vh, tw, th, 5);
  EXPECT_THROW(fusion.record(s, f.visible, f.thermal, &depth), InputError);
  s.run();
}

TEST_F(ThermalFusionTest, SmoothingMaskRegionsAndBlendStageByStage) {
  const FusionConfig c = testConfig();
  const FusionGeometry g = testGeometry(vw, vh, tw, th);
  ThermalFusion fusion(context(), vw, vh, tw, th, c, g);
  cv::Mat smoothed;
  float thresholdSmoothed = 0;
  std::uint32_t smallestArea = ~0u;
  for (int frame = 0; frame < 5; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    run(fusion, syntheticFrames(vw, vh, tw, th, frame));
    const FusionThreshold t = fusion.threshold();
    const cv::Mat temperature = asMat(fusion.temperature());
    // Stage 4: the GPU's threshold values drive the reference, so each stage is judged alone.
    const bool reset = frame == 0;
    EXPECT_EQ(t.reset, reset);
    const float expectedSmooth = reset ? t.tAdaptive : c.alpha * t.tAdaptive + (1 - c.alpha) * thresholdSmoothed;
    EXPECT_NEAR(t.tAdaptiveSmoothed, expectedSmooth, 1e-6);
    thresholdSmoothed = t.tAdaptiveSmoothed;
    reference::smooth(reference::normalise(temperature, t.tMin, t.tMax), temperature, smoothed, c.alpha, reset);
    const cv::Mat gpuSmoothed = asMat(fusion.normalised());
    EXPECT_LE(maxAbsDiff(gpuSmoothed, smoothed), 1e-6);
    smoothed = gpuSmoothed;  // continue from the GPU state
    const cv::Mat mask = asMat(fusion.hotMask());
    const cv::Mat refMask = reference::hotMask(gpuSmoothed, temperature, t.tAdaptiveSmoothed);
    EXPECT_EQ(cv::countNonZero(mask != refMask), 0);
    EXPECT_GT(cv::countNonZero(mask), 100);

    // Stage 5: regions as cv::connectedComponentsWithStats numbers them (raster order).
    const reference::Regions ref = reference::hotRegions(mask, temperature, int(c.minRegionArea));
    const auto regions = fusion.regions();
    ASSERT_EQ(regions.size(), ref.regions.size());
    EXPECT_EQ(t.regions, regions.size());
    EXPECT_GE(regions.size(), 3u);  // the three planted spots
    for (std::size_t i = 0; i < regions.size(); ++i) {
      const HotRegion &a = regions[i], &b = ref.regions[i];
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.areaPx, b.areaPx);
      EXPECT_EQ(std::tie(a.x, a.y, a.w, a.h), std::tie(b.x, b.y, b.w, b.h));
      EXPECT_NEAR(a.cx, b.cx, 1e-9);
      EXPECT_NEAR(a.cy, b.cy, 1e-9);
      EXPECT_EQ(a.maxC, b.maxC);
      EXPECT_NEAR(a.meanC, b.meanC, 1e-3);
    }
    const auto labels = fusion.hotLabels();
    std::size_t labelMismatch = 0;
    for (std::size_t i = 0; i < labels.size(); ++i) labelMismatch += int(labels[i]) != ref.labels.at<int>(int(i));
    EXPECT_EQ(labelMismatch, 0u);

    // Stage 6: colour map and blend. The mask pass blends every pixel as outside the regions and
    // the blend pass corrects the kept regions' hot pixels: hot pixels of dropped components
    // (below the minimum area) must keep w_base.
    const cv::Mat fused = reference::blend(asMat(fusion.visibleUndistorted()), gpuSmoothed, temperature, ref.labels, c);
    EXPECT_LE(maxAbsDiff(asMat(fusion.fused()), fused), 1.0);
    for (const HotRegion& r : regions) smallestArea = std::min(smallestArea, r.areaPx);
  }
  // The same frame with a minimum area that drops the smallest component (its hot pixels keep
  // w_base), and with a global weight: fused and hot labels as the reference has them.
  FusionConfig dropping = c;
  dropping.minRegionArea = smallestArea + 1;
  FusionConfig global = dropping;
  global.perPixelWeight = false;
  const Frames f = syntheticFrames(vw, vh, tw, th, 0);
  for (const FusionConfig& variant : {dropping, global}) {
    SCOPED_TRACE(variant.perPixelWeight ? "per-pixel weights" : "global weight");
    ThermalFusion one(context(), vw, vh, tw, th, variant, g);
    run(one, f);
    const cv::Mat temperature = asMat(one.temperature()), mask = asMat(one.hotMask());
    const reference::Regions ref = reference::hotRegions(mask, temperature, int(variant.minRegionArea));
    EXPECT_GT(cv::countNonZero(mask & (ref.labels == 0)), 0) << "a hot component below the minimum area";
    EXPECT_GT(cv::countNonZero(ref.labels), 100);
    const cv::Mat fused = reference::blend(asMat(one.visibleUndistorted()), asMat(one.normalised()), temperature,
                                           ref.labels, variant);
    EXPECT_LE(maxAbsDiff(asMat(one.fused()), fused), 1.0);
    const auto labels = one.hotLabels();
    std::size_t labelMismatch = 0;
    for (std::size_t k = 0; k < labels.size(); ++k) labelMismatch += int(labels[k]) != ref.labels.at<int>(int(k));
    EXPECT_EQ(labelMismatch, 0u);
  }
}

TEST_F(ThermalFusionTest, WholeChainOverTwentyFramesAtThePapersSizes) {
  const int W = 1280, H = 1024, TW = 640, TH = 512;
  const FusionConfig c = testConfig();
  const FusionGeometry g = testGeometry(W, H, TW, TH);
  ThermalFusion fusion(context(), W, H, TW, TH, c, g);
  reference::FusionChain chain(c, g);
  Stream s(context());
  for (int frame = 0; frame < 20; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const Frames f = syntheticFrames(W, H, TW, TH, frame);
    s.begin();
    fusion.record(s, f.visible, f.thermal);
    s.run();
    const auto ref = chain.step(f.visible, f.thermal, frame == 0);
    const FusionThreshold t = fusion.threshold();
    expectTemperatureClose(asMat(fusion.temperature()), ref.registered.temperature, 1e-3);
    EXPECT_NEAR(t.mu, ref.inputs.mu, 1e-5 * std::abs(ref.inputs.mu));
    EXPECT_NEAR(t.tAdaptiveSmoothed, ref.tAdaptiveSmoothed, 1e-5);
    EXPECT_NEAR(t.tMin, ref.inputs.tMin, 1e-3);
    EXPECT_NEAR(t.tMax, ref.inputs.tMax, 1e-3);
    // The normalised, smoothed image: the same float operations on temperatures that agree to a
    // few ulp (lavapipe: 6e-8 apart at most).
    EXPECT_LE(maxAbsDiff(asMat(fusion.normalised()), ref.smoothed), 1e-6);
    // Thresholds from float (GPU) and double (OpenCV) statistics differ in the last bits (1.2e-7
    // seen on lavapipe, more where a GPU sums in another order), which may flip a pixel whose
    // smoothed value lies at the threshold: at most one in ten thousand, each within 1e-6 of it.
    const cv::Mat mask = asMat(fusion.hotMask());
    const cv::Mat mismatch = mask != ref.mask;
    const int mismatches = cv::countNonZero(mismatch);
    EXPECT_LE(mismatches, int(mask.total() / 10000));
    double worstTie = 0;
    for (int i = 0; i < int(mismatch.total()); ++i)
      if (mismatch.data[i])
        worstTie = std::max(worstTie, std::abs(double(ref.smoothed.at<float>(i)) - double(ref.tAdaptiveSmoothed)));
    EXPECT_LE(worstTie, 1e-6);
    // Hot labels up to renumbering and every region's statistics: against the reference's own
    // regions where the masks agree (every frame on lavapipe), else against the reference's
    // labelling of the GPU's mask, so that a tie pixel cannot hide a labelling error.
    const reference::Regions expected =
        mismatches == 0 ? ref.regions
                        : reference::hotRegions(mask, ref.registered.temperature, int(c.minRegionArea));
    EXPECT_GE(expected.regions.size(), 3u);
    expectRegionsMatch(fusion.regions(), fusion.hotLabels(), expected, 1e-3);
    cv::Mat diff;
    cv::absdiff(asMat(fusion.fused()), ref.fused, diff);
    EXPECT_GE(double(cv::countNonZero(diff.reshape(1) <= 1)) / double(diff.total() * 3), 0.9999);
  }
  const auto times = s.stageTimes();
  // One timed stage per step of the chain (the thermal-grid mask last); the rgb8 frame is decoded
  // in a pass of its own only where it cannot be registered from its raw bytes.
  EXPECT_EQ(times.size(), context().device().features.rgb8TexelBuffers ? 9u : 10u);
}

TEST_F(ThermalFusionTest, RealPairsAgreeWithTheReference) {
  const std::filesystem::path dir = test::sharedData("thermal_visible_pairs");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  FusionConfig c = testConfig();
  c.radiometry = Radiometry{};  // display values: identity
  c.minRegionArea = 50;
  int pairs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "ir")) {
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    const cv::Mat ir = cv::imread((dir / "ir" / name).string(), cv::IMREAD_GRAYSCALE);
    cv::Mat vi = cv::imread((dir / "vi" / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(ir.empty());
    ASSERT_FALSE(vi.empty());
    cv::cvtColor(vi, vi, cv::COLOR_BGR2RGB);
    const Image visible = toImage(vi, PixelFormat::Rgb8), thermal = toImage(ir, PixelFormat::Gray8);
    ThermalFusion fusion(context(), vi.cols, vi.rows, ir.cols, ir.rows, c);
    run(fusion, {visible, thermal});
    reference::FusionChain chain(c, std::nullopt);
    const auto ref = chain.step(visible, thermal, true);
    EXPECT_LE(maxAbsDiff(asMat(fusion.temperature()), ref.registered.temperature), 0.0);
    // The same temperatures: the same histogram, so the same percentiles bit for bit.
    const FusionThreshold t = fusion.threshold();
    EXPECT_EQ(t.validPixels, std::uint32_t(ir.total()));
    EXPECT_NEAR(t.mu, ref.inputs.mu, 1e-5 * std::abs(ref.inputs.mu));
    EXPECT_NEAR(t.sigma, ref.inputs.sigma, 1e-5 * ref.inputs.sigma);
    EXPECT_EQ(t.tMin, ref.inputs.tMin);
    EXPECT_EQ(t.tMax, ref.inputs.tMax);
    EXPECT_NEAR(t.tAdaptive, ref.tAdaptive, 1e-5);
    EXPECT_NEAR(t.tAdaptiveSmoothed, ref.tAdaptiveSmoothed, 1e-5);
    EXPECT_LE(maxAbsDiff(asMat(fusion.normalised()), ref.smoothed), 1e-6);
    // Display values are whole numbers: a pixel at the threshold is a tie of float vs double
    // statistics (as in the 20-frame chain), each within 1e-6 of it.
    const cv::Mat mask = asMat(fusion.hotMask());
    const cv::Mat mismatch = mask != ref.mask;
    const int mismatches = cv::countNonZero(mismatch);
    EXPECT_LE(mismatches, int(mask.total() / 10000));
    for (int i = 0; i < int(mismatch.total()); ++i)
      if (mismatch.data[i]) {
        EXPECT_LE(std::abs(double(ref.smoothed.at<float>(i)) - double(ref.tAdaptiveSmoothed)), 1e-6) << "pixel " << i;
      }
    const reference::Regions expected =
        mismatches == 0 ? ref.regions : reference::hotRegions(mask, ref.registered.temperature, int(c.minRegionArea));
    const auto regions = fusion.regions();
    if (!ref.regions.regions.empty()) {
      EXPECT_FALSE(regions.empty()) << "the reference finds hot regions";
    }
    expectRegionsMatch(regions, fusion.hotLabels(), expected, 1e-3);
    EXPECT_LE(maxAbsDiff(asMat(fusion.fused()), ref.fused), 1.0);
    std::ostringstream line;
    line << std::fixed << std::setprecision(2) << "mu " << t.mu << " sigma " << t.sigma << " T_min " << t.tMin
         << " T_max " << t.tMax << " T_adaptive " << std::setprecision(3) << t.tAdaptive << ", " << regions.size()
         << " hot regions:";
    for (const HotRegion& r : regions)
      line << std::setprecision(0) << " [#" << r.id << " " << r.areaPx << " px, bbox " << r.x << "," << r.y << " "
           << r.w << "x" << r.h << ", centroid (" << r.cx << ", " << r.cy << "), max " << r.maxC << ", mean "
           << std::setprecision(1) << r.meanC << "]";
    std::cout << name << ": " << line.str() << "\n";
    RecordProperty(name, line.str());
    ++pairs;
  }
  EXPECT_EQ(pairs, 5);
}

TEST_F(ThermalFusionTest, SmoothingRestartsAfterAGapAndOnRequest) {
  FusionConfig c = testConfig();
  c.resetGapNs = 500'000'000;
  ThermalFusion fusion(context(), vw, vh, vw, vh, c);
  Frames f = syntheticFrames(vw, vh, vw, vh, 0);
  run(fusion, f);
  EXPECT_TRUE(fusion.threshold().reset);
  f.visible.stamp = f.thermal.stamp = 100'000'000;
  run(fusion, f);
  EXPECT_FALSE(fusion.threshold().reset);
  f.visible.stamp = f.thermal.stamp = 900'000'000;  // 0.8 s later
  run(fusion, f);
  EXPECT_TRUE(fusion.threshold().reset);
  f.visible.stamp = f.thermal.stamp = 1'000'000'000;
  fusion.requestReset();
  run(fusion, f);
  EXPECT_TRUE(fusion.threshold().reset);
  f.visible.stamp = f.thermal.stamp = 500'000'000;  // backwards
  run(fusion, f);
  EXPECT_TRUE(fusion.threshold().reset);
}

bool hasNaN(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return !cv::checkRange(d, true, nullptr, -1e300, 1e300);
}

TEST_F(ThermalFusionTest, DegenerateFramesGiveDefinedOutputs) {
  FusionConfig c = testConfig();
  // A thermal frame of one value: sigma = 0, T_max = T_min: no hot pixels, no NaN.
  Frames f = syntheticFrames(vw, vh, vw, vh, 0);
  std::fill(f.thermal.data.begin(), f.thermal.data.end(), std::uint8_t(0x10));
  {
    ThermalFusion fusion(context(), vw, vh, vw, vh, c);
    run(fusion, f);
    const FusionThreshold t = fusion.threshold();
    EXPECT_EQ(t.sigma, 0.0f);
    EXPECT_EQ(t.tMin, t.tMax);
    EXPECT_EQ(t.tAdaptive, 0.0f);
    EXPECT_EQ(cv::countNonZero(asMat(fusion.hotMask())), 0);
    EXPECT_TRUE(fusion.regions().empty());
    EXPECT_FALSE(hasNaN(asMat(fusion.normalised())));
    EXPECT_FALSE(hasNaN(asMat(fusion.fused())));
  }
  // A fixed T_min >= T_max is a config error naming the field (BadInputIsAClearError).
  // Counts the Planck model cannot invert become NaN temperatures: they are invalid pixels and
  // no NaN reaches the statistics, the mask, the normalised image or the fused image.
  c = testConfig();
  c.radiometry.model = RadiometricModel::Planck;
  c.radiometry.R1 = 16556.0;
  c.radiometry.R2 = 0.0126;
  c.radiometry.B = 1428.0;
  c.radiometry.F = 1.0;
  c.radiometry.O = -1000.0;
  Frames bad = syntheticFrames(vw, vh, vw, vh, 0);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < vw; ++x) bad.thermal.row<std::uint16_t>(y)[x] = 0;  // S + O < 0
  ThermalFusion fusion(context(), vw, vh, vw, vh, c);
  run(fusion, bad);
  const cv::Mat t = asMat(fusion.temperature());
  EXPECT_TRUE(std::isnan(t.at<float>(0, 0)));
  const FusionThreshold thr = fusion.threshold();
  EXPECT_EQ(thr.validPixels, std::uint32_t(vw * (vh - 40)));
  EXPECT_TRUE(std::isfinite(thr.mu) && std::isfinite(thr.sigma) && std::isfinite(thr.tAdaptive));
  EXPECT_FALSE(hasNaN(asMat(fusion.normalised())));
  EXPECT_FALSE(hasNaN(asMat(fusion.fused())));
  EXPECT_EQ(asMat(fusion.hotMask()).at<std::uint8_t>(0, 0), 0);
}

// Region temperature sums are exact over the whole valid range: a 600000 C spot (one 16-pixel run
// of it holds 9.6e9 mK, beyond 32 bits) has the reference's mean, and its maximum is no lower.
TEST_F(ThermalFusionTest, RegionMeanIsExactForExtremeTemperatures) {
  FusionConfig c = testConfig();
  c.radiometry.gain = 10.0;       // 10 K per count
  c.radiometry.offset = -1000.0;  // count 100 = 0 C, count 60100 = 600000 C
  cv::Mat counts(vh, vw, CV_16U);
  for (int y = 0; y < vh; ++y)
    for (int x = 0; x < vw; ++x) counts.at<std::uint16_t>(y, x) = std::uint16_t(102 + (x * 3 + y) % 5);  // 20..60 C
  for (int y = 100; y < 140; ++y)
    for (int x = 150; x < 190; ++x) counts.at<std::uint16_t>(y, x) = std::uint16_t(60100 + (x + 2 * y) % 9);
  Frames f = syntheticFrames(vw, vh, vw, vh, 0);
  f.thermal = toImage(counts, PixelFormat::Gray16);
  ThermalFusion fusion(context(), vw, vh, vw, vh, c);
  run(fusion, f);
  const cv::Mat temperature = asMat(fusion.temperature());
  const cv::Mat expectedT = reference::radiometric(f.thermal, c.radiometry);
  expectTemperatureClose(temperature, expectedT, 0.125);  // two float ulp at 6e5 (an FMA or not)
  EXPECT_EQ(fusion.threshold().validPixels, std::uint32_t(vw * vh));
  const cv::Mat mask = asMat(fusion.hotMask());
  const reference::Regions ref = reference::hotRegions(mask, expectedT, int(c.minRegionArea));
  const auto regions = fusion.regions();
  ASSERT_EQ(regions.size(), 1u);
  ASSERT_EQ(ref.regions.size(), 1u);
  EXPECT_EQ(regions[0].areaPx, 40u * 40u);
  EXPECT_NEAR(double(regions[0].meanC), double(ref.regions[0].meanC), 1e-3 * std::abs(double(ref.regions[0].meanC)));
  EXPECT_GT(regions[0].meanC, 600000.0f);
  EXPECT_EQ(regions[0].maxC, ref.regions[0].maxC);
  EXPECT_GE(regions[0].maxC, regions[0].meanC);
}

// Temperatures below absolute zero (a linear mapping with a wrong offset) are invalid pixels,
// like a count the Planck model cannot invert: counted out of valid_pixels, NaN in the temperature
// images, never hot, no NaN in the other products. Identity's display units all stay valid.
TEST_F(ThermalFusionTest, TemperaturesBelowAbsoluteZeroAreInvalid) {
  FusionConfig c = testConfig();
  c.radiometry.offset = -300.0;  // count 0 = -300 C; the synthetic counts 3800..6500: -262..-235 C
  Frames f = syntheticFrames(vw, vh, vw, vh, 0);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < vw; ++x) f.thermal.row<std::uint16_t>(y)[x] = std::uint16_t(x % 2 ? 0 : 2684);  // -300, -273.16 C
  ThermalFusion fusion(context(), vw, vh, vw, vh, c);
  run(fusion, f);
  const cv::Mat expectedT = reference::radiometric(f.thermal, c.radiometry);
  EXPECT_TRUE(std::isnan(expectedT.at<float>(0, 0)) && std::isnan(expectedT.at<float>(0, 1)));
  const cv::Mat temperature = asMat(fusion.temperature());
  expectTemperatureClose(temperature, expectedT, 1e-3);
  expectTemperatureClose(asMat(fusion.thermalTemperature()), expectedT, 1e-3);
  const FusionThreshold t = fusion.threshold();
  EXPECT_EQ(t.validPixels, std::uint32_t(vw * (vh - 40)));
  const reference::ThresholdInputs in = reference::thresholdInputs(expectedT, c);
  EXPECT_NEAR(t.mu, in.mu, 1e-5 * std::abs(in.mu));
  EXPECT_EQ(t.tMin, in.tMin);
  EXPECT_GT(t.tMin, -273.15f);
  EXPECT_FALSE(hasNaN(asMat(fusion.normalised())));
  EXPECT_FALSE(hasNaN(asMat(fusion.fused())));
  const cv::Mat mask = asMat(fusion.hotMask());
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, vw, 40))), 0);
  EXPECT_EQ(cv::countNonZero(thermalMaskImage(fusion.thermalHotMask(), vw, vh)(cv::Rect(0, 0, vw, 40))), 0);
  const reference::Regions ref = reference::hotRegions(mask, expectedT, int(c.minRegionArea));
  EXPECT_GE(ref.regions.size(), 3u);
  expectRegionsMatch(fusion.regions(), fusion.hotLabels(), ref, 1e-3);
  for (const HotRegion& r : fusion.regions()) EXPECT_GE(r.maxC, r.meanC);
  // Identity: counts 0 and 65535 are display units, valid.
  c.radiometry = Radiometry{};
  Frames extremes = f;
  extremes.thermal.row<std::uint16_t>(0)[0] = 65535;
  ThermalFusion identity(context(), vw, vh, vw, vh, c);
  run(identity, extremes);
  EXPECT_EQ(identity.threshold().validPixels, std::uint32_t(vw * vh));
  EXPECT_EQ(asMat(identity.temperature()).at<float>(0, 0), 65535.0f);
  EXPECT_EQ(asMat(identity.temperature()).at<float>(0, 1), 0.0f);
}

// A gain that overflows float (Inf) or leaves the valid range: those pixels are invalid and the
// rest defines the result (one valid value: sigma 0, no hot pixels); nothing non-finite leaks.
TEST_F(ThermalFusionTest, InfiniteTemperaturesAreInvalidPixels) {
  FusionConfig c = testConfig();
  c.radiometry.gain = 1e38;  // count 0 = 20 C; 1..3: 1e38..3e38 C; from 4 on: Inf in float
  c.radiometry.offset = 20.0;
  Frames f = syntheticFrames(vw, vh, vw, vh, 0);
  for (int y = 0; y < vh; ++y)
    for (int x = 0; x < vw; ++x) f.thermal.row<std::uint16_t>(y)[x] = std::uint16_t(y < 200 ? 0 : (x % 4 == 0 ? 2 : 5000));
  ThermalFusion fusion(context(), vw, vh, vw, vh, c);
  run(fusion, f);
  const cv::Mat expectedT = reference::radiometric(f.thermal, c.radiometry);
  const cv::Mat thermalC = asMat(fusion.thermalTemperature());
  EXPECT_TRUE(std::isnan(thermalC.at<float>(vh - 1, 1))) << thermalC.at<float>(vh - 1, 1);  // Inf -> invalid
  EXPECT_TRUE(std::isnan(thermalC.at<float>(vh - 1, 0))) << thermalC.at<float>(vh - 1, 0);  // 2e38 -> invalid
  expectTemperatureClose(thermalC, expectedT, 0.0);
  expectTemperatureClose(asMat(fusion.temperature()), expectedT, 0.0);
  const FusionThreshold t = fusion.threshold();
  EXPECT_EQ(t.validPixels, std::uint32_t(vw * 200));
  EXPECT_EQ(t.mu, 20.0f);
  EXPECT_EQ(t.sigma, 0.0f);
  EXPECT_EQ(t.tMin, 20.0f);
  EXPECT_EQ(t.tMax, 20.0f);
  EXPECT_EQ(t.tAdaptive, 0.0f);
  EXPECT_EQ(t.tAdaptiveSmoothed, 0.0f);
  EXPECT_EQ(cv::countNonZero(asMat(fusion.hotMask())), 0);
  const std::vector<std::uint32_t> thermalHot = fusion.thermalHotMask();
  EXPECT_EQ(std::count(thermalHot.begin(), thermalHot.end(), 1u), 0);
  EXPECT_TRUE(fusion.regions().empty());
  EXPECT_FALSE(hasNaN(asMat(fusion.normalised())));
  EXPECT_FALSE(hasNaN(asMat(fusion.fused())));
}

// An invalid thermal pixel next to valid ones, registered through the camera geometry: every
// visible pixel whose bilinear taps give it weight is invalid (as the reference has it), the
// others keep their values, and the statistics count exactly those pixels out.
TEST_F(ThermalFusionTest, InvalidThermalPixelSpreadsThroughTheRegistrationTaps) {
  FusionConfig c = testConfig();
  c.radiometry.offset = -300.0;  // count 0 = -300 C: invalid; the synthetic counts stay valid
  const FusionGeometry g = testGeometry(vw, vh, tw, th);
  Frames f = syntheticFrames(vw, vh, tw, th, 0);
  ThermalFusion clean(context(), vw, vh, tw, th, c, g), holed(context(), vw, vh, tw, th, c, g);
  run(clean, f);
  f.thermal.row<std::uint16_t>(64)[80] = 0;
  run(holed, f);
  const reference::Registered ref = reference::registerPair(reference::decodeVisible(f.visible),
                                                            reference::radiometric(f.thermal, c.radiometry), g,
                                                            c.sceneDepth);
  const cv::Mat t = asMat(holed.temperature()), before = asMat(clean.temperature());
  expectTemperatureClose(t, ref.temperature, 1e-3);
  const cv::Mat lost = nanMask(t) & ~nanMask(before);  // NaN now, valid before
  const int n = cv::countNonZero(lost);
  // The visible grid has about twice the thermal resolution: a thermal pixel is a tap of the
  // visible pixels within one thermal pixel of it, some 3x3 to 5x5 of them.
  EXPECT_GE(n, 9);
  EXPECT_LE(n, 25);
  const cv::Rect box = cv::boundingRect(lost);
  EXPECT_LE(box.width, 5);
  EXPECT_LE(box.height, 5);
  EXPECT_EQ(holed.threshold().validPixels + std::uint32_t(n), clean.threshold().validPixels);
  // Elsewhere the same values.
  EXPECT_LE(maxAbsDiff(t, before, ~nanMask(t)), 0.0);
  EXPECT_GT(cv::countNonZero(~nanMask(t)), vw * vh / 2);
}

// The Planck model against an independent forward model: counts from the camera equation with an
// emissivity below 1 and a reflected temperature, S = eps S(T_obj) + (1 - eps) S(T_refl),
// S(T) = R1 / (R2 (exp(B / T_K) - F)) - O: the fusion gives T_obj back within 10 mK.
TEST_F(ThermalFusionTest, PlanckModelRecoversObjectTemperatures) {
  FusionConfig c = testConfig();
  Radiometry& r = c.radiometry;
  r.model = RadiometricModel::Planck;
  r.R1 = 16556.0;
  r.R2 = 0.0126;
  r.B = 1428.0;
  r.F = 1.0;
  r.O = -1000.0;
  r.emissivity = 0.9;
  r.reflectedC = 25.0;
  const auto signal = [&](double celsius) { return r.R1 / (r.R2 * (std::exp(r.B / (celsius + 273.15)) - r.F)) - r.O; };
  const auto objectC = [&](int x, int y) { return -20.0 + 160.0 * double(x + vw * y) / double(vw * vh); };
  cv::Mat counts(vh, vw, CV_16U);
  cv::Mat truth(vh, vw, CV_64F);
  for (int y = 0; y < vh; ++y)
    for (int x = 0; x < vw; ++x) {
      // Object temperatures -20..140 C over the image.
      const double measured = r.emissivity * signal(objectC(x, y)) + (1.0 - r.emissivity) * signal(r.reflectedC);
      const double count = std::round(measured);
      ASSERT_LE(count, 65535.0);
      counts.at<std::uint16_t>(y, x) = std::uint16_t(count);
      // The object temperature whose signal gives exactly this count (inverted in double).
      const double object = (count - (1.0 - r.emissivity) * signal(r.reflectedC)) / r.emissivity;
      truth.at<double>(y, x) = r.B / std::log(r.R1 / (r.R2 * (object + r.O)) + r.F) - 273.15;
    }
  Frames f = syntheticFrames(vw, vh, vw, vh, 0);
  f.thermal = toImage(counts, PixelFormat::Gray16);
  ThermalFusion fusion(context(), vw, vh, vw, vh, c);
  run(fusion, f);
  const cv::Mat t = asMat(fusion.thermalTemperature());
  double worst = 0, worstTrue = 0;
  for (int y = 0; y < vh; ++y)
    for (int x = 0; x < vw; ++x) {
      worst = std::max(worst, std::abs(double(t.at<float>(y, x)) - objectC(x, y)));
      worstTrue = std::max(worstTrue, std::abs(double(t.at<float>(y, x)) - truth.at<double>(y, x)));
    }
  // Rounding to whole counts costs up to 0.5 / (eps dS/dT) = 5 mK at -20 C (dS/dT ~ 105 / K).
  EXPECT_LE(worst, 1e-2) << "object temperature from the rounded counts";
  EXPECT_LE(worstTrue, 2e-3) << "exact inversion of each count (float arithmetic)";
  EXPECT_EQ(fusion.threshold().validPixels, std::uint32_t(vw * vh));
}

TEST_F(ThermalFusionTest, BadInputIsAClearError) {
  const FusionConfig c = testConfig();
  EXPECT_THROW(ThermalFusion(context(), 0, 10, 10, 10, c), InputError);
  EXPECT_THROW(ThermalFusion(context(), 64, 48, 32, 24, c), InputError);  // no geometry, other sizes
  for (const auto& [w, h] : {std::pair{0, 24}, {32, 0}}) {  // zero thermal sizes, with camera files or without
    const std::string size = "thermal " + std::to_string(w) + "x" + std::to_string(h);
    for (bool geometric : {true, false}) {
      try {
        ThermalFusion f(context(), 64, 48, w, h, c,
                        geometric ? std::optional<FusionGeometry>(testGeometry(64, 48, 32, 24)) : std::nullopt);
        FAIL() << size;
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(size), std::string::npos) << e.what();
      }
    }
  }
  try {  // camera files of other sizes than the frames: both named
    ThermalFusion f(context(), 64, 48, 32, 24, c, testGeometry(64, 48, 40, 30));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("thermal camera file describes 40x30 images, the frames are 32x24"),
              std::string::npos)
        << e.what();
  }
  try {
    ThermalFusion f(context(), 64, 48, 32, 24, c, testGeometry(80, 48, 32, 24));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("visible camera file describes 80x48 images, the frames are 64x48"),
              std::string::npos)
        << e.what();
  }
  for (const auto& [lo, hi] : {std::pair{30.0f, 30.0f}, {40.0f, 20.0f}}) {
    FusionConfig fixed = c;
    fixed.percentileRange = false;
    fixed.fixedMin = lo;
    fixed.fixedMax = hi;
    try {
      fixed.validate();
      FAIL() << lo << ", " << hi;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("fixed range needs T_min < T_max"), std::string::npos) << e.what();
    }
    fixed.percentileRange = true;  // the fixed range unused: no error
    EXPECT_NO_THROW(fixed.validate());
  }
  FusionConfig badAlpha = c;
  badAlpha.alpha = 0.0f;
  try {
    ThermalFusion f(context(), 64, 48, 64, 48, badAlpha);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("alpha"), std::string::npos) << e.what();
  }
  ThermalFusion fusion(context(), 64, 48, 64, 48, c);
  Stream s(context());
  s.begin();
  const Frames f = syntheticFrames(64, 48, 64, 48, 0);
  const Frames other = syntheticFrames(80, 48, 80, 48, 0);
  EXPECT_THROW(fusion.record(s, other.visible, f.thermal), InputError);
  Image rgbThermal = f.visible;  // an RGB image is not a thermal frame
  EXPECT_THROW(fusion.record(s, f.visible, rgbThermal), InputError);
  Image floatVisible(64, 48, PixelFormat::Float32);
  EXPECT_THROW(fusion.record(s, floatVisible, f.thermal), InputError);
  Image depth(64, 48, PixelFormat::Float32);
  EXPECT_THROW(fusion.record(s, f.visible, f.thermal, &depth), InputError);  // depth without geometry
  s.run();
}

}  // namespace
}  // namespace thermomap::gpu
