// Single-frame colourisation of the real LiDAR scan and photo in ../shared/data/lidar_camera_pair:
// the GPU map equals the CPU reference (so every colour comes from the pixels the reference
// samples), and `thermomap colourise` / `thermomap render` write the files they promise.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>

#include "core/error.hpp"
#include "gpu/context.hpp"
#include "host/colourise.hpp"
#include "host/map_export.hpp"
#include "reference/voxel_map.hpp"
#include "support/gpu_test.hpp"
#include "support/lidar_camera_pair.hpp"
#include "support/shared_data.hpp"

namespace thermomap::host {
namespace {

const std::filesystem::path kPair = thermomap::test::sharedData("lidar_camera_pair");

// calib.txt: K, D (k1 k2 p1 p2) and T (3x4, LiDAR to camera), written as the YAML files the
// command reads.
struct PairFiles {
  std::filesystem::path dir, camera, extrinsic;
};

PairFiles pairFiles() {
  PairFiles f;
  f.dir = std::filesystem::temp_directory_path() / ("thermomap_colourise_" + std::to_string(::getpid()));
  std::filesystem::create_directories(f.dir);
  std::map<std::string, std::vector<double>> v = thermomap::test::readPairCalib(kPair / "calib.txt");
  f.camera = f.dir / "camera.yaml";
  std::ofstream cam(f.camera);
  cam.precision(17);
  cam << "%YAML:1.0\n---\nimage_width: 1920\nimage_height: 1200\ncamera_matrix: !!opencv-matrix\n   rows: 3\n"
         "   cols: 3\n   dt: d\n   data: [";
  for (std::size_t i = 0; i < 9; ++i) cam << (i ? ", " : " ") << v["K"][i];
  cam << " ]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n   data: [";
  for (std::size_t i = 0; i < 4; ++i) cam << (i ? ", " : " ") << v["D"][i];
  cam << " ]\n";
  f.extrinsic = f.dir / "extrinsic.yaml";
  std::ofstream ext(f.extrinsic);
  ext.precision(17);
  ext << "T_camera_lidar:\n";
  for (int r = 0; r < 3; ++r)
    ext << "  - [" << v["T"][std::size_t(4 * r)] << ", " << v["T"][std::size_t(4 * r + 1)] << ", "
        << v["T"][std::size_t(4 * r + 2)] << ", " << v["T"][std::size_t(4 * r + 3)] << "]\n";
  ext << "  - [0, 0, 0, 1]\n";
  return f;
}

class RealPairTest : public test::GpuTest {};

TEST_F(RealPairTest, GpuMapEqualsTheCpuReferenceOnTheRealScanAndPhoto) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPair);
  const PairFiles f = pairFiles();
  ColouriseFiles files;
  files.cloud = kPair / "calib.pcd";
  files.image = kPair / "calib.jpg";
  files.camera = f.camera;
  files.extrinsic = f.extrinsic;
  const ColouriseInputs in = loadColouriseInputs(files);
  ASSERT_EQ(in.points.size(), 101340u);
  ASSERT_EQ(in.rgb.size(), 1920u * 1200u);
  gpu::ColouriseSettings st;
  const ColouriseResult r = colourise(context(), in, 0.05f, st);

  reference::VoxelMapReference ref(0.05f);
  ref.colourise(in.points, gpu::toGpuCamera(in.camera, in.T_W_C.inverse(), 0.01f, 200.0f), {&in.rgb, nullptr, nullptr},
                0, st);
  ASSERT_EQ(r.voxels.size(), ref.voxels().size());
  std::size_t same = 0, coloured = 0, i = 0;
  for (const auto& [key, e] : ref.voxels()) {
    const gpu::VoxelRecord& g = r.voxels[i++];
    same += g.key == key && g.geo == e.geo && g.colour == e.colour && g.extra == e.extra && g.time == e.time;
    coloured += e.coloured();
  }
  EXPECT_EQ(same, ref.voxels().size()) << "every voxel bit for bit";
  EXPECT_EQ(r.counters.visible, ref.counters().visible);
  EXPECT_EQ(r.counters.occluded, ref.counters().occluded);
  // The camera sees the road ahead: about an eighth of the scan projects into the photo.
  EXPECT_GT(r.counters.projected, 10000u);
  EXPECT_LT(r.counters.projected, 20000u);
  EXPECT_GT(r.counters.visible, r.counters.projected * 9 / 10);
  EXPECT_GT(r.counters.occluded, 0u);
  EXPECT_GT(coloured, 10000u);
  std::filesystem::remove_all(f.dir);
}

