// Map export read back by independent readers (VTK's PLY and XML PolyData readers, PCL's PCD
// reader), cloud input checked against PCL on the real binary_compressed scan, and bad files.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.hpp"
#include "host/cloud_io.hpp"
#include "host/map_export.hpp"
#include "support/shared_data.hpp"

namespace thermomap::host {
namespace {

const std::filesystem::path kPair = thermomap::test::sharedData("lidar_camera_pair");

std::filesystem::path tempDir() {
  const auto d = std::filesystem::temp_directory_path() / ("thermomap_export_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

std::vector<MapPoint> samplePoints() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50, 50), t(-20, 120), unit(0, 1);
  std::vector<MapPoint> p(2000);
  for (std::size_t i = 0; i < p.size(); ++i) {
    MapPoint& m = p[i];
    m.position = {u(rng), u(rng), u(rng) * 0.1f};
    m.rgb = {std::uint8_t(rng() % 256), std::uint8_t(rng() % 256), std::uint8_t(rng() % 256)};
    const bool hasT = i % 5 != 0;
    m.temperature = hasT ? t(rng) : std::numeric_limits<float>::quiet_NaN();
    m.temperatureStd = hasT ? unit(rng) : std::numeric_limits<float>::quiet_NaN();
    m.temperatureMin = m.temperature - 1;
    m.temperatureMax = m.temperature + 1;
    m.hotProbability = unit(rng);
    m.observations = std::uint32_t(i * 7);
    m.points = std::uint32_t(i + 1);
  }
  return p;
}

bool sameFloat(float a, double b) { return (std::isnan(a) && std::isnan(b)) || double(a) == b; }

TEST(MapExport, PlyReadsBackWithVtkAndItsBinaryLayoutIsExact) {
  const auto dir = tempDir();
  const auto pts = samplePoints();
  writeMap(dir / "map.ply", pts);
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName((dir / "map.ply").c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), vtkIdType(pts.size()));
  vtkDataArray* rgb = poly->GetPointData()->GetArray("RGB");
  ASSERT_NE(rgb, nullptr) << "red green blue are read as VTK's RGB";
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    double p[3];
    poly->GetPoint(i, p);
    const MapPoint& e = pts[std::size_t(i)];
    ASSERT_EQ(float(p[0]), e.position.x);
    ASSERT_EQ(float(p[1]), e.position.y);
    ASSERT_EQ(float(p[2]), e.position.z);
    ASSERT_EQ(rgb->GetComponent(i, 0), e.rgb.x);
    ASSERT_EQ(rgb->GetComponent(i, 2), e.rgb.z);
  }
  // The scalar fields, read back by our own reader (VTK's PLY reader ignores custom properties).
  const auto back = readMapPly(dir / "map.ply");
  ASSERT_EQ(back.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_TRUE(sameFloat(back[i].temperature, double(pts[i].temperature)));
    ASSERT_TRUE(sameFloat(back[i].temperatureStd, double(pts[i].temperatureStd)));
    ASSERT_EQ(back[i].hotProbability, pts[i].hotProbability);
    ASSERT_EQ(back[i].observations, pts[i].observations);
    ASSERT_EQ(back[i].points, pts[i].points);
  }
  std::ifstream raw(dir / "map.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(raw)), {});
  const std::size_t body = bytes.find("end_header\n") + 11;
  ASSERT_EQ(bytes.size() - body, pts.size() * 43) << "43 bytes per vertex, little-endian, no padding";
  float t6;
  std::memcpy(&t6, &bytes[body + 6 * 43 + 15], 4);
  EXPECT_EQ(t6, pts[6].temperature) << "temperature follows x y z (12 bytes) and red green blue (3 bytes)";
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "temporary file left: " << e.path();
  std::filesystem::remove_all(dir);
}

TEST(MapExport, VtpReadsBackWithVtkXmlReader) {
  const auto dir = tempDir();
  const auto pts = samplePoints();
  writeMap(dir / "map.vtp", pts);
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName((dir / "map.vtp").c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), vtkIdType(pts.size()));
  EXPECT_EQ(poly->GetNumberOfVerts(), vtkIdType(pts.size()));
  vtkDataArray* t = poly->GetPointData()->GetArray("temperature");
  vtkDataArray* s = poly->GetPointData()->GetArray("temperature_std");
  vtkDataArray* h = poly->GetPointData()->GetArray("hot_probability");
  vtkDataArray* o = poly->GetPointData()->GetArray("observations");
  vtkDataArray* rgb = poly->GetPointData()->GetArray("RGB");
  ASSERT_TRUE(t && s && h && o && rgb);
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    const MapPoint& e = pts[std::size_t(i)];
    double p[3];
    poly->GetPoint(i, p);
    ASSERT_EQ(float(p[0]), e.position.x);
    ASSERT_TRUE(sameFloat(e.temperature, t->GetTuple1(i)));
    ASSERT_TRUE(sameFloat(e.temperatureStd, s->GetTuple1(i)));
    ASSERT_EQ(double(e.hotProbability), h->GetTuple1(i));
    ASSERT_EQ(double(e.observations), o->GetTuple1(i));
    ASSERT_EQ(double(e.rgb.y), rgb->GetComponent(i, 1));
  }
  std::filesystem::remove_all(dir);
}

