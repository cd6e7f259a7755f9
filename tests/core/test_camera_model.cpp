#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "core/camera_model.hpp"
#include "core/error.hpp"

namespace thermomap {
namespace {

CameraModel distorted() { return {1280, 1024, 1100.5, 1098.0, 641.2, 509.7, -0.28, 0.09, 0.0012, -0.0007, -0.012}; }

TEST(CameraModel, ProjectMatchesOpenCv) {
  const CameraModel cam = distorted();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.6, 0.6), z(0.5, 30);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 1000; ++i) {
    const double d = z(rng);
    points.emplace_back(xy(rng) * d, xy(rng) * d, d);
  }
  const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Vec<double, 5> D(cam.k1, cam.k2, cam.p1, cam.p2, cam.k3);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d uv = cam.project({points[i].x, points[i].y, points[i].z});
    EXPECT_NEAR(uv.x(), expected[i].x, 1e-9);
    EXPECT_NEAR(uv.y(), expected[i].y, 1e-9);
  }
}

TEST(CameraModel, ValidRadiusCoversTheImageAndStopsBeforeFoldBack) {
  const CameraModel cam = distorted();
  const double r2 = cam.maxNormalizedRadius2();
  // Every image corner's normalised radius lies inside...
  const double corner = std::hypot((0 - cam.cx) / cam.fx, (0 - cam.cy) / cam.fy);
  EXPECT_GT(r2, corner * corner);
  // ...and the distorted radius still grows at the limit (k1 < 0 folds back further out).
  auto rd = [&](double r) { return r * (1 + cam.k1 * r * r + cam.k2 * std::pow(r, 4) + cam.k3 * std::pow(r, 6)); };
  const double r = std::sqrt(r2);
  EXPECT_GT(rd(r), rd(r - 1e-3));
  // A strongly barrel-distorted lens folds back early; the limit stays below the fold.
  CameraModel fish = cam;
  fish.k1 = -0.5;
  fish.k2 = fish.k3 = 0;
  const double fold = std::sqrt(1.0 / (3 * 0.5));  // d/dr (r - 0.5 r^3) = 0
  EXPECT_LE(std::sqrt(fish.maxNormalizedRadius2()), fold + 1e-3);
}

TEST(CameraModel, ValidateNamesTheField) {
  CameraModel cam = distorted();
  cam.width = 0;
  try {
    cam.validate();
    FAIL() << "zero width accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("image_width"), std::string::npos) << e.what();
  }
  cam = distorted();
  cam.fy = -1;
  EXPECT_THROW(cam.validate(), InputError);
  cam = distorted();
  cam.k2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(cam.validate(), InputError);
}

}  // namespace
}  // namespace thermomap
