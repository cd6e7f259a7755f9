// Rig YAML: round trip, and bad input gives one clear error naming the field.
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"

using namespace thermomap;

namespace {

// The error message of parsing `text`, or "" when it parses.
std::string parseError(const std::string& text) {
  try {
    drivers::parseRigYaml(text, "test.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RigYaml, RoundTripKeepsEveryField) {
  Rig rig = defaultRig(LidarModel::Spinning32);
  rig.rgb.timeOffset = 1234567;
  rig.thermal.model.k2 = 0.0123456789;
  rig.radiometry = {0.04, -200.5};
  rig.imu.accelNoise = 3.3e-3;
  const Rig back = drivers::parseRigYaml(drivers::rigToYaml(rig));
  EXPECT_EQ(back.lidar.model, LidarModel::Spinning32);
  EXPECT_EQ(back.rgb.timeOffset, 1234567);
  EXPECT_EQ(back.rgb.encoding, PixelFormat::BayerRggb8);
  EXPECT_EQ(back.thermal.model.width, 640);
  EXPECT_DOUBLE_EQ(back.thermal.model.k2, 0.0123456789);
  EXPECT_DOUBLE_EQ(back.rgb.model.fx, rig.rgb.model.fx);
  EXPECT_DOUBLE_EQ(back.radiometry.gain, 0.04);
  EXPECT_DOUBLE_EQ(back.radiometry.offset, -200.5);
  EXPECT_DOUBLE_EQ(back.imu.accelNoise, 3.3e-3);
  EXPECT_LT((back.lidar.T_I_L.matrix() - rig.lidar.T_I_L.matrix()).norm(), 1e-15);
  EXPECT_LT((back.thermal.T_cam_L.matrix() - rig.thermal.T_cam_L.matrix()).norm(), 1e-15);
  EXPECT_EQ(back.thermal.imageTopic, rig.thermal.imageTopic);
}

TEST(RigYaml, OpenCvStyleIntrinsicsAreRead) {
  const Rig rig = drivers::parseRigYaml(R"(
rgb:
  image_width: 800
  image_height: 600
  camera_matrix: {rows: 3, cols: 3, dt: d, data: [700, 0, 400.5, 0, 710, 300.5, 0, 0, 1]}
  distortion_coefficients: {rows: 1, cols: 5, data: [-0.1, 0.01, 0.001, -0.002, 0]}
)");
  EXPECT_EQ(rig.rgb.model.width, 800);
  EXPECT_DOUBLE_EQ(rig.rgb.model.fy, 710);
  EXPECT_DOUBLE_EQ(rig.rgb.model.cx, 400.5);
  EXPECT_DOUBLE_EQ(rig.rgb.model.p2, -0.002);
  EXPECT_EQ(rig.thermal.model.width, 640);  // untouched sections keep their defaults
}

TEST(RigYaml, UnknownKeyIsNamed) {
  EXPECT_EQ(parseError("imu:\n  rate_hz: 200\n  gyro_noise: 1\n"), "test.yaml: imu.gyro_noise: unknown key");
  EXPECT_EQ(parseError("camera: {}\n"), "test.yaml: camera: unknown key");
}

TEST(RigYaml, MalformedYamlNamesTheLine) {
  const std::string e = parseError("imu:\n  rate_hz: [200\nlidar:\n");
  EXPECT_NE(e.find("test.yaml: malformed YAML at line"), std::string::npos) << e;
}

TEST(RigYaml, ImpossibleSettingsNameTheField) {
  EXPECT_NE(parseError("rgb:\n  image_width: 0\n").find("rgb.image_width must be positive"), std::string::npos)
      << parseError("rgb:\n  image_width: 0\n");
  EXPECT_NE(parseError("imu:\n  rate_hz: -5\n").find("imu.rate_hz must be positive"), std::string::npos);
  EXPECT_NE(parseError("thermal:\n  rate_hz: 0\n").find("thermal.rate_hz must be positive"), std::string::npos);
  EXPECT_NE(parseError("lidar:\n  range_noise: -0.1\n").find("lidar.range_noise must be >= 0"), std::string::npos);
  EXPECT_EQ(parseError("rgb:\n  image_height: tall\n"), "test.yaml: rgb.image_height: has a bad value 'tall' (line 2)");
  EXPECT_EQ(parseError("lidar:\n  model: hdl64\n"),
            "test.yaml: lidar.model: unknown model 'hdl64' (expected avia or spinning32)");
  EXPECT_EQ(parseError("rgb:\n  encoding: yuv422\n"), "test.yaml: rgb.encoding: unknown encoding 'yuv422'");
  EXPECT_NE(parseError("thermal:\n  encoding: rgb8\n").find("thermal.encoding must be mono16"), std::string::npos);
  EXPECT_EQ(parseError("rgb:\n  camera_matrix: {rows: 3, cols: 3, data: [1, 2, 3]}\n"),
            "test.yaml: rgb.camera_matrix: needs 9 numbers in data");
  EXPECT_EQ(parseError("lidar:\n  T_I_L: {rows: 4, cols: 4, data: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n"),
            "test.yaml: lidar.T_I_L: rotation part is not orthonormal with det +1");
}

TEST(RigYaml, MissingFileIsNamed) {
  try {
    drivers::readRigYaml("/nonexistent/rig.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/rig.yaml: cannot open rig file");
  }
}

TEST(RigYaml, LiveCameraDeviceRoundTripsAndIsChecked) {
  Rig rig = defaultRig();
  rig.thermal.device = "aravis:192.168.1.20";
  const std::string text = drivers::rigToYaml(rig);
  EXPECT_EQ(drivers::parseRigYaml(text).thermal.device, "aravis:192.168.1.20");
  EXPECT_TRUE(drivers::parseRigYaml(text).rgb.device.empty());
  EXPECT_EQ(drivers::rigToYaml(defaultRig()).find("device"), std::string::npos);  // recorded-data rigs unchanged
  EXPECT_EQ(parseError("rgb:\n  device: usb3:0\n"),
            "test.yaml: rgb.device: expected aravis:ADDRESS_OR_SERIAL, got 'usb3:0'");
}
