// Noise-free camera truth: a scene point projected with the true calibration (CameraModel,
// independent of the renderer's inverse distortion) lands where the RGB and thermal images show
// it, and the thermal count there converts back to the mesh temperature.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "drivers/sim/simulator.hpp"
#include "drivers/sim_fixture.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;

namespace {

// Scene points the camera sees at frame k: noise-free LiDAR points of the scan around that time.
struct Seen {
  Eigen::Vector2d pixel;
  Hit hit;
};

std::vector<Seen> visiblePoints(const Simulator& sim, Sensor camera, int k) {
  const CameraModel& model = camera == Sensor::Rgb ? sim.rig().rgb.model : sim.rig().thermal.model;
  const double t = sim.frameTime(camera, k);
  const Eigen::Isometry3d T_S_C = sim.T_S_sensor(camera, t);
  const PointCloud cloud = sim.lidarScan(static_cast<int>(t * sim.rig().lidar.rateHz));
  const Nanoseconds start = cloud.stamp - sim.options().startStamp - sim.rig().lidar.timeOffset;
  std::vector<Seen> out;
  for (std::size_t i = 0; i < cloud.size(); i += 7) {
    const Eigen::Vector3d p_S =
        sim.T_S_sensor(Sensor::Lidar, toSeconds(start + cloud.timeOffset[i])) * cloud.points[i].cast<double>();
    const Eigen::Vector3d p_C = T_S_C.inverse() * p_S;
    if (p_C.z() < 0.5 || p_C.head<2>().norm() / p_C.z() > 1.2) continue;
    const Eigen::Vector2d u = model.project(p_C);
    if (u.x() < 3 || u.y() < 3 || u.x() > model.width - 4 || u.y() > model.height - 4) continue;
    const Eigen::Vector3d dir = (p_S - T_S_C.translation()).normalized();
    const double dist = (p_S - T_S_C.translation()).norm();
    const Hit hit = sim.setup().scene.intersect(T_S_C.translation(), dir, dist + 0.01);
    if (!hit.valid() || std::abs(hit.t - dist) > 1e-4) continue;  // hidden from the camera
    out.push_back({u, hit});
  }
  return out;
}

// Bilinear sample of channel c at a sub-pixel position (pixel centres at integers).
template <class T>
double bilinear(const Image& image, const Eigen::Vector2d& u, int channels, int c) {
  const int x = static_cast<int>(std::floor(u.x())), y = static_cast<int>(std::floor(u.y()));
  const double a = u.x() - x, b = u.y() - y;
  auto at = [&](int xx, int yy) { return static_cast<double>(image.row<T>(yy)[xx * channels + c]); };
  return (at(x, y) * (1 - a) + at(x + 1, y) * a) * (1 - b) + (at(x, y + 1) * (1 - a) + at(x + 1, y + 1) * a) * b;
}

}  // namespace

