// `thermomap fuse` as a user runs it: the real pairs, a radiometric pair with camera files, a
// sequence, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/run_cli.hpp"
#include "support/shared_data.hpp"

namespace {

namespace fs = std::filesystem;
using thermomap::test::runThermomap;

const fs::path kPairs = thermomap::test::sharedData("thermal_visible_pairs");

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("thermomap_test_fuse_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(FuseCli, RealPairWritesEveryOutput) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPairs);
  const fs::path out = scratch("real");
  const auto r = runThermomap("fuse --thermal " + (kPairs / "ir/00537D.png").string() + " --visible " +
                              (kPairs / "vi/00537D.png").string() + " --colormap inferno --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"fused.png", "hot_mask.png", "temperature.tiff", "regions.json", "threshold.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const cv::Mat fused = cv::imread((out / "fused.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(fused.type(), CV_8UC3);
  EXPECT_EQ(fused.cols, 640);
  const cv::Mat mask = cv::imread((out / "hot_mask.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0);
  EXPECT_GT(cv::countNonZero(mask), 0);
  const cv::Mat t = cv::imread((out / "temperature.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(t.type(), CV_32FC1);
  const cv::Mat ir = cv::imread((kPairs / "ir/00537D.png").string(), cv::IMREAD_GRAYSCALE);
  cv::Mat irF;
  ir.convertTo(irF, CV_32F);
  EXPECT_EQ(cv::norm(t, irF, cv::NORM_INF), 0.0) << "identity radiometry keeps the display values";

  const auto threshold = readJson(out / "threshold.json");
  for (const char* key : {"mu", "sigma", "T_min", "T_max", "T_adaptive"}) EXPECT_TRUE(threshold.contains(key)) << key;
  EXPECT_GT(threshold["sigma"].get<double>(), 0.0);
  const auto regions = readJson(out / "regions.json");
  ASSERT_TRUE(regions.is_array());
  EXPECT_EQ(regions.size(), threshold["regions"].get<std::size_t>());
  ASSERT_FALSE(regions.empty());
  for (const auto& reg : regions) {
    for (const char* key : {"id", "area_px", "bbox", "centroid", "max_c", "mean_c"}) EXPECT_TRUE(reg.contains(key)) << key;
    EXPECT_EQ(reg["bbox"].size(), 4u);
    EXPECT_GE(reg["area_px"].get<int>(), 20);
    EXPECT_GE(reg["max_c"].get<double>(), reg["mean_c"].get<double>());
  }
}

TEST(FuseCli, RadiometricPairWithCameraFiles) {
  const fs::path out = scratch("radiometric"), in = scratch("radiometric_in");
  // 16-bit counts: 20 C background, a 45 C square; linear mapping 0.01 K per count, 0 = -50 C.
  cv::Mat counts(128, 160, CV_16U, cv::Scalar(7000));
  counts(cv::Rect(60, 50, 30, 20)).setTo(9500);
  cv::Mat visible(256, 320, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::imwrite((in / "t.png").string(), counts);
  cv::imwrite((in / "v.png").string(), visible);
  auto camera = [&](const std::string& name, int w, int h, double f) {
    cv::FileStorage fsw((in / name).string(), cv::FileStorage::WRITE);
    fsw << "image_width" << w << "image_height" << h;
    fsw << "camera_matrix" << cv::Mat(cv::Matx33d(f, 0, w / 2.0, 0, f, h / 2.0, 0, 0, 1));
    fsw << "distortion_coefficients" << cv::Mat(cv::Matx<double, 1, 5>(-0.1, 0.01, 0, 0, 0));
  };
  camera("v.yaml", 320, 256, 300);
  camera("t.yaml", 160, 128, 150);
  {
    cv::FileStorage fsw((in / "e.yaml").string(), cv::FileStorage::WRITE);
    cv::Mat T = cv::Mat::eye(4, 4, CV_64F);
    T.at<double>(0, 3) = 0.03;
    fsw << "T_thermal_visible" << T;
  }
  const auto r = runThermomap("fuse --thermal " + (in / "t.png").string() + " --visible " + (in / "v.png").string() +
                              " --thermal-camera " + (in / "t.yaml").string() + " --visible-camera " +
                              (in / "v.yaml").string() + " --extrinsic " + (in / "e.yaml").string() +
                              " --radiometric linear:0.01,-50 --fixed-range 15,50 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto regions = readJson(out / "regions.json");
  ASSERT_EQ(regions.size(), 1u) << regions.dump();
  EXPECT_NEAR(regions[0]["max_c"].get<double>(), 45.0, 1e-3);
  // Bilinear edge pixels between 20 and 45 C above the threshold pull the mean a little down.
  EXPECT_GT(regions[0]["mean_c"].get<double>(), 40.0);
  EXPECT_LT(regions[0]["mean_c"].get<double>(), 45.0);
  // The square is 30 x 20 thermal pixels, twice that in the visible grid (f 300 vs 150).
  EXPECT_NEAR(regions[0]["area_px"].get<double>(), 60.0 * 40.0, 300.0);
  const cv::Mat t = cv::imread((out / "temperature.tiff").string(), cv::IMREAD_UNCHANGED);
  EXPECT_NEAR(t.at<float>(10, 160), 20.0f, 1e-3);
  const auto threshold = readJson(out / "threshold.json");
  EXPECT_EQ(threshold["T_min"].get<double>(), 15.0);
  EXPECT_EQ(threshold["T_max"].get<double>(), 50.0);
}

TEST(FuseCli, SequenceModeSmoothsOverFramesInNameOrder) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPairs);
  const fs::path out = scratch("sequence"), in = scratch("sequence_in");
  fs::create_directories(in / "ir");
  fs::create_directories(in / "vi");
  int n = 0;
  for (const auto& e : fs::directory_iterator(kPairs / "ir")) {
    if (n++ == 3) break;
    fs::copy_file(e.path(), in / "ir" / e.path().filename());
    fs::copy_file(kPairs / "vi" / e.path().filename(), in / "vi" / e.path().filename());
  }
  const auto r = runThermomap("fuse --thermal " + (in / "ir").string() + " --visible " + (in / "vi").string() +
                              " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<double> smoothed, raw;
  for (const auto& e : fs::directory_iterator(in / "vi"))
    ASSERT_TRUE(fs::exists(out / e.path().stem() / "fused.png")) << e.path().stem();
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(out)) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  ASSERT_EQ(dirs.size(), 3u);
  for (const auto& d : dirs) {
    const auto t = readJson(d / "threshold.json");
    raw.push_back(t["T_adaptive"].get<double>());
    smoothed.push_back(t["T_adaptive_smoothed"].get<double>());
  }
  EXPECT_DOUBLE_EQ(smoothed[0], raw[0]);
  for (std::size_t i = 1; i < 3; ++i) EXPECT_NEAR(smoothed[i], 0.6 * raw[i] + 0.4 * smoothed[i - 1], 1e-5);
}

TEST(FuseCli, BadInputIsOneClearLine) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPairs);
  const fs::path out = scratch("bad");
  auto fuse = [&](const std::string& args) { return runThermomap("fuse " + args + " --out " + out.string()); };
  const std::string ir = (kPairs / "ir/00537D.png").string(), vi = (kPairs / "vi/00537D.png").string();
  auto missing = fuse("--thermal /nonexistent/t.png --visible " + vi);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("/nonexistent/t.png: no such file"), std::string::npos) << missing.output;
  auto colour = fuse("--thermal " + vi + " --visible " + vi);
  EXPECT_EQ(colour.code, 1);
  EXPECT_NE(colour.output.find("single-channel"), std::string::npos) << colour.output;
  const fs::path small = out / "small.png";
  cv::imwrite(small.string(), cv::Mat(10, 10, CV_8U, cv::Scalar(3)));
  auto sizes = fuse("--thermal " + small.string() + " --visible " + vi);
  EXPECT_EQ(sizes.code, 1);
  EXPECT_NE(sizes.output.find("must be registered and of one size"), std::string::npos) << sizes.output;
  EXPECT_EQ(fuse("--thermal " + ir + " --visible " + vi + " --radiometric linear:abc,1").code, 2);
  EXPECT_EQ(fuse("--thermal " + ir + " --visible " + vi + " --colormap rainbow").code, 2);
  EXPECT_EQ(fuse("--thermal " + ir + " --visible " + vi + " --thermal-camera x.yaml").code, 2);
  auto alpha = fuse("--thermal " + ir + " --visible " + vi + " --alpha 0");
  EXPECT_EQ(alpha.code, 1);
  EXPECT_NE(alpha.output.find("alpha"), std::string::npos) << alpha.output;
}

// Option values out of range: usage errors (exit code 2) naming the option and the value, before
// any image is read or a GPU opened.
TEST(FuseCli, OptionValuesOutOfRangeNameTheOption) {
  const fs::path in = scratch("ranges_in"), out = scratch("ranges");
  cv::Mat counts(24, 32, CV_16U, cv::Scalar(3000));
  counts(cv::Rect(10, 8, 8, 6)).setTo(9000);
  cv::Mat visible(24, 32, CV_8UC3, cv::Scalar(40, 80, 120));
  cv::imwrite((in / "t.png").string(), counts);
  cv::imwrite((in / "v.png").string(), visible);
  const std::string pair = "fuse --thermal " + (in / "t.png").string() + " --visible " + (in / "v.png").string();
  auto fuse = [&](const std::string& args) { return runThermomap(pair + " " + args + " --out " + out.string()); };
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"--fixed-range 30,20", "--fixed-range '30,20': MIN must be below MAX"},
      {"--fixed-range 25,25", "--fixed-range '25,25': MIN must be below MAX"},
      {"--w-global 1.5", "--w-global 1.5: must be in [0, 1]"},
      {"--w-global -0.5", "--w-global -0.5: must be in [0, 1]"},  // no longer taken as "not set"
      {"--w-global -1", "--w-global -1: must be in [0, 1]"},
      {"--w-hot 2", "--w-hot 2: must be in [0, 1]"},
      {"--period 0", "--period 0: must be a positive, finite number of seconds"},
      {"--period -0.1", "--period -0.1: must be a positive, finite number of seconds"},
      {"--period inf", "--period inf: must be a positive, finite number of seconds"},
      {"--period nan", "--period nan: must be a positive, finite number of seconds"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const auto r = fuse(c.args);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "fused.png"));
  }
  // The bounds themselves are valid: a global weight of 0 keeps the visible image as it is.
  const auto zero = fuse("--w-global 0 --fixed-range 0,100 --period 0.05");
  ASSERT_EQ(zero.code, 0) << zero.output;
  cv::Mat fused = cv::imread((out / "fused.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(fused.empty());
  EXPECT_EQ(cv::norm(fused, visible, cv::NORM_INF), 0.0);
  const auto one = fuse("--w-global 1");
  ASSERT_EQ(one.code, 0) << one.output;
  fused = cv::imread((out / "fused.png").string(), cv::IMREAD_COLOR);
  EXPECT_GT(cv::norm(fused, visible, cv::NORM_INF), 0.0) << "a weight of 1 is the colour map alone";
}

}  // namespace
