// Map export read back by independent readers (VTK's PLY and XML PolyData readers, PCL's PLY and
// PCD readers), cloud input checked against PCL on the real binary_compressed scan, bad files
// (corrupt point counts must not allocate what they announce) and camera YAML models.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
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
    m.apparentTemperature = hasT ? m.temperature - 0.5f * unit(rng) : std::numeric_limits<float>::quiet_NaN();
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
    ASSERT_EQ(rgb->GetComponent(i, 1), e.rgb.y);
    ASSERT_EQ(rgb->GetComponent(i, 2), e.rgb.z);
  }
  // VTK's PLY reader ignores custom properties: PlyReadsBackWithPclEveryProperty reads them
  // independently; here our own reader (readMapPly, used by map comparison) reads them too.
  const auto back = readMapPly(dir / "map.ply");
  ASSERT_EQ(back.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_TRUE(sameFloat(back[i].temperature, double(pts[i].temperature)));
    ASSERT_TRUE(sameFloat(back[i].temperatureStd, double(pts[i].temperatureStd)));
    ASSERT_TRUE(sameFloat(back[i].apparentTemperature, double(pts[i].apparentTemperature)));
    ASSERT_EQ(back[i].hotProbability, pts[i].hotProbability);
    ASSERT_EQ(back[i].observations, pts[i].observations);
    ASSERT_EQ(back[i].points, pts[i].points);
  }
  std::ifstream raw(dir / "map.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(raw)), {});
  const std::size_t body = bytes.find("end_header\n") + 11;
  ASSERT_EQ(bytes.size() - body, pts.size() * 47) << "47 bytes per vertex, little-endian, no padding";
  float t6;
  std::memcpy(&t6, &bytes[body + 6 * 47 + 15], 4);
  EXPECT_EQ(t6, pts[6].temperature) << "temperature follows x y z (12 bytes) and red green blue (3 bytes)";
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "temporary file left: " << e.path();
  std::filesystem::remove_all(dir);
}

// Every field of a PCLPointCloud2 by name, as written in the file (PCL packs red green blue into
// one "rgb" float).
struct BlobFields {
  const pcl::PCLPointCloud2& blob;
  const pcl::PCLPointField& field(const std::string& name) const {
    for (const auto& f : blob.fields)
      if (f.name == name) return f;
    throw std::runtime_error("no field '" + name + "'");
  }
  template <class T>
  T value(const std::string& name, std::size_t point) const {
    const pcl::PCLPointField& f = field(name);
    if (sizeof(T) != pcl::getFieldSize(f.datatype)) throw std::runtime_error("field '" + name + "' has another size");
    T v;
    std::memcpy(&v, &blob.data[point * blob.point_step + f.offset], sizeof(T));
    return v;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& f : blob.fields) n.push_back(f.name);
    std::sort(n.begin(), n.end());
    return n;
  }
};

