// FrozenFrameFilter: by the camera's recorded flag where there is one (the content then does not
// matter), else by content: an exact or all-but-exact repeat of the previous frame is frozen,
// consecutive live frames with a camera's NETD are not, however little the scene changes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "frozen_frames.hpp"

namespace thermomap::host {
namespace {

using Verdict = FrozenFrameFilter::Verdict;
constexpr double kGain = 0.01;  // K per count (centikelvin)

// A 160x128 mono16 frame of a fixed scene (a gradient around 20 C) with white noise of `netdK`.
Image liveFrame(Nanoseconds stamp, double netdK, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, netdK);
  Image image(160, 128, PixelFormat::Gray16, stamp);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      image.row<std::uint16_t>(y)[x] = std::uint16_t(std::lround((293.15 + 0.02 * x + noise(rng)) / kGain));
  return image;
}

Image restamped(Image image, Nanoseconds stamp) {
  image.stamp = stamp;
  return image;
}

TEST(FrozenFrameFilter, ARepeatOfThePreviousFrameIsFoundByContent) {
  FrozenFrameFilter f(0, kGain);
  EXPECT_FALSE(f.flagRecorded());
  const Image a = liveFrame(100, 0.05, 1);
  EXPECT_EQ(f.check(a), Verdict::Live);
  EXPECT_EQ(f.check(restamped(a, 200)), Verdict::Repeated);
  EXPECT_EQ(f.check(restamped(a, 300)), Verdict::Repeated);  // a correction freezes several frames
  EXPECT_EQ(f.check(liveFrame(400, 0.05, 2)), Verdict::Live);
  // All but identical: a few pixels off by a count (a telemetry line, a dead pixel) still repeat.
  Image nearly = restamped(liveFrame(400, 0.05, 2), 500);
  for (int x = 0; x < 100; ++x) ++nearly.row<std::uint16_t>(64)[x];
  EXPECT_EQ(f.check(nearly), Verdict::Repeated);
}

TEST(FrozenFrameFilter, LiveFramesOfAStillSceneAreNotRepeatsAtAnyRealNetd) {
  for (const double netd : {0.02, 0.05, 0.1}) {
    SCOPED_TRACE(netd);
    FrozenFrameFilter f(0, kGain);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(f.check(liveFrame(100 * (k + 1), netd, std::uint64_t(k) + 10)), Verdict::Live);
  }
  // A coarser scale (0.1 K per count) makes many pixels equal, not the frame.
  FrozenFrameFilter coarse(0, 0.1);
  Image a = liveFrame(100, 0.05, 3), b = liveFrame(200, 0.05, 4);
  for (Image* image : {&a, &b})
    for (int y = 0; y < image->height; ++y)
      for (int x = 0; x < image->width; ++x) image->row<std::uint16_t>(y)[x] /= 10;
  EXPECT_EQ(coarse.check(a), Verdict::Live);
  EXPECT_EQ(coarse.check(b), Verdict::Live);
}

TEST(FrozenFrameFilter, EightBitFramesRepeatOnlyByteForByte) {
  FrozenFrameFilter f(0, kGain);
  Image a(8, 4, PixelFormat::Gray8, 100);
  for (std::size_t i = 0; i < a.data.size(); ++i) a.data[i] = std::uint8_t(i);
  EXPECT_EQ(f.check(a), Verdict::Live);
  EXPECT_EQ(f.check(restamped(a, 200)), Verdict::Repeated);
  Image b = restamped(a, 300);
  b.data[5] ^= 1;
  EXPECT_EQ(f.check(b), Verdict::Live);
}

TEST(FrozenFrameFilter, TheRecordedFlagDecidesAtTheRecordedStamps) {
  // The camera's clock runs 7 ns ahead: frames reach the filter with that subtracted.
  FrozenFrameFilter f(7, kGain);
  f.setStatus(drivers::RecordedThermalStatus({{107, false}, {307, true}, {507, false}}));
  EXPECT_TRUE(f.flagRecorded());
  const Image a = liveFrame(100, 0.05, 1);
  EXPECT_EQ(f.check(a), Verdict::Live);
  EXPECT_EQ(f.check(restamped(a, 200)), Verdict::Live);  // a repeat, but the camera says live
  EXPECT_EQ(f.check(liveFrame(300, 0.05, 2)), Verdict::Flagged);
  EXPECT_EQ(f.check(liveFrame(499, 0.05, 3)), Verdict::Flagged);
  EXPECT_EQ(f.check(liveFrame(500, 0.05, 4)), Verdict::Live);
}

}  // namespace
}  // namespace thermomap::host