TEST(SimCameras, RgbShowsTheSceneWhereTheTrueCalibrationProjectsIt) {
  SimOptions o = test::noiseFreeOptions("hall", LidarModel::Avia, 2.0);
  o.rig.rgb.encoding = PixelFormat::Rgb8;
  const Simulator sim(o);
  for (int k : {4, 13}) {
    const Image image = sim.rgbFrame(k);
    const std::vector<Seen> seen = visiblePoints(sim, Sensor::Rgb, k);
    ASSERT_GT(seen.size(), 500u);
    // Register the image against the projections: the sub-pixel offset with the lowest mean
    // error over all points must be zero (a calibration or convention error shifts it).
    double cornerReach = 0;  // the checks reach the distorted image periphery
    std::vector<Eigen::Vector3d> expected;
    for (const Seen& s : seen) {
      expected.push_back(sim.rgbLevels(s.hit));
      cornerReach = std::max(cornerReach, (s.pixel - Eigen::Vector2d(639.5, 511.5)).norm());
    }
    auto meanError = [&](const Eigen::Vector2d& offset) {
      double sum = 0;
      for (std::size_t i = 0; i < seen.size(); ++i)
        for (int c = 0; c < 3; ++c)
          sum += std::abs(bilinear<std::uint8_t>(image, seen[i].pixel + offset, 3, c) - expected[i][c]);
      return sum / (3.0 * static_cast<double>(seen.size()));
    };
    Eigen::Vector2d best(0, 0);
    double bestError = meanError(best);
    for (double dx = -1.5; dx <= 1.5; dx += 0.25)
      for (double dy = -1.5; dy <= 1.5; dy += 0.25)
        if (const double e = meanError({dx, dy}); e < bestError) bestError = e, best = {dx, dy};
    EXPECT_EQ(best, Eigen::Vector2d(0, 0)) << "frame " << k << ": the image is best aligned " << best.transpose()
                                           << " px away from the projections";
    EXPECT_LT(bestError, 3.0) << "frame " << k;  // bilinear sampling across sharp texture joints
    for (const Eigen::Vector2d& off : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)})
      EXPECT_GT(meanError(off), bestError + 0.3) << "a one-pixel error would go unnoticed";
    EXPECT_GT(cornerReach, 500.0);
  }
}

TEST(SimCameras, ThermalCountsConvertBackToTheMeshTemperature) {
  SimOptions o = test::noiseFreeOptions("plaza", LidarModel::Avia, 2.0);
  o.rig.thermal.blurSigmaPx = 0;  // ideal optics: the count at a pixel is that point's radiance
  const Simulator sim(o);
  const ThermalRadiometry& radiometry = sim.rig().radiometry;
  const Environment& env = sim.environment();
  for (int k : {5, 16}) {
    const Image image = sim.thermalFrame(k);
    ASSERT_EQ(image.format, PixelFormat::Gray16);
    const std::vector<Seen> seen = visiblePoints(sim, Sensor::Thermal, k);
    int checked = 0;
    double worst = 0;
    for (const Seen& s : seen) {
      // Interpolating pixels is exact only where the image is locally linear (not across edges).
      const int x = static_cast<int>(std::lround(s.pixel.x())), y = static_cast<int>(std::lround(s.pixel.y()));
      auto count = [&](int xx, int yy) { return static_cast<double>(image.row<std::uint16_t>(yy)[xx]); };
      const double curvature = std::max({std::abs(count(x - 1, y) + count(x + 1, y) - 2 * count(x, y)),
                                         std::abs(count(x, y - 1) + count(x, y + 1) - 2 * count(x, y)),
                                         std::abs(count(x - 2, y) + count(x + 2, y) - 2 * count(x, y)),
                                         std::abs(count(x, y - 2) + count(x, y + 2) - 2 * count(x, y))});
      if (curvature * radiometry.gain > 0.02) continue;
      const double apparent = radiometry.toCelsius(bilinear<std::uint16_t>(image, s.pixel, 1, 0));
      const SurfaceSample truth = sim.setup().scene.sample(s.hit);
      const double measured = surfaceTemperature(apparent, truth.material->emissivity, env.reflectedTemperature);
      worst = std::max(worst, std::abs(measured - truth.temperature));
      ++checked;
    }
    EXPECT_GT(checked, 300) << "frame " << k;
    EXPECT_GT(checked, static_cast<int>(seen.size() / 2));
    EXPECT_LT(worst, 0.05) << "frame " << k;
  }
}

TEST(SimCameras, ImagesCarryTheirStampsAndFormats) {
  SimOptions o = test::noiseFreeOptions("plaza", LidarModel::Avia, 1.0);
  o.rig.rgb.timeOffset = 2'500'000;
  const Simulator sim(o);
  const Image rgb = sim.rgbFrame(3), thermal = sim.thermalFrame(3);
  EXPECT_EQ(rgb.format, PixelFormat::BayerRggb8);
  EXPECT_EQ(rgb.width, 1280);
  EXPECT_EQ(rgb.height, 1024);
  EXPECT_EQ(rgb.stamp, o.startStamp + 300'000'000 + 2'500'000);
  EXPECT_EQ(thermal.width, 640);
  EXPECT_EQ(thermal.stamp, o.startStamp + 300'000'000);
}