int run(const std::string& args) { return WEXITSTATUS(std::system((std::string(THERMOMAP_EXE) + " " + args).c_str())); }

TEST(ColouriseCli, WritesTheMapAndSnapshotsAndRendersThem) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPair);
  const PairFiles f = pairFiles();
  const std::string common = "colourise --cloud " + (kPair / "calib.pcd").string() + " --image " +
                             (kPair / "calib.jpg").string() + " --camera " + f.camera.string() + " --extrinsic " +
                             f.extrinsic.string();
  const auto map = f.dir / "map.ply", snap = f.dir / "snap.png";
  ASSERT_EQ(run(common + " --out " + map.string() + " --snapshot " + snap.string() +
                " --snapshot-view camera --snapshot-size 480x300 > /dev/null"),
            0);
  const auto points = readMapPly(map);
  EXPECT_GT(points.size(), 80000u);
  std::size_t seen = 0;
  for (const auto& p : points) seen += p.observations > 0;
  EXPECT_GT(seen, 10000u);
  EXPECT_GT(std::filesystem::file_size(snap), 10000u);
  ASSERT_EQ(run("render " + map.string() + " --mode rgb --view top --size 320x200 --section \"0,0,1,1.5\" --out " +
                (f.dir / "top.png").string() + " > /dev/null"),
            0);
  EXPECT_TRUE(std::filesystem::exists(f.dir / "top.png"));
  ASSERT_EQ(run(common + " --out " + (f.dir / "map.vtp").string() + " > /dev/null"), 0);
  EXPECT_GT(std::filesystem::file_size(f.dir / "map.vtp"), 100000u);
  // Bad input: exit 1 naming the file; usage errors: exit 2.
  EXPECT_EQ(run("colourise --cloud " + (kPair / "calib.pcd").string() + " --image /nonexistent.png --camera " +
                f.camera.string() + " --extrinsic " + f.extrinsic.string() + " --out " + (f.dir / "m.ply").string() +
                " 2> /dev/null"),
            1);
  EXPECT_FALSE(std::filesystem::exists(f.dir / "m.ply"));
  EXPECT_EQ(run("colourise --cloud " + (kPair / "calib.txt").string() + " --image x --camera x --extrinsic x --out " +
                (f.dir / "m.ply").string() + " 2> /dev/null"),
            1);
  EXPECT_EQ(run("render " + map.string() + " --mode nope --out x.png 2> /dev/null"), 2);
  EXPECT_EQ(run("render " + map.string() + " --section 1,2 --out x.png 2> /dev/null"), 2);
  EXPECT_EQ(run("colourise --cloud x 2> /dev/null"), 2);
  std::filesystem::remove_all(f.dir);
}

// ---- A synthetic scene with a thermal camera ----------------------------------------------
// A wall of 20000 LiDAR points at z = 5.05 m (LiDAR = world frame), x in [-2, 2), y in [-1, 1),
// 2 cm apart, in 10 cm voxels. The RGB camera (160x120, f 100) stands 3 m to the left (x = -3)
// and sees the wall up to x = 0.9 (its 2 px margin); a uniform photo (200, 120, 40). The thermal
// camera (80x60, f 50, 10 cm per pixel on the wall) at the LiDAR's origin sees all of it; its
// 8-bit image holds 80 left of x = 0 (columns 0..39) and 160 right of it.
struct ThermalScene {
  std::filesystem::path dir, cloud, image, camera, extrinsic, thermal, thermalCamera, thermalExtrinsic;
};

