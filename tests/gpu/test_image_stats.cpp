#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/image_stats.hpp"
#include "gpu/stream.hpp"
#include "reference/image_stats.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

// Relative 1e-5 of the data's magnitude (a relative error of a mean near zero means nothing).
void expectAgree(const ImageStats& g, const ImageStats& r, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(g.count, r.count);
  if (r.count == 0) {
    EXPECT_EQ(g.mean, 0.0);
    EXPECT_EQ(g.stddev, 0.0);
    return;
  }
  const double scale = std::max({std::abs(double(r.min)), std::abs(double(r.max)), 1e-30});
  EXPECT_NEAR(g.mean, r.mean, 1e-5 * scale);
  EXPECT_NEAR(g.stddev, r.stddev, 1e-5 * std::max(r.stddev, scale * 1e-3));
  EXPECT_EQ(g.min, r.min);
  EXPECT_EQ(g.max, r.max);
  EXPECT_NEAR(g.sum, r.sum, 1e-5 * scale * double(r.count));
  EXPECT_NEAR(g.sumSquares, r.sumSquares, 1e-5 * scale * scale * double(r.count));
}

cv::Mat randomImage(int w, int h, std::uint32_t seed, float offset, float spread) {
  cv::Mat img(h, w, CV_32FC1);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(offset, spread);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at<float>(y, x) = n(rng);
  return img;
}

ImageStats reduce(Context& ctx, ImageStatsReducer& reducer, const cv::Mat& img, int stride = 0) {
  const auto w = static_cast<std::uint32_t>(img.cols), h = static_cast<std::uint32_t>(img.rows);
  const std::uint32_t s = stride ? static_cast<std::uint32_t>(stride) : w;
  std::vector<float> data(std::size_t(s) * h, 12345.0f);  // padding that must not count
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) data[y * s + x] = img.at<float>(int(y), int(x));
  Buffer<float> b(ctx, data.size(), "image");
  b.upload(data);
  Stream stream(ctx);
  stream.begin();
  reducer.record(stream, b, w, h, s);
  stream.run();
  return reducer.result();
}

void runSuite(Context& ctx, ImageStatsReducer::Path path) {
  ImageStatsReducer reducer(ctx, path);
  ASSERT_EQ(reducer.path(), path);
  const std::pair<int, int> sizes[] = {{1, 1}, {1, 777}, {913, 1}, {37, 53}, {640, 512}, {641, 513}, {1280, 1024}};
  for (auto [w, h] : sizes) {
    const cv::Mat img = randomImage(w, h, std::uint32_t(w * 31 + h), 25.0f, 4.0f);
    expectAgree(reduce(ctx, reducer, img), reference::imageStats(img), std::to_string(w) + "x" + std::to_string(h));
  }
  // Large values with a small spread (temperatures in kelvin, counts): no cancellation.
  const cv::Mat warm = randomImage(640, 512, 9, 300.0f, 0.05f);
  expectAgree(reduce(ctx, reducer, warm), reference::imageStats(warm), "300 +- 0.05");

  // Constant images: exactly zero spread.
  for (float c : {0.0f, -7.25f, 36.6f}) {
    const cv::Mat constant(333, 211, CV_32FC1, cv::Scalar(c));
    const ImageStats g = reduce(ctx, reducer, constant);
    EXPECT_EQ(g.count, 333u * 211u);
    EXPECT_EQ(g.mean, double(c));
    EXPECT_EQ(g.stddev, 0.0);
    EXPECT_EQ(g.min, c);
    EXPECT_EQ(g.max, c);
  }

  // NaN and Inf pixels are not valid pixels.
  cv::Mat holes = randomImage(301, 203, 5, -3.0f, 10.0f);
  for (int i = 0; i < holes.rows * holes.cols; i += 7) holes.at<float>(i / holes.cols, i % holes.cols) = NAN;
  holes.at<float>(0, 1) = INFINITY;
  holes.at<float>(5, 5) = -INFINITY;
  const ImageStats g = reduce(ctx, reducer, holes);
  expectAgree(g, reference::imageStats(holes), "with NaN and Inf");
  EXPECT_TRUE(std::isfinite(g.mean) && std::isfinite(g.stddev));

  const cv::Mat allNan(17, 19, CV_32FC1, cv::Scalar(NAN));
  const ImageStats none = reduce(ctx, reducer, allNan);
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.mean, 0.0);
  EXPECT_EQ(none.min, 0.0f);

  // A row stride wider than the image: padding is not counted.
  const cv::Mat padded = randomImage(100, 60, 11, 1.0f, 2.0f);
  expectAgree(reduce(ctx, reducer, padded, 128), reference::imageStats(padded), "stride 128");
}

class ImageStatsTest : public test::GpuTest {};

TEST_F(ImageStatsTest, SubgroupPathAgreesWithOpenCv) { runSuite(context(), ImageStatsReducer::Path::Subgroup); }

TEST_F(ImageStatsTest, SharedMemoryPathAgreesWithOpenCv) { runSuite(context(), ImageStatsReducer::Path::SharedMemory); }

TEST(ImageStatsFallback, AutomaticChoiceFollowsTheDevice) {
  ContextOptions o = test::validatedOptions();
  o.disableSubgroups = true;
  Context ctx(o);
  ImageStatsReducer automatic(ctx);
  EXPECT_EQ(automatic.path(), ImageStatsReducer::Path::SharedMemory);
  EXPECT_THROW(ImageStatsReducer(ctx, ImageStatsReducer::Path::Subgroup), GpuError);
  const cv::Mat img = randomImage(50, 40, 1, 0.0f, 1.0f);
  expectAgree(reduce(ctx, automatic, img), reference::imageStats(img), "no subgroups");
  test::expectNoValidationMessages(ctx);
}

TEST_F(ImageStatsTest, ABufferTooSmallForTheImageIsRefused) {
  ImageStatsReducer reducer(context());
  Buffer<float> b(context(), 100, "small image");
  Stream s(context());
  s.begin();
  EXPECT_THROW(reducer.record(s, b, 10, 11, 10), GpuError);
  EXPECT_THROW(reducer.record(s, b, 10, 5, 9), GpuError);  // stride below width
  s.run();
}

}  // namespace
}  // namespace thermomap::gpu