namespace {

struct DayStats {
  double meanGround = 0, meanWall = 0, air = 0, rgbMean = 0, thermalStdK = 0;
  std::vector<float> field;
};

DayStats dayStats(double hour) {
  SimOptions o = test::noiseFreeOptions("plaza", LidarModel::Avia, 1.0);
  o.hour = hour;
  o.noiseFree = false;
  const Simulator sim(o);
  DayStats s;
  s.air = sim.environment().airTemperature;
  int ng = 0, nw = 0;
  const Scene& scene = sim.setup().scene;
  for (const Surface& f : scene.surfaces()) {
    s.field.insert(s.field.end(), f.temperature.begin(), f.temperature.end());
    const int face = static_cast<int>(&f - scene.surfaces().data()) - 6 * f.primitive;  // boxes: six each
    const Box& b = std::get<Box>(scene.primitives()[static_cast<std::size_t>(f.primitive)]);
    if (f.primitive == 0 && face == 5)  // the paving's top
      for (float t : f.temperature) s.meanGround += static_cast<double>(t), ++ng;
    if (f.primitive == 3 && face == 2 && b.lo.y() == 12.0)  // the back wall's open face
      for (float t : f.temperature) s.meanWall += static_cast<double>(t), ++nw;
  }
  s.meanGround /= ng;
  s.meanWall /= nw;
  const Image rgb = sim.rgbFrame(2);
  for (std::uint8_t v : rgb.data) s.rgbMean += v;
  s.rgbMean /= static_cast<double>(rgb.data.size());
  const Image thermal = sim.thermalFrame(2);
  double sum = 0, sum2 = 0;
  for (int y = 0; y < thermal.height; ++y)
    for (int x = 0; x < thermal.width; ++x) {
      const double t = sim.rig().radiometry.toCelsius(thermal.row<std::uint16_t>(y)[x]);
      sum += t;
      sum2 += t * t;
    }
  const double n = thermal.width * thermal.height;
  s.thermalStdK = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  return s;
}

}  // namespace

TEST(SimThermalModel, TimesOfDayGiveDifferentFieldsAndNightIsDarkButWarm) {
  const std::vector<double> hours = {9 + 26 / 60.0, 11 + 46 / 60.0, 14 + 12 / 60.0, 18 + 34 / 60.0, 22 + 10 / 60.0};
  std::vector<DayStats> s;
  for (double h : hours) s.push_back(dayStats(h));
  for (std::size_t i = 0; i + 1 < s.size(); ++i) {
    double diff = 0;
    for (std::size_t v = 0; v < s[i].field.size(); ++v) diff += static_cast<double>(std::abs(s[i].field[v] - s[i + 1].field[v]));
    EXPECT_GT(diff / static_cast<double>(s[i].field.size()), 1.0) << "hours " << hours[i] << " and " << hours[i + 1];
  }
  // Sunlit paving runs well above the air by day; thermal lag: hotter at 14:12 than at 11:46.
  EXPECT_GT(s[1].meanGround - s[1].air, 5.0);
  EXPECT_GT(s[2].meanGround, s[1].meanGround);
  // After sunset the walls keep residual heat above the air.
  EXPECT_GT(s[3].meanWall - s[3].air, 0.5);
  // Night: the RGB image is dark, the thermal image still has structure.
  EXPECT_GT(s[1].rgbMean, 60.0);
  EXPECT_LT(s[4].rgbMean, 25.0);
  EXPECT_GT(s[4].thermalStdK, 1.0);
}