TEST(MapExport, PlyReadsBackWithPclEveryProperty) {
  const auto dir = tempDir();
  const auto pts = samplePoints();
  writeMap(dir / "map.ply", pts);
  pcl::PCLPointCloud2 blob;
  pcl::PLYReader reader;
  ASSERT_EQ(reader.read((dir / "map.ply").string(), blob), 0);
  ASSERT_EQ(std::size_t(blob.width) * blob.height, pts.size());
  const BlobFields f{blob};
  const std::vector<std::string> expected = {"apparent_temperature", "hot_probability", "observations",    "points",
                                             "rgb",                  "temperature",     "temperature_max", "temperature_min",
                                             "temperature_std",      "x",               "y",               "z"};
  ASSERT_EQ(f.names(), expected) << "every property of the file, none unchecked";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const MapPoint& e = pts[i];
    ASSERT_EQ(f.value<float>("x", i), e.position.x);
    ASSERT_EQ(f.value<float>("y", i), e.position.y);
    ASSERT_EQ(f.value<float>("z", i), e.position.z);
    const auto rgb = f.value<std::uint32_t>("rgb", i);
    ASSERT_EQ((rgb >> 16) & 0xff, e.rgb.x) << i;
    ASSERT_EQ((rgb >> 8) & 0xff, e.rgb.y) << i;
    ASSERT_EQ(rgb & 0xff, e.rgb.z) << i;
    ASSERT_TRUE(sameFloat(f.value<float>("temperature", i), double(e.temperature))) << i;
    ASSERT_TRUE(sameFloat(f.value<float>("temperature_std", i), double(e.temperatureStd))) << i;
    ASSERT_TRUE(sameFloat(f.value<float>("temperature_min", i), double(e.temperatureMin))) << i;
    ASSERT_TRUE(sameFloat(f.value<float>("temperature_max", i), double(e.temperatureMax))) << i;
    ASSERT_TRUE(sameFloat(f.value<float>("apparent_temperature", i), double(e.apparentTemperature))) << i;
    ASSERT_EQ(f.value<float>("hot_probability", i), e.hotProbability) << i;
    ASSERT_EQ(f.value<std::uint32_t>("observations", i), e.observations) << i;
    ASSERT_EQ(f.value<std::uint32_t>("points", i), e.points) << i;
  }
  std::filesystem::remove_all(dir);
}

// Maps from the voxel map say which voxels have an RGB sample (a black one included, a
// thermal-only one not); PCL reads the property and readMapPly gives it back. Points that do not
// know it keep the file layout without it.
TEST(MapExport, ColouredPropertyRoundTrips) {
  const auto dir = tempDir();
  auto pts = samplePoints();
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i].rgbSampled = i % 3 != 0;
  pts[1].rgb = {0, 0, 0};  // sampled, and black
  pts[3].rgb = {0, 0, 0};  // no sample: black as exported
  writeMap(dir / "map.ply", pts);
  pcl::PCLPointCloud2 blob;
  pcl::PLYReader reader;
  ASSERT_EQ(reader.read((dir / "map.ply").string(), blob), 0);
  const BlobFields f{blob};
  const auto names = f.names();
  ASSERT_NE(std::find(names.begin(), names.end(), "coloured"), names.end());
  const auto back = readMapPly(dir / "map.ply");
  ASSERT_EQ(back.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(f.value<std::uint8_t>("coloured", i), pts[i].coloured() ? 1u : 0u) << i;
    ASSERT_EQ(back[i].rgbSampled, pts[i].rgbSampled) << i;
  }
  EXPECT_TRUE(back[1].coloured()) << "a black RGB sample is still a sample";
  EXPECT_FALSE(back[3].coloured());
  writeMap(dir / "old.ply", samplePoints());
  for (const MapPoint& p : readMapPly(dir / "old.ply")) ASSERT_FALSE(p.rgbSampled.has_value());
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
  vtkDataArray* a = poly->GetPointData()->GetArray("apparent_temperature");
  vtkDataArray* h = poly->GetPointData()->GetArray("hot_probability");
  vtkDataArray* o = poly->GetPointData()->GetArray("observations");
  vtkDataArray* rgb = poly->GetPointData()->GetArray("RGB");
  ASSERT_TRUE(t && s && a && h && o && rgb);
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    const MapPoint& e = pts[std::size_t(i)];
    double p[3];
    poly->GetPoint(i, p);
    ASSERT_EQ(float(p[0]), e.position.x);
    ASSERT_TRUE(sameFloat(e.temperature, t->GetTuple1(i)));
    ASSERT_TRUE(sameFloat(e.temperatureStd, s->GetTuple1(i)));
    ASSERT_TRUE(sameFloat(e.apparentTemperature, a->GetTuple1(i)));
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
  const BlobFields f{blob};
  const std::vector<std::string> expected = {"apparent_temperature", "hot_probability", "observations", "rgb",
                                             "temperature",          "temperature_std", "x",            "y",   "z"};
  ASSERT_EQ(f.names(), expected) << "every field of the file, none unchecked";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const MapPoint& e = pts[i];
    ASSERT_EQ(xyzrgb[i].x, e.position.x);
    ASSERT_EQ(xyzrgb[i].y, e.position.y);
    ASSERT_EQ(xyzrgb[i].z, e.position.z);
    ASSERT_EQ(xyzrgb[i].r, e.rgb.x);
    ASSERT_EQ(xyzrgb[i].g, e.rgb.y);
    ASSERT_EQ(xyzrgb[i].b, e.rgb.z);
    ASSERT_TRUE(sameFloat(f.value<float>("temperature", i), double(e.temperature))) << i;
    ASSERT_TRUE(sameFloat(f.value<float>("temperature_std", i), double(e.temperatureStd))) << i;
    ASSERT_TRUE(sameFloat(f.value<float>("apparent_temperature", i), double(e.apparentTemperature))) << i;
    ASSERT_EQ(f.value<float>("hot_probability", i), e.hotProbability) << i;
    ASSERT_EQ(f.value<std::uint32_t>("observations", i), e.observations) << i;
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

