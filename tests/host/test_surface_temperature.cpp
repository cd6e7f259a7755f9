// Surface temperature per voxel: the conversion against the radiometric formula with the zone's,
// the site's or the pipeline's parameters; the anomaly detector on surface temperatures (bare
// metal reflecting the cold sky is no cold anomaly once its zone is given); the radiometry.*
// pipeline keys; the evaluation's surface and apparent figures against a hand-made scene.ply.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/error.hpp"
#include "core/ply.hpp"
#include "core/radiometry.hpp"
#include "host/anomalies.hpp"
#include "host/map_eval.hpp"
#include "host/map_export.hpp"
#include "host/surface.hpp"
#include "host/surface_temperature.hpp"
#include "support/scratch.hpp"

namespace thermomap::host {
namespace {

constexpr double kVoxel = 0.05;

MapPoint point(float x, float apparent) {
  MapPoint p;
  p.position = {x, 0, 0};
  p.temperature = apparent;
  p.temperatureMin = apparent - 0.5f;
  p.temperatureMax = apparent + 0.5f;
  p.temperatureStd = 0.2f;
  return p;
}

EmissivityZone boxZone(const std::string& name, double e, std::optional<double> reflected, Eigen::Vector3d lo,
                       Eigen::Vector3d hi) {
  EmissivityZone z;
  z.name = name;
  z.emissivity = e;
  z.reflectedC = reflected;
  z.shape = ZoneBox{lo, hi, 0};
  return z;
}

TEST(SurfaceTemperature, EachVoxelWithItsZonesParametersExactly) {
  std::vector<MapPoint> points = {point(0, 15), point(1, 15), point(2, 15), point(3, 15)};
  points[3].temperature = std::numeric_limits<float>::quiet_NaN();
  EmissivityZones site;
  site.reflectedC = -8.0;  // the site's default, for a zone that gives none
  site.zones = {boxZone("metal", 0.25, -20.0, {-0.1, -1, -1}, {0.1, 1, 1}),
                boxZone("glass", 0.84, std::nullopt, {0.9, -1, -1}, {1.1, 1, 1})};
  RadiometryConfig global;
  global.emissivity = 0.9;
  global.reflectedC = 10.0;  // the site's own default wins over this one
  const SurfaceTemperatureReport r = toSurfaceTemperature(points, global, &site, 0.0);
  EXPECT_EQ(r.emissivity, 0.9);
  EXPECT_EQ(r.reflectedC, -8.0);
  EXPECT_FALSE(r.reflectedEstimated);
  EXPECT_EQ(r.zones, 2u);
  EXPECT_EQ(r.voxelsInZones, 2u);
  const struct {
    double e, reflected;
  } expected[] = {{0.25, -20.0}, {0.84, -8.0}, {0.9, -8.0}};
  for (std::size_t i = 0; i < 3; ++i) {
    const MapPoint& p = points[i];
    const auto surface = [&](double a) { return float(surfaceTemperature(a, expected[i].e, expected[i].reflected)); };
    EXPECT_EQ(p.apparentTemperature, 15.0f) << i;
    EXPECT_EQ(p.temperature, surface(15.0)) << i;
    EXPECT_EQ(p.temperatureMin, surface(14.5)) << i;
    EXPECT_EQ(p.temperatureMax, surface(15.5)) << i;
    EXPECT_FLOAT_EQ(p.temperatureStd, float(0.2 * surfaceSlope(15.0, expected[i].e, expected[i].reflected))) << i;
    // Round trip: the camera would read the voxel's apparent temperature of that surface.
    EXPECT_NEAR(apparentTemperature(p.temperature, expected[i].e, expected[i].reflected), 15.0, 1e-4) << i;
  }
  EXPECT_GT(points[0].temperature, 30.0f) << "bare metal reflecting -20 C is far warmer than it reads";
  EXPECT_TRUE(std::isnan(points[3].temperature));
  EXPECT_TRUE(std::isnan(points[3].apparentTemperature));
}

TEST(SurfaceTemperature, AutoReflectedIsTheMedianAndEmissivityOneKeepsTheReading) {
  std::vector<MapPoint> points = {point(0, 10), point(1, 30), point(2, 12), point(3, 11), point(4, 50)};
  const std::vector<MapPoint> before = points;
  const SurfaceTemperatureReport r = toSurfaceTemperature(points, RadiometryConfig{}, nullptr, 0.0);
  EXPECT_TRUE(r.reflectedEstimated);
  EXPECT_EQ(r.reflectedC, 12.0);
  EXPECT_EQ(r.emissivity, 0.95);
  EXPECT_EQ(points[1].temperature, float(surfaceTemperature(30.0, 0.95, 12.0)));
  EXPECT_EQ(points[2].temperature, 12.0f) << "a surface at the reflected temperature reads as it is";

  std::vector<MapPoint> unity = before;
  RadiometryConfig one;
  one.emissivity = 1.0;
  toSurfaceTemperature(unity, one, nullptr, 0.0);
  for (std::size_t i = 0; i < unity.size(); ++i) {
    EXPECT_EQ(unity[i].temperature, before[i].temperature);
    EXPECT_EQ(unity[i].temperatureStd, before[i].temperatureStd);
    EXPECT_EQ(unity[i].apparentTemperature, before[i].temperature);
  }
}

// A voxel record with `celsius` read by the camera in `samples` samples (as tests/host/test_anomalies.cpp).
gpu::VoxelRecord voxel(glm::ivec3 c, double celsius, std::uint32_t samples) {
  gpu::VoxelRecord v;
  v.key = gpu::packVoxelKey(c);
  v.geo = glm::uvec4(1, 512, 512, 512);
  const std::int64_t centi = std::llround(celsius * 100);
  const std::uint64_t sum = std::uint64_t(centi * std::int64_t(samples));
  const std::uint64_t sq = std::uint64_t(centi * centi) * samples;
  v.temp = glm::uvec4(samples, std::uint32_t(sum), std::uint32_t(sq), std::uint32_t(sq >> 32));
  const std::uint32_t key = std::uint32_t(centi) ^ 0x80000000u;
  v.extra = glm::uvec4(~key, key, 0, samples);
  v.time = glm::uvec2(1000, ~2000u);
  return v;
}

// A wall at 20 C (emissivity 0.95) with a bare-metal plate (0.2) on it, both reflecting a sky
// of -5 C: the plate reads some 19 K colder than the wall.
struct ReflectingWall {
  std::vector<MapPoint> points;
  EmissivityZones site;
};

ReflectingWall reflectingWall() {
  constexpr double kSurface = 20.0, kSky = -5.0;
  std::vector<gpu::VoxelRecord> v;
  const auto plate = [](int x, int z) { return x >= 30 && x < 36 && z >= 20 && z < 26; };
  for (int z = 0; z < 60; ++z)
    for (int x = 0; x < 60; ++x)
      v.push_back(voxel({x, 0, z}, apparentTemperature(kSurface, plate(x, z) ? 0.2 : 0.95, kSky), 10));
  ReflectingWall w;
  w.points = compactMap(v, kVoxel);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const MapPoint& p : w.points)
    if (plate(int(std::floor(double(p.position.x) / kVoxel)), int(std::floor(double(p.position.z) / kVoxel)))) {
      lo = lo.cwiseMin(Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
      hi = hi.cwiseMax(Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
    }
  w.site.emissivity = 0.95;
  w.site.reflectedC = kSky;
  w.site.zones = {boxZone("steel plate", 0.2, kSky, lo - Eigen::Vector3d(0.01, 0.1, 0.01), hi + Eigen::Vector3d(0.01, 0.1, 0.01))};
  return w;
}

TEST(SurfaceTemperature, AReflectingMetalPlateIsNoColdAnomalyOnceItsZoneIsGiven) {
  ReflectingWall w = reflectingWall();
  std::vector<MapPoint> global = w.points;
  const SurfaceTemperatureReport r = toSurfaceTemperature(w.points, RadiometryConfig{}, &w.site, 0.5 * kVoxel);
  EXPECT_EQ(r.voxelsInZones, 36u);
  for (const MapPoint& p : w.points) ASSERT_NEAR(p.temperature, 20.0, 0.02);  // the readings' 0.01 K rounding
  EXPECT_TRUE(findAnomalies(w.points, localSurfaces(w.points, kVoxel), kVoxel, AnomalyConfig{}).empty());

  // Without the zone the plate is what the camera makes of it: a cold patch.
  RadiometryConfig sky;
  sky.reflectedC = -5.0;
  toSurfaceTemperature(global, sky, nullptr, 0.5 * kVoxel);
  const std::vector<Anomaly> found = findAnomalies(global, localSurfaces(global, kVoxel), kVoxel, AnomalyConfig{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].kind, "cold");
  EXPECT_EQ(found[0].voxels, 36);
}

TEST(SurfaceTemperature, PipelineRadiometryKeys) {
  const PipelineConfig c = parsePipelineYaml("radiometry:\n  emissivity: 0.9\n  reflected_temperature: -12.5\n", "p.yaml");
  EXPECT_EQ(c.radiometry.emissivity, 0.9);
  EXPECT_EQ(c.radiometry.reflectedC, -12.5);
  const PipelineConfig a = parsePipelineYaml("radiometry:\n  reflected_temperature: auto\n", "p.yaml");
  EXPECT_FALSE(a.radiometry.reflectedC.has_value());
  EXPECT_EQ(a.radiometry.emissivity, 0.95);
  const auto error = [](const std::string& text) {
    try {
      parsePipelineYaml(text, "p.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("radiometry:\n  emissivity: 0\n"), "p.yaml: radiometry.emissivity: must be in (0, 1]");
  EXPECT_EQ(error("radiometry:\n  reflected_temperature: warm\n").rfind("p.yaml: radiometry.reflected_temperature: has a bad value 'warm'", 0), 0u);
  EXPECT_EQ(error("radiometry:\n  reflected_temperature: -300\n"),
            "p.yaml: radiometry.reflected_temperature: must be above -273.15 degrees C (or auto)");
  EXPECT_EQ(error("radiometry:\n  transmission: 0.9\n"), "p.yaml: radiometry.transmission: unknown key");
}

// A truth folder: one 10 m square at y = 0 whose surface is at 20 C and reads 18 C, no planted
// anomalies, no trajectory.
std::filesystem::path squareTruth() {
  const std::filesystem::path dir = test::scratchFile("surface_temperature", "truth");
  std::filesystem::create_directories(dir);
  using ply::Type;
  ply::Element vertex{"vertex", 4, {}};
  for (const char* name : {"x", "y", "z", "temperature", "apparent_temperature"})
    vertex.properties.push_back({name, Type::Float32, std::nullopt});
  for (const char* name : {"seen_red", "seen_green", "seen_blue"}) vertex.properties.push_back({name, Type::UInt8, std::nullopt});
  const ply::Element face{"face", 2, {{"vertex_indices", Type::Int32, Type::UInt8}}};
  ply::write(dir / "scene.ply", {ply::Format::BinaryLittleEndian, {}, {vertex, face}}, [](ply::RowWriter& w) {
    for (const auto& [x, z] : {std::pair{0.f, 0.f}, {10.f, 0.f}, {0.f, 10.f}, {10.f, 10.f}})
      w.put(x).put(0.0f).put(z).put(20.0f).put(18.0f).put(std::uint8_t(100)).put(std::uint8_t(100)).put(std::uint8_t(100));
    w.putList({0, 1, 2});
    w.putList({1, 3, 2});
  });
  std::ofstream(dir / "anomalies_truth.json") << R"({"anomalies": []})";
  return dir;
}

TEST(SurfaceTemperature, EvaluationScoresSurfaceAndApparentTemperatureApart) {
  const std::filesystem::path truth = squareTruth();
  std::vector<MapPoint> map(4);
  const float surface[] = {20.4f, 19.2f, 18.1f, 21.5f}, apparent[] = {18.1f, 18.0f, 18.1f, 16.5f};
  for (std::size_t i = 0; i < map.size(); ++i) {
    map[i].position = {1.0f + float(i), 0.0f, 5.0f};
    map[i].temperature = surface[i];
    map[i].apparentTemperature = apparent[i];
  }
  const Accuracy a = evaluate(map, {}, nullptr, truth);
  EXPECT_EQ(a.temperatureVoxels, 4u);
  EXPECT_DOUBLE_EQ(a.temperatureWithin1K, 0.5);  // 20.4 and 19.2 against 20
  EXPECT_DOUBLE_EQ(a.apparentWithin1K, 0.75);    // all but 16.5 against 18
  const nlohmann::json j = accuracyJson(a);
  EXPECT_EQ(j["temperature_within_1k"], 0.5);
  EXPECT_EQ(j["apparent_within_1k"], 0.75);
}

}  // namespace
}  // namespace thermomap::host