void writeCamera(const std::filesystem::path& path, int width, int height, double f) {
  std::ofstream out(path);
  out << "%YAML:1.0\n---\nimage_width: " << width << "\nimage_height: " << height
      << "\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [" << f << ", 0, "
      << 0.5 * (width - 1) << ", 0, " << f << ", " << 0.5 * (height - 1)
      << ", 0, 0, 1]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
         "   data: [0, 0, 0, 0, 0]\n";
}

void writeTranslation(const std::filesystem::path& path, double x) {  // T_camera_lidar: p_C = p_L + (x, 0, 0)
  std::ofstream out(path);
  out << "T_camera_lidar:\n  - [1, 0, 0, " << x << "]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n";
}

ThermalScene thermalScene() {
  ThermalScene s;
  s.dir = std::filesystem::temp_directory_path() / ("thermomap_colourise_thermal_" + std::to_string(::getpid()));
  std::filesystem::create_directories(s.dir);
  s.cloud = s.dir / "wall.ply";
  std::ofstream cloud(s.cloud);
  cloud << "ply\nformat ascii 1.0\nelement vertex 20000\nproperty float x\nproperty float y\nproperty float z\n"
           "end_header\n";
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 100; ++j) cloud << -1.99 + 0.02 * i << " " << -0.99 + 0.02 * j << " 5.05\n";
  cloud.close();
  s.image = s.dir / "photo.png";
  cv::imwrite(s.image.string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(40, 120, 200)));  // BGR
  s.camera = s.dir / "camera.yaml";
  writeCamera(s.camera, 160, 120, 100);
  s.extrinsic = s.dir / "extrinsic.yaml";
  writeTranslation(s.extrinsic, 3.0);
  s.thermal = s.dir / "thermal.png";
  cv::Mat t(60, 80, CV_8UC1, cv::Scalar(80));
  t.colRange(40, 80).setTo(160);
  cv::imwrite(s.thermal.string(), t);
  s.thermalCamera = s.dir / "thermal_camera.yaml";
  writeCamera(s.thermalCamera, 80, 60, 50);
  s.thermalExtrinsic = s.dir / "thermal_extrinsic.yaml";
  writeTranslation(s.thermalExtrinsic, 0.0);
  return s;
}

std::string colouriseArgs(const ThermalScene& s) {
  return "colourise --cloud " + s.cloud.string() + " --image " + s.image.string() + " --camera " +
         s.camera.string() + " --extrinsic " + s.extrinsic.string() + " --voxel 0.1";
}
std::string thermalArgs(const ThermalScene& s) {
  return " --thermal " + s.thermal.string() + " --thermal-camera " + s.thermalCamera.string() +
         " --thermal-extrinsic " + s.thermalExtrinsic.string();
}

// One uchar vertex property of a binary little-endian PLY (nullopt where the file has none).
std::optional<std::vector<std::uint8_t>> plyUcharColumn(const std::filesystem::path& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const std::size_t end = bytes.find("end_header\n");
  std::istringstream header(bytes.substr(0, end));
  static const std::map<std::string, std::size_t> sizes = {{"uchar", 1}, {"uint", 4}, {"float", 4}};
  std::size_t count = 0, stride = 0, offset = 0;
  bool found = false;
  for (std::string line; std::getline(header, line);) {
    std::istringstream ls(line);
    std::string key, type, property;
    ls >> key;
    if (key == "element") ls >> type >> count;
    if (key != "property") continue;
    ls >> type >> property;
    if (property == name && type == "uchar") {
      found = true;
      offset = stride;
    }
    stride += sizes.at(type);
  }
  if (!found) return std::nullopt;
  std::vector<std::uint8_t> out(count);
  for (std::size_t i = 0; i < count; ++i) out[i] = std::uint8_t(bytes[end + 11 + i * stride + offset]);
  return out;
}