void expectInputErrorMentioning(const std::function<void()>& f, const std::vector<std::string>& mentions) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning '" << mentions.front() << "'";
  } catch (const InputError& e) {
    for (const auto& m : mentions) EXPECT_NE(std::string(e.what()).find(m), std::string::npos) << m << " in: " << e.what();
  }
}

// Peak resident memory of this process so far, in MiB (Linux: ru_maxrss is in KiB).
double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

std::string pcdHeader(const std::string& points, const std::string& data) {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + points +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

std::string sizeWords(std::uint32_t compressed, std::uint32_t raw) {
  std::string w(8, '\0');
  std::memcpy(&w[0], &compressed, 4);
  std::memcpy(&w[4], &raw, 4);
  return w;
}

// A header that announces 4e8 or 4e9 points over a few bytes of data is an error naming the
// file, the field and the numbers, found before the announced size is allocated (it once took
// 6.3 GB for 4e8 points, and gave a bare std::bad_alloc for 4e9).
TEST(CloudInput, HugeAnnouncedCountsAreClearErrorsWithoutAllocatingThem) {
  const auto dir = tempDir();
  struct Case {
    std::string name, text;
    std::vector<std::string> mentions;
  };
  std::vector<Case> cases;
  for (const std::string n : {"4000000000", "400000000"}) {
    cases.push_back({"binary" + n + ".pcd", pcdHeader(n, "binary") + std::string(24, '\0'),
                     {"POINTS " + n + " of 12 bytes", "24 bytes of binary data"}});
    cases.push_back({"compressed" + n + ".pcd", pcdHeader(n, "binary_compressed") + sizeWords(4, 48) + "abcd",
                     {"uncompressed size 48 does not match POINTS " + n + " of 12 bytes"}});
    cases.push_back({"ascii" + n + ".pcd", pcdHeader(n, "ascii") + "1 2 3\n4 5 6\n",
                     {"POINTS " + n + " of 3 values", "12 bytes of ascii data"}});
    const auto plyAs = [&](const std::string& format) {
      return "ply\nformat " + format + " 1.0\nelement vertex " + n +
             "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    };
    cases.push_back({"binary" + n + ".ply", plyAs("binary_little_endian") + std::string(24, '\0'),
                     {"fewer than the " + n + " vertices of 12 bytes", "'element vertex " + n + "'", "24 bytes"}});
    cases.push_back({"ascii" + n + ".ply", plyAs("ascii") + "1 2 3\n4 5 6\n",
                     {"element vertex " + n + " of 3 properties", "12 bytes of ascii data"}});
  }
  // Self-consistent sizes (1.2e9 bytes = 1e8 points of 12) that 12 compressed bytes cannot hold.
  cases.push_back({"lzf.pcd", pcdHeader("100000000", "binary_compressed") + sizeWords(12, 1200000000) +
                                  std::string(12, '\0'),
                   {"uncompressed size 1200000000 (POINTS 100000000 of 12 bytes) cannot come from 12 compressed bytes",
                    "88x"}});
  for (const Case& c : cases) {
    const auto path = dir / c.name;
    std::ofstream(path, std::ios::binary) << c.text;
    auto mentions = c.mentions;
    mentions.push_back(path.string());
    const double before = peakRssMiB();
    expectInputErrorMentioning([&] { readCloud(path); }, mentions);
    EXPECT_LT(peakRssMiB() - before, 200.0) << c.name << ": peak memory grew";
  }
  // lzfDecompress itself refuses an output size that its input cannot decode to.
  const std::uint8_t zeros[3] = {0xe0, 0xff, 0x00};
  expectInputErrorMentioning([&] { lzfDecompress(zeros, 3, 4000000000u); },
                             {"4000000000 bytes expected from 3 compressed bytes", "88x"});
  std::filesystem::remove_all(dir);
}

// LZF as PCD binary_compressed stores it: one zero literal, then back references of 264 bytes
// (the longest) to the byte before, so `size` zero bytes take about size / 88 bytes.
std::string lzfZeros(std::size_t size) {
  std::string z(2, '\0');  // literal run of 1: control 0, the byte 0
  for (std::size_t left = size - 1; left > 0;) {
    const std::size_t len = std::min<std::size_t>(left, 264);
    if (len < 3) {
      z += char(len - 1);
      z += std::string(len, '\0');
    } else if (len - 2 < 7) {
      z += char((len - 2) << 5);
      z += '\0';
    } else {
      z += char(0xe0);
      z += char(len - 9);
      z += '\0';
    }
    left -= len;
  }
  return z;
}

std::filesystem::path writeZeroPcd(const std::filesystem::path& path, std::size_t points) {
  const std::string packed = lzfZeros(points * 12);
  std::ofstream(path, std::ios::binary) << pcdHeader(std::to_string(points), "binary_compressed")
                                        << sizeWords(std::uint32_t(packed.size()), std::uint32_t(points * 12)) << packed;
  return path;
}

// A valid file whose points do not fit in the memory there is: an error naming the file, not a
// bare std::bad_alloc. The reader runs in a child process under an address-space limit.
TEST(CloudInput, AllocationFailureNamesTheFile) {
  const auto dir = tempDir();
  const auto small = readCloud(writeZeroPcd(dir / "small.pcd", 1000));
  ASSERT_EQ(small.size(), 1000u) << "the encoding is valid";
  EXPECT_EQ(small.back(), glm::vec4(0, 0, 0, 0));
  // 240 MB decoded and 320 MB of points from a 2.7 MB file, against a limit of 128 MB more than
  // the child has mapped (glibc may keep up to 64 MB of freed heap mapped: a wide margin).
  const auto path = writeZeroPcd(dir / "zeros.pcd", 20000000);
  int pipeFds[2];
  ASSERT_EQ(pipe(pipeFds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipeFds[0]);
    std::ifstream statm("/proc/self/statm");
    std::size_t vmPages = 0;
    statm >> vmPages;
    const rlim_t limit = vmPages * std::size_t(sysconf(_SC_PAGESIZE)) + (128u << 20);
    const rlimit r{limit, limit};
    setrlimit(RLIMIT_AS, &r);
    std::string message = "no error";
    try {
      readCloud(path);
    } catch (const InputError& e) {
      message = e.what();
    } catch (const std::exception& e) {
      message = std::string("not an InputError: ") + e.what();
    }
    if (write(pipeFds[1], message.data(), message.size()) < 0) _exit(2);
    _exit(0);
  }
  close(pipeFds[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(pipeFds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, std::size_t(n));
  close(pipeFds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("out of memory"), std::string::npos) << message;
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

// ROS camera_info with `distortion` as its distortion_model / coefficient lines and `k` as the
// camera matrix.
std::string rosCamera(const std::string& distortion, const std::string& k = "500, 0, 320, 0, 501, 240, 0, 0, 1") {
  return "image_width: 640\nimage_height: 480\ncamera_name: c\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" + k +
         "]\n" + distortion;
}

// The core camera is pinhole radial-tangential without skew: distortion models that reduce to
// it are read, the others (and a skewed camera matrix) are errors naming the file and field.
TEST(CameraInput, DistortionModelsAndSkew) {
  const auto dir = tempDir();
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const std::string d5 = "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.1, 0.01, 0.001, 0.002, 0.003]\n";
  const CameraModel absent = readCameraYaml(write("absent.yaml", rosCamera(d5)));
  EXPECT_EQ(absent.k1, -0.1);
  EXPECT_EQ(absent.k3, 0.003);
  const CameraModel rational = readCameraYaml(
      write("rational.yaml", rosCamera("distortion_model: rational_polynomial\ndistortion_coefficients:\n  rows: 1\n"
                                       "  cols: 8\n  data: [-0.2, 0.05, 0.001, -0.002, 0.004, 0, 0, 0]\n")));
  EXPECT_EQ(rational.k1, -0.2);
  EXPECT_EQ(rational.k2, 0.05);
  EXPECT_EQ(rational.p1, 0.001);
  EXPECT_EQ(rational.p2, -0.002);
  EXPECT_EQ(rational.k3, 0.004);
  const auto rationalK4 =
      write("rational_k4.yaml", rosCamera("distortion_model: rational_polynomial\ndistortion_coefficients:\n  rows: 1\n"
                                          "  cols: 8\n  data: [-0.2, 0.05, 0.001, -0.002, 0.004, 0.01, 0, 0]\n"));
  expectInputErrorMentioning([&] { readCameraYaml(rationalK4); },
                             {rationalK4.string(), "'distortion_coefficients'", "'rational_polynomial'",
                              "k4 k5 k6 = 0.01 0 0"});
  const auto rational5 = write("rational5.yaml", rosCamera("distortion_model: rational_polynomial\n" + d5));
  expectInputErrorMentioning([&] { readCameraYaml(rational5); },
                             {rational5.string(), "'distortion_coefficients'", "5 numbers", "'rational_polynomial'"});
  for (const std::string fisheye : {"equidistant", "fisheye"}) {
    const auto path = write(fisheye + ".yaml", rosCamera("distortion_model: " + fisheye +
                                                         "\ndistortion_coefficients: [0.1, 0.01, 0, 0]\n"));
    expectInputErrorMentioning([&] { readCameraYaml(path); },
                               {path.string(), "'distortion_model'", "'" + fisheye + "'", "not supported"});
  }
  const auto unknown = write("unknown.yaml", rosCamera("distortion_model: radtan\n" + d5));
  expectInputErrorMentioning([&] { readCameraYaml(unknown); },
                             {unknown.string(), "'distortion_model'", "unknown value 'radtan'"});
  const auto rosSkew = write("ros_skew.yaml", rosCamera("distortion_model: plumb_bob\n" + d5,
                                                        "500, 0.5, 320, 0, 501, 240, 0, 0, 1"));
  expectInputErrorMentioning([&] { readCameraYaml(rosSkew); }, {rosSkew.string(), "'camera_matrix'", "skew", "0.5"});
  const auto cvSkew = write("cv_skew.yaml",
                            "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                            "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                            "   data: [ 500., 1.5, 320., 0., 501., 240., 0., 0., 1. ]\n"
                            "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                            "   data: [ -0.1, 0.01, 0.001, 0.002, 0.003 ]\n");
  expectInputErrorMentioning([&] { readCameraYaml(cvSkew); }, {cvSkew.string(), "'camera_matrix'", "skew", "1.5"});
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace thermomap::host