TEST(MapExport, PcdReadsBackWithPcl) {
  const auto dir = tempDir();
  const auto pts = samplePoints();
  writeMap(dir / "map.pcd", pts);
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile((dir / "map.pcd").string(), blob), 0);
  ASSERT_EQ(std::size_t(blob.width) * blob.height, pts.size());
  pcl::PointCloud<pcl::PointXYZRGB> xyzrgb;
  pcl::fromPCLPointCloud2(blob, xyzrgb);
  const auto offsetOf = [&](const char* name) {
    for (const auto& f : blob.fields)
      if (f.name == name) return int(f.offset);
    return -1;
  };
  const int tOff = offsetOf("temperature"), hOff = offsetOf("hot_probability"), oOff = offsetOf("observations");
  ASSERT_TRUE(tOff >= 0 && hOff >= 0 && oOff >= 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const MapPoint& e = pts[i];
    ASSERT_EQ(xyzrgb[i].x, e.position.x);
    ASSERT_EQ(xyzrgb[i].z, e.position.z);
    ASSERT_EQ(xyzrgb[i].r, e.rgb.x);
    ASSERT_EQ(xyzrgb[i].g, e.rgb.y);
    ASSERT_EQ(xyzrgb[i].b, e.rgb.z);
    float t, h;
    std::uint32_t o;
    std::memcpy(&t, &blob.data[i * blob.point_step + std::size_t(tOff)], 4);
    std::memcpy(&h, &blob.data[i * blob.point_step + std::size_t(hOff)], 4);
    std::memcpy(&o, &blob.data[i * blob.point_step + std::size_t(oOff)], 4);
    ASSERT_TRUE(sameFloat(t, double(e.temperature)));
    ASSERT_EQ(h, e.hotProbability);
    ASSERT_EQ(o, e.observations);
  }
  std::filesystem::remove_all(dir);
}

TEST(CloudInput, RealBinaryCompressedPcdMatchesPcl) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPair);
  const auto ours = readCloud(kPair / "calib.pcd");
  pcl::PointCloud<pcl::PointXYZI> theirs;
  ASSERT_EQ(pcl::io::loadPCDFile((kPair / "calib.pcd").string(), theirs), 0);
  ASSERT_EQ(ours.size(), 101340u);
  ASSERT_EQ(theirs.size(), ours.size());
  std::size_t diff = 0;
  for (std::size_t i = 0; i < ours.size(); ++i)
    diff += std::memcmp(&ours[i].x, &theirs[i].x, 12) != 0 || std::memcmp(&ours[i].w, &theirs[i].intensity, 4) != 0;
  EXPECT_EQ(diff, 0u) << "x y z intensity bit for bit";
}

TEST(CloudInput, PlyBinAndAsciiPcdRoundTrip) {
  const auto dir = tempDir();
  const auto pts = samplePoints();
  writeMap(dir / "c.ply", pts);
  const auto ply = readCloud(dir / "c.ply");
  ASSERT_EQ(ply.size(), pts.size());
  EXPECT_EQ(ply[7].y, pts[7].position.y);
  {
    std::ofstream b(dir / "c.bin", std::ios::binary);
    const float v[8] = {1, 2, 3, 0.5f, -4, 5, -6, 0.25f};
    b.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  const auto bin = readCloud(dir / "c.bin");
  ASSERT_EQ(bin.size(), 2u);
  EXPECT_EQ(bin[1], glm::vec4(-4, 5, -6, 0.25f));
  {
    std::ofstream a(dir / "c.pcd");
    a << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 nan\n";
  }
  const auto ascii = readCloud(dir / "c.pcd");
  ASSERT_EQ(ascii.size(), 2u);
  EXPECT_EQ(ascii[1].y, 5.0f);
  EXPECT_TRUE(std::isnan(ascii[1].z));
  std::filesystem::remove_all(dir);
}

void expectInputError(const std::function<void()>& f, const std::string& mentions) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning '" << mentions << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(mentions), std::string::npos) << e.what();
  }
}

