#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>

#include "gpu/context.hpp"
#include "gpu/depth_projector.hpp"
#include "gpu/error.hpp"
#include "gpu/stream.hpp"
#include "reference/projection.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

CameraModel testCamera() { return {1280, 1024, 1050.3, 1049.1, 639.8, 511.2, -0.21, 0.06, 0.0009, -0.0006, -0.008}; }

Eigen::Isometry3d testPose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.4, -0.3, 1.2);
  return T;
}

// Points mostly in front of the camera, with some behind, beyond far, outside the image, NaN,
// and many on a shared grid of depths so that ties between points occur.
std::vector<glm::vec4> randomPoints(std::size_t n, const Eigen::Isometry3d& T_C_W, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.75, 0.75), z(0.5, 25.0), unit(0, 1);
  const Eigen::Isometry3d T_W_C = T_C_W.inverse();
  std::vector<glm::vec4> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = unit(rng);
    double d = u < 0.3 ? 2.0 + std::floor(z(rng)) * 0.5 : z(rng);  // quantised depths: ties
    Eigen::Vector3d p_C(xy(rng) * d, xy(rng) * d, d);
    if (u > 0.97) p_C.z() = -p_C.z();           // behind
    else if (u > 0.95) p_C *= 100.0;            // beyond far
    else if (u > 0.93) p_C.x() += 3 * d;        // far outside the field of view
    const Eigen::Vector3d p_W = T_W_C * p_C;
    points[i] = {float(p_W.x()), float(p_W.y()), float(p_W.z()), 1.0f};
    if (u > 0.999) points[i].y = std::numeric_limits<float>::quiet_NaN();
  }
  return points;
}