std::string slurpText(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// T = scale * value + offset, read back from the PLY: the voxels left and right of the thermal
// step (centroids 35 cm or more from it, so no sample straddles it).
std::pair<std::vector<MapPoint>, std::vector<MapPoint>> sidesOfTheStep(const std::vector<MapPoint>& map) {
  std::pair<std::vector<MapPoint>, std::vector<MapPoint>> out;
  for (const MapPoint& p : map) {
    if (p.position.x < -0.3f) out.first.push_back(p);
    if (p.position.x > 0.3f) out.second.push_back(p);
  }
  return out;
}

TEST(ColouriseThermalCli, TemperaturesHotLabelsAndThermalOnlyVoxels) {
  const ThermalScene s = thermalScene();
  const auto map = s.dir / "map.ply", summary = s.dir / "summary.txt";
  ASSERT_EQ(run(colouriseArgs(s) + thermalArgs(s) + " --thermal-scale 0.25 --thermal-offset -10 --hot-threshold 20" +
                " --out " + map.string() + " > " + summary.string()),
            0);
  const auto points = readMapPly(map);
  ASSERT_EQ(points.size(), 40u * 20u) << "one voxel per 10 cm of the 4 m x 2 m wall";
  const auto [left, right] = sidesOfTheStep(points);
  ASSERT_EQ(left.size(), 17u * 20u);
  ASSERT_EQ(right.size(), 17u * 20u);
  for (const MapPoint& p : left) {
    ASSERT_NEAR(p.temperature, 0.25 * 80 - 10, 1e-4) << "x " << p.position.x;
    ASSERT_EQ(p.hotProbability, 0.0f) << "10 C is below the 20 C threshold";
  }
  for (const MapPoint& p : right) {
    ASSERT_NEAR(p.temperature, 0.25 * 160 - 10, 1e-4) << "x " << p.position.x;
    ASSERT_EQ(p.hotProbability, 1.0f) << "30 C is above it";
  }
  // Right of x = 0.9 only the thermal camera sees the wall: exported as uncoloured (coloured 0,
  // black), the rest with the photo's colour.
  const auto coloured = plyUcharColumn(map, "coloured");
  ASSERT_TRUE(coloured.has_value()) << "the map PLY carries the coloured property";
  std::size_t thermalOnly = 0, rgb = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    EXPECT_GT(p.observations, 0u);
    if (p.position.x > 1.0f) {
      thermalOnly += (*coloured)[i] == 0 && p.rgb == glm::u8vec3(0, 0, 0) && !p.coloured();
    } else if (p.position.x < 0.8f) {
      rgb += (*coloured)[i] == 1 && p.rgb == glm::u8vec3(200, 120, 40) && p.coloured();
    }
  }
  EXPECT_EQ(thermalOnly, 10u * 20u);
  EXPECT_EQ(rgb, 28u * 20u);
  // The summary counts the scan's points once, then the thermal camera's work.
  const std::string text = slurpText(summary);
  EXPECT_NE(text.find("points 20000 (dropped 0)"), std::string::npos) << text;
  EXPECT_NE(text.find("thermal camera: in the image 20000, visible 20000"), std::string::npos) << text;
  EXPECT_NE(text.find(", with temperature 800 ->"), std::string::npos) << text;
  // Rendered from above (x to the right, about 44 px per metre): the thermal-only part in the
  // neutral grey, not black.
  const auto top = s.dir / "top.png";
  ASSERT_EQ(run("render " + map.string() + " --view top --size 320x200 --edl 0 --voxel 0.1 --out " + top.string() +
                " > /dev/null"),
            0);
  const cv::Mat png = cv::imread(top.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(png.cols, 320);
  EXPECT_EQ(png.at<cv::Vec3b>(100, 160 + 66), cv::Vec3b(110, 110, 110)) << "x = 1.5: thermal only";
  EXPECT_EQ(png.at<cv::Vec3b>(100, 160 - 44), cv::Vec3b(40, 120, 200)) << "x = -1: the photo's colour (BGR)";
  std::filesystem::remove_all(s.dir);
}

// --thermal-scale and --thermal-offset each apply on their own, the other keeping its default
// (8-bit: scale 1, offset 0).
TEST(ColouriseThermalCli, ScaleAndOffsetEachApplyOnTheirOwn) {
  const ThermalScene s = thermalScene();
  const auto map = s.dir / "map.ply";
  const auto temperatures = [&](const std::string& options) {
    EXPECT_EQ(run(colouriseArgs(s) + thermalArgs(s) + options + " --out " + map.string() + " > /dev/null"), 0);
    const auto [left, right] = sidesOfTheStep(readMapPly(map));
    return std::make_pair(left.at(0).temperature, right.at(0).temperature);
  };
  EXPECT_EQ(temperatures(""), std::make_pair(80.0f, 160.0f)) << "8-bit values as degrees";
  EXPECT_EQ(temperatures(" --thermal-offset 10"), std::make_pair(90.0f, 170.0f));
  EXPECT_EQ(temperatures(" --thermal-scale 0.5"), std::make_pair(40.0f, 80.0f));
  std::filesystem::remove_all(s.dir);
}

// The thermal options without a thermal image, and a thermal image without its camera, are
// usage errors (exit 2) that write nothing.
TEST(ColouriseThermalCli, ThermalOptionsWithoutTheThermalImageAreUsageErrors) {
  const ThermalScene s = thermalScene();
  const auto map = s.dir / "map.ply";
  const std::string out = " --out " + map.string() + " 2> " + (s.dir / "err.txt").string();
  const std::vector<std::string> cases = {
      " --thermal-scale 0.5", " --thermal-offset 10", " --hot-threshold 20", " --thermal " + s.thermal.string(),
      " --thermal-camera " + s.thermalCamera.string() + " --thermal-extrinsic " + s.thermalExtrinsic.string()};
  for (const std::string& options : cases) {
    std::filesystem::remove(map);
    EXPECT_EQ(run(colouriseArgs(s) + options + out), 2) << options;
    EXPECT_NE(slurpText(s.dir / "err.txt").find("--thermal"), std::string::npos) << options;
    EXPECT_FALSE(std::filesystem::exists(map)) << options;
  }
  EXPECT_EQ(run(colouriseArgs(s) + out + " > /dev/null"), 0) << "the same command without them";
  std::filesystem::remove_all(s.dir);
}

// --view and --eye/--target are alternatives; --eye and --target go together.
TEST(RenderCli, ViewAndEyeTargetAreAlternatives) {
  const ThermalScene s = thermalScene();
  const auto map = s.dir / "map.ply", png = s.dir / "eye.png";
  ASSERT_EQ(run(colouriseArgs(s) + " --out " + map.string() + " > /dev/null"), 0);
  const std::string render = "render " + map.string() + " --size 64x48 --out " + png.string();
  const std::string eye = " --eye 0,-3,5.05 --target 0,0,5.05";
  const std::vector<std::string> cases = {" --view top" + eye, " --view iso" + eye, " --eye 0,-3,5.05",
                                         " --target 0,0,5.05", " --view front --target 0,0,5.05"};
  for (const std::string& options : cases) {
    std::filesystem::remove(png);
    EXPECT_EQ(run(render + options + " 2> /dev/null"), 2) << options;
    EXPECT_FALSE(std::filesystem::exists(png)) << options;
  }
  EXPECT_EQ(run(render + eye + " > /dev/null"), 0);
  EXPECT_TRUE(std::filesystem::exists(png));
  std::filesystem::remove_all(png);
  EXPECT_EQ(run(render + " --view top > /dev/null"), 0);
  EXPECT_TRUE(std::filesystem::exists(png));
  std::filesystem::remove_all(s.dir);
}

}  // namespace
}  // namespace thermomap::host
