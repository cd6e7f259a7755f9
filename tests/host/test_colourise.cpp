// Single-frame colourisation of the real LiDAR scan and photo in ../shared/data/lidar_camera_pair:
// the GPU map equals the CPU reference (so every colour comes from the pixels the reference
// samples), and `thermomap colourise` / `thermomap render` write the files they promise.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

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

}  // namespace
}  // namespace thermomap::host