void expectSameDepthBuffer(const std::vector<DepthIndex>& gpu, const std::vector<DepthIndex>& cpu) {
  ASSERT_EQ(gpu.size(), cpu.size());
  std::size_t mismatches = 0, filled = 0;
  for (std::size_t i = 0; i < gpu.size(); ++i) {
    filled += !cpu[i].empty();
    if (gpu[i].index != cpu[i].index ||
        std::bit_cast<std::uint32_t>(gpu[i].depth) != std::bit_cast<std::uint32_t>(cpu[i].depth)) {
      if (mismatches++ < 5)
        ADD_FAILURE() << "pixel " << i << ": gpu (" << gpu[i].depth << ", " << gpu[i].index << ") cpu ("
                      << cpu[i].depth << ", " << cpu[i].index << ")";
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(filled, gpu.size() / 4) << "the test should cover a good share of the pixels";
}

// Projects n random points with the given atomic path and compares everything to the CPU reference.
void expectMatchesReference(Context& ctx, DepthProjector::AtomicPath path, std::size_t n) {
  {
    const CameraModel cam = testCamera();
    const GpuCamera g = toGpuCamera(cam, testPose(), 0.1f, 200.0f);
    const auto points = randomPoints(n, testPose(), 42);
    Buffer<glm::vec4> gpuPoints(ctx, n, "points");
    gpuPoints.upload(points);
    DepthProjector projector(ctx, cam.width, cam.height, n, path);
    EXPECT_EQ(projector.path(), path);
    Stream stream(ctx);
    stream.begin();
    projector.record(stream, gpuPoints, n, g);
    stream.run();

    const auto expected = reference::projectDepth(points, g);
    expectSameDepthBuffer(projector.depthBuffer(), expected.depth);
    const ProjectionCounts c = projector.counts(), e = expected.counts;
    EXPECT_EQ(c.projected, e.projected);
    EXPECT_EQ(c.invalid, e.invalid);
    EXPECT_EQ(c.behind, e.behind);
    EXPECT_EQ(c.beyond, e.beyond);
    EXPECT_EQ(c.outside, e.outside);
    EXPECT_EQ(c.projected + c.invalid + c.behind + c.beyond + c.outside, n);
    EXPECT_GT(c.invalid, 0u);
    EXPECT_GT(c.behind, 0u);
    EXPECT_GT(c.beyond, 0u);
    EXPECT_GT(c.outside, 0u);
    const auto uv = projector.pixels(n);
    std::size_t uvMismatch = 0;
    for (std::size_t i = 0; i < n; ++i)
      uvMismatch += std::bit_cast<std::uint64_t>(uv[i]) != std::bit_cast<std::uint64_t>(expected.pixels[i]) &&
                    !(std::isnan(uv[i].x) && std::isnan(expected.pixels[i].x));
    EXPECT_EQ(uvMismatch, 0u);
  }
}

class DepthProjectorTest : public test::GpuTest {};

TEST_F(DepthProjectorTest, PixelsAgreeWithOpenCvProjectPoints) {
  const CameraModel cam = testCamera();
  const Eigen::Isometry3d T = testPose();
  const std::size_t n = 20000;
  const auto points = randomPoints(n, T, 3);
  Buffer<glm::vec4> gpuPoints(context(), n, "points");
  gpuPoints.upload(points);
  DepthProjector projector(context(), cam.width, cam.height, n);
  Stream stream(context());
  stream.begin();
  projector.record(stream, gpuPoints, n, toGpuCamera(cam, T, 0.1f, 200.0f));
  stream.run();
  const auto uv = projector.pixels(n);

  std::vector<cv::Point3d> object;
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isnan(uv[i].x)) {
      object.emplace_back(points[i].x, points[i].y, points[i].z);
      which.push_back(i);
    }
  ASSERT_GT(object.size(), n / 2);
  cv::Mat R;
  cv::Mat rot(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rot.at<double>(r, c) = T.linear()(r, c);
  cv::Rodrigues(rot, R);
  const cv::Vec3d t(T.translation().x(), T.translation().y(), T.translation().z());
  const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Vec<double, 5> D(cam.k1, cam.k2, cam.p1, cam.p2, cam.k3);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(object, R, t, K, D, expected);
  double worst = 0;
  for (std::size_t k = 0; k < which.size(); ++k)
    worst = std::max({worst, std::abs(double(uv[which[k]].x) - expected[k].x),
                      std::abs(double(uv[which[k]].y) - expected[k].y)});
  EXPECT_LT(worst, 1e-3) << "pixels (float on the GPU) vs cv::projectPoints (double)";
}

TEST_F(DepthProjectorTest, Int64PathMatchesTheCpuReferenceExactly) {
  expectMatchesReference(context(), DepthProjector::AtomicPath::Int64, 1'000'000);
}

TEST(DepthProjectorFallback, TwoPass32PathMatchesTheCpuReferenceExactly) {
  ContextOptions o = test::validatedOptions();
  o.disableInt64Atomics = true;  // as on devices without shaderBufferInt64Atomics
  Context ctx(o);
  {
    DepthProjector automatic(ctx, 64, 64, 16);
    EXPECT_EQ(automatic.path(), DepthProjector::AtomicPath::TwoPass32);
    EXPECT_THROW(DepthProjector(ctx, 64, 64, 16, DepthProjector::AtomicPath::Int64), GpuError);
  }
  expectMatchesReference(ctx, DepthProjector::AtomicPath::TwoPass32, 1'000'000);
  test::expectNoValidationMessages(ctx);
}

TEST_F(DepthProjectorTest, NearestPointWinsAndTiesGoToTheLowestIndex) {
  CameraModel cam{8, 8, 8, 8, 3.5, 3.5, 0, 0, 0, 0, 0};
  const std::vector<glm::vec4> points = {
      {0, 0, 5, 1}, {0, 0, 3, 1}, {0, 0, 3, 1}, {0, 0, 4, 1},  // same ray: index 1 wins at z = 3
      {0, 0, -3, 1},                                           // behind
  };
  Buffer<glm::vec4> gpuPoints(context(), points.size(), "points");
  gpuPoints.upload(points);
  DepthProjector projector(context(), 8, 8, points.size());
  Stream s(context());
  s.begin();
  projector.record(s, gpuPoints, points.size(), toGpuCamera(cam, Eigen::Isometry3d::Identity()));
  s.run();
  const auto depth = projector.depthBuffer();
  const DepthIndex centre = depth[4 * 8 + 4];  // (3.5, 3.5) rounds to pixel (4, 4)
  EXPECT_EQ(centre.index, 1u);
  EXPECT_EQ(centre.depth, 3.0f);
  std::size_t filled = 0;
  for (const auto& d : depth) filled += !d.empty();
  EXPECT_EQ(filled, 1u);
  EXPECT_EQ(projector.counts().behind, 1u);
  EXPECT_TRUE(std::isnan(projector.pixels(5)[4].x));
}

TEST_F(DepthProjectorTest, BadSizesAreClearErrors) {
  EXPECT_THROW(DepthProjector(context(), 0, 10, 10), GpuError);
  DepthProjector projector(context(), 64, 48, 10);
  Buffer<glm::vec4> points(context(), 10, "points");
  Stream s(context());
  s.begin();
  CameraModel other{640, 480, 500, 500, 320, 240, 0, 0, 0, 0, 0};
  EXPECT_THROW(projector.record(s, points, 10, toGpuCamera(other, Eigen::Isometry3d::Identity())), GpuError);
  CameraModel ok{64, 48, 50, 50, 32, 24, 0, 0, 0, 0, 0};
  EXPECT_THROW(projector.record(s, points, 11, toGpuCamera(ok, Eigen::Isometry3d::Identity())), GpuError);
  s.run();
}

}  // namespace
}  // namespace thermomap::gpu
