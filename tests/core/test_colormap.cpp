// The colour maps against OpenCV's cv::applyColorMap, entry for entry, and their names.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/colormap.hpp"
#include "core/error.hpp"

namespace thermomap {
namespace {

std::array<std::uint32_t, 256> openCvLut(int code) {
  cv::Mat ramp(256, 1, CV_8U), bgr;
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(i) = static_cast<std::uint8_t>(i);
  cv::applyColorMap(ramp, bgr, code);
  std::array<std::uint32_t, 256> lut{};
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = bgr.at<cv::Vec3b>(i);
    lut[std::size_t(i)] = std::uint32_t(c[2]) | (std::uint32_t(c[1]) << 8) | (std::uint32_t(c[0]) << 16) | (255u << 24);
  }
  return lut;
}

TEST(Colormap, InfernoAndJetAreOpenCvs) {
  EXPECT_EQ(colormapLut(Colormap::Inferno), openCvLut(cv::COLORMAP_INFERNO));
  EXPECT_EQ(colormapLut(Colormap::Jet), openCvLut(cv::COLORMAP_JET));
}

TEST(Colormap, IronbowRunsFromBlackToWhiteAndGreyIsLinear) {
  const auto iron = colormapLut(Colormap::Ironbow);
  EXPECT_EQ(iron.front(), 0xff000000u);
  EXPECT_EQ(iron.back(), 0xffffffffu);
  const auto grey = colormapLut(Colormap::Grey);
  for (std::uint32_t i = 0; i < 256; ++i) EXPECT_EQ(grey[i], i | (i << 8) | (i << 16) | 0xff000000u);
}

TEST(Colormap, NamesParseAndAnUnknownOneIsAUsageError) {
  EXPECT_EQ(parseColormap("gray"), Colormap::Grey);
  EXPECT_EQ(parseColormap("inferno"), Colormap::Inferno);
  try {
    parseColormap("viridis");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("viridis"), std::string::npos);
  }
}

}  // namespace
}  // namespace thermomap