TEST(CloudInput, CorruptFilesAreClearErrors) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPair);
  const auto dir = tempDir();
  // A truncated copy of the real binary_compressed scan, and one with damaged LZF data.
  std::ifstream in(kPair / "calib.pcd", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.pcd", std::ios::binary) << all.substr(0, all.size() / 2);
  expectInputError([&] { readCloud(dir / "cut.pcd"); }, "cut.pcd");
  std::string damaged = all;
  for (std::size_t i = all.find("DATA") + 40; i < damaged.size(); i += 97) damaged[i] = char(0xff);
  std::ofstream(dir / "bad.pcd", std::ios::binary) << damaged;
  expectInputError([&] { readCloud(dir / "bad.pcd"); }, "LZF");
  std::ofstream(dir / "nofields.pcd") << "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nPOINTS 1\nDATA ascii\n1 2\n";
  expectInputError([&] { readCloud(dir / "nofields.pcd"); }, "no x y z");
  std::ofstream(dir / "short.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
                                      "property float y\nproperty float z\nend_header\nabc";
  expectInputError([&] { readCloud(dir / "short.ply"); }, "fewer than the 10 vertices");
  std::ofstream(dir / "x.ply") << "not a ply\n";
  expectInputError([&] { readCloud(dir / "x.ply"); }, "magic");
  std::ofstream(dir / "odd.bin", std::ios::binary) << "12345";
  expectInputError([&] { readCloud(dir / "odd.bin"); }, "multiple of 16");
  expectInputError([&] { readCloud(dir / "missing.pcd"); }, "cannot open");
  expectInputError([&] { readCloud(dir / "c.xyz"); }, "unknown extension");
  expectInputError([&] { writeMap(dir / "m.txt", {}); }, "unknown extension");
  std::filesystem::remove_all(dir);
}

TEST(CameraInput, OpenCvAndRosYamlAndBadFields) {
  const auto dir = tempDir();
  std::ofstream(dir / "cv.yaml") << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                                    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                    "   data: [ 500., 0., 320., 0., 501., 240., 0., 0., 1. ]\n"
                                    "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                                    "   data: [ -0.1, 0.01, 0.001, 0.002, 0.003 ]\n";
  const CameraModel a = readCameraYaml(dir / "cv.yaml");
  EXPECT_EQ(a.width, 640);
  EXPECT_EQ(a.fy, 501.0);
  EXPECT_EQ(a.cy, 240.0);
  EXPECT_EQ(a.p2, 0.002);
  EXPECT_EQ(a.k3, 0.003);
  std::ofstream(dir / "ros.yaml") << "image_width: 1920\nimage_height: 1200\ncamera_name: c\ncamera_matrix:\n  rows: 3\n"
                                     "  cols: 3\n  data: [2152.8, 0, 971.3, 0, 2155.5, 605.9, 0, 0, 1]\n"
                                     "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
                                     "  data: [-0.1192, 0.162, 0.00073985, 0.0014, 0]\n";
  const CameraModel b = readCameraYaml(dir / "ros.yaml");
  EXPECT_EQ(b.fx, 2152.8);
  EXPECT_EQ(b.k2, 0.162);
  std::ofstream(dir / "nok.yaml") << "image_width: 10\nimage_height: 10\ndistortion_coefficients: [0, 0, 0, 0]\n";
  expectInputError([&] { readCameraYaml(dir / "nok.yaml"); }, "camera_matrix");
  std::ofstream(dir / "e.yaml") << "T_camera_lidar: [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
  EXPECT_EQ(readTransformYaml(dir / "e.yaml").translation().x(), 0.5);
  std::ofstream(dir / "bad_e.yaml") << "T_camera_lidar: [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
  expectInputError([&] { readTransformYaml(dir / "bad_e.yaml"); }, "not a rigid transform");
  std::ofstream(dir / "no_e.yaml") << "T_lidar: [1]\n";
  expectInputError([&] { readTransformYaml(dir / "no_e.yaml"); }, "T_camera_lidar");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace thermomap::host
