#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/image.hpp"
#include "core/sensor_data.hpp"
#include "core/time.hpp"

namespace thermomap {
namespace {

TEST(Image, AllocatesPackedZeroedRows) {
  Image img(641, 3, PixelFormat::Rgb8, 42);
  EXPECT_EQ(img.stride, 641u * 3);
  EXPECT_EQ(img.data.size(), 641u * 3 * 3);
  EXPECT_EQ(img.row<std::uint8_t>(2) - img.row<std::uint8_t>(0), std::ptrdiff_t(2 * 641 * 3));
  EXPECT_EQ(img.stamp, 42);
  EXPECT_THROW(Image(-1, 2, PixelFormat::Gray8), InputError);
}

TEST(Image, EncodingsRoundTripAndUnknownOnesNameThemselves) {
  for (PixelFormat f : {PixelFormat::Gray8, PixelFormat::Gray16, PixelFormat::Rgb8, PixelFormat::Bgr8,
                        PixelFormat::BayerRggb8, PixelFormat::Float32})
    EXPECT_EQ(pixelFormatFromEncoding(encodingName(f)), f);
  try {
    pixelFormatFromEncoding("yuv422");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'yuv422'"), std::string::npos);
  }
}

TEST(Time, SecondsConvertExactlyAtNanosecondResolution) {
  EXPECT_EQ(fromSeconds(1.5), 1'500'000'000);
  EXPECT_EQ(fromSeconds(-0.000000001), -1);
  EXPECT_DOUBLE_EQ(toSeconds(2'250'000'000), 2.25);
}

TEST(PointCloud, EndStampIsTheLastPointTime) {
  PointCloud c;
  c.stamp = 1000;
  EXPECT_EQ(c.endStamp(), 1000);
  c.timeOffset = {5, 90, 30};
  EXPECT_EQ(c.endStamp(), 1090);
}

}  // namespace
}  // namespace thermomap
