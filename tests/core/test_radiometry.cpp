// Radiometry: the apparent temperature against the Stefan-Boltzmann mixing written out here in
// long double, its inverse, the slope; and the site emissivity zones' YAML: every shape, the
// first zone winning, bad input naming the file and field, the writer read back exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "core/emissivity_zones.hpp"
#include "core/error.hpp"
#include "core/radiometry.hpp"
#include "support/scratch.hpp"

namespace thermomap {
namespace {

long double mixed(long double surfaceC, long double e, long double reflectedC) {
  const long double ts = surfaceC + 273.15L, tr = reflectedC + 273.15L;
  return std::pow(e * std::pow(ts, 4.0L) + (1 - e) * std::pow(tr, 4.0L), 0.25L) - 273.15L;
}

TEST(Radiometry, ApparentTemperatureIsTheMixedRadiance) {
  for (const double e : {1.0, 0.95, 0.84, 0.3, 0.05})
    for (const double surface : {-20.0, 0.0, 21.5, 80.0})
      for (const double reflected : {-30.0, 5.0, 40.0}) {
        const double apparent = apparentTemperature(surface, e, reflected);
        EXPECT_NEAR(apparent, double(mixed(surface, e, reflected)), 1e-9) << e << " " << surface << " " << reflected;
        EXPECT_NEAR(surfaceTemperature(apparent, e, reflected), surface, 1e-9) << e << " " << surface << " " << reflected;
      }
  // A known value: 20 C at emissivity 0.9 reflecting 0 C reads 18.18 C.
  EXPECT_NEAR(apparentTemperature(20, 0.9, 0), 18.1786, 1e-4);
  EXPECT_DOUBLE_EQ(apparentTemperature(33.25, 1.0, -40), 33.25);
}

TEST(Radiometry, NoSurfaceTemperatureExplainsAReadingBelowTheReflectionAlone) {
  // At emissivity 0.1, reflecting 30 C, the reflection alone reads 26.6 C.
  EXPECT_TRUE(std::isnan(surfaceTemperature(0.0, 0.1, 30.0)));
  EXPECT_FALSE(std::isnan(surfaceTemperature(28.0, 0.1, 30.0)));
}

TEST(Radiometry, SlopeIsTheDerivativeOfTheInverse) {
  for (const double e : {0.95, 0.5, 0.2}) {
    const double a = 15.0, r = -10.0, h = 1e-4;
    const double numeric = (surfaceTemperature(a + h, e, r) - surfaceTemperature(a - h, e, r)) / (2 * h);
    EXPECT_NEAR(surfaceSlope(a, e, r), numeric, 1e-7) << e;
  }
  EXPECT_DOUBLE_EQ(surfaceSlope(12.0, 1.0, -30.0), 1.0);
}

const char* const kSite = R"(emissivity: 0.93
reflected_temperature: 8.5
zones:
  - name: steel tank
    emissivity: 0.3
    reflected_temperature: -5
    cylinder: {a: [10, 0, 0], b: [10, 0, 6], radius: 2}
  - name: turned shed
    emissivity: 0.9
    box: {min: [-2, -1, 0], max: [2, 1, 3], yaw_deg: 90}
  - name: ground
    emissivity: 0.96
    box: {min: [-50, -50, -1], max: [50, 50, 0.01]}
)";

TEST(EmissivityZones, ReadsShapesAndTheFirstZoneWins) {
  const EmissivityZones z = parseEmissivityZones(kSite, "site.yaml");
  ASSERT_EQ(z.zones.size(), 3u);
  EXPECT_EQ(*z.emissivity, 0.93);
  EXPECT_EQ(*z.reflectedC, 8.5);
  EXPECT_EQ(z.zones[0].name, "steel tank");
  EXPECT_EQ(z.zones[0].emissivity, 0.3);
  EXPECT_EQ(*z.zones[0].reflectedC, -5.0);
  EXPECT_FALSE(z.zones[1].reflectedC.has_value());
  // The cylinder: inside its radius and between its end faces.
  EXPECT_EQ(z.find({11.9, 0, 3}), &z.zones[0]);
  EXPECT_EQ(z.find({12.1, 0, 3}), nullptr);
  EXPECT_EQ(z.find({12.1, 0, 3}, 0.2), &z.zones[0]);
  EXPECT_EQ(z.find({10, 0, 6.1}), nullptr);
  // The shed turned 90 degrees about its centre: 2 m wide along y, 1 m along x.
  EXPECT_EQ(z.find({0.5, 1.8, 2}), &z.zones[1]);
  EXPECT_EQ(z.find({1.8, 0.5, 2}), nullptr);
  // Its floor lies in the ground zone too; the shed comes first.
  EXPECT_EQ(z.find({0, 0, 0.005}), &z.zones[1]);
  EXPECT_EQ(z.find({5, 5, 0.0}), &z.zones[2]);
  EXPECT_EQ(z.find({5, 5, 0.5}), nullptr);
}

TEST(EmissivityZones, AnEmptyFileHasNoZones) {
  const EmissivityZones z = parseEmissivityZones("", "empty.yaml");
  EXPECT_TRUE(z.zones.empty());
  EXPECT_FALSE(z.emissivity.has_value());
  EXPECT_FALSE(z.reflectedC.has_value());
}

std::string parseError(const std::string& text) {
  try {
    parseEmissivityZones(text, "site.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

const char* const kShape = "    box: {min: [0, 0, 0], max: [1, 1, 1]}\n";

TEST(EmissivityZones, BadInputNamesTheFileAndField) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"emisivity: 0.9\n", "site.yaml: emisivity: unknown key"},
      {"zones:\n  - emissivity: 0.9\n    colour: red\n" + std::string(kShape), "site.yaml: zones[0].colour: unknown key"},
      {"zones:\n  - emissivity: 0.9\n    box: {min: [0, 0, 0], max: [1, 1, 1], yaw: 3}\n",
       "site.yaml: zones[0].box.yaw: unknown key"},
      {"zones:\n  - emissivity: 0\n" + std::string(kShape), "site.yaml: zones[0].emissivity: must be in (0, 1], not 0"},
      {"zones:\n  - emissivity: 1.2\n" + std::string(kShape), "site.yaml: zones[0].emissivity: must be in (0, 1], not 1.2"},
      {"emissivity: -0.5\n", "site.yaml: emissivity: must be in (0, 1], not -0.5"},
      {"zones:\n  - name: a\n" + std::string(kShape), "site.yaml: zones[0].emissivity: missing"},
      {"zones:\n  - emissivity: 0.9\n    name: lid\n", "site.yaml: zones[0].box: missing: a zone needs a box or a cylinder"},
      {"zones:\n  - emissivity: 0.9\n" + std::string(kShape) + "    cylinder: {a: [0, 0, 0], b: [0, 0, 1], radius: 1}\n",
       "site.yaml: zones[0].cylinder: a zone has one shape"},
      {"zones:\n  - emissivity: 0.9\n    box: {min: [0, 0, 0], max: [1, 0, 1]}\n",
       "site.yaml: zones[0].box.max: must be above min on every axis"},
      {"zones:\n  - emissivity: 0.9\n    box: {max: [1, 1, 1]}\n", "site.yaml: zones[0].box.min: missing"},
      {"zones:\n  - emissivity: 0.9\n    box: {min: [0, 0], max: [1, 1, 1]}\n", "site.yaml: zones[0].box.min: needs 3 numbers"},
      {"zones:\n  - emissivity: 0.9\n    cylinder: {a: [0, 0, 0], b: [0, 0, 1], radius: 0}\n",
       "site.yaml: zones[0].cylinder.radius: must be positive"},
      {"zones:\n  - emissivity: 0.9\n    cylinder: {a: [0, 0, 1], b: [0, 0, 1], radius: 1}\n",
       "site.yaml: zones[0].cylinder.b: must differ from a"},
      {"zones:\n  - emissivity: 0.9\n    cylinder: {a: [0, 0, 0], b: [0, 0, 1]}\n", "site.yaml: zones[0].cylinder.radius: missing"},
      {"reflected_temperature: -300\n", "site.yaml: reflected_temperature: must be a temperature in degrees C above -273.15"},
      {"reflected_temperature: warm\n", "site.yaml: reflected_temperature: has a bad value 'warm'"},
      {"zones: {emissivity: 0.9}\n", "site.yaml: zones: must be a list"},
      {"zones: [\n", "site.yaml: not valid YAML"},
      {"- 1\n- 2\n", "site.yaml: : must be a mapping"},
  };
  for (const Case& c : cases) {
    const std::string what = parseError(c.text);
    EXPECT_EQ(what.rfind(c.expected, 0), 0u) << "got: " << what << "\nfor:\n" << c.text;
  }
}

TEST(EmissivityZones, ReadFromAFileNamesIt) {
  const std::filesystem::path missing = test::scratchFile("radiometry", "missing.yaml");
  try {
    readEmissivityZones(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": cannot open the emissivity zones");
  }
}

TEST(EmissivityZones, WriterRoundTripsExactly) {
  EmissivityZones z;
  z.emissivity = 0.95;
  z.reflectedC = 1.0 / 3.0;
  EmissivityZone pipe;
  pipe.name = "pipe: bare, \"hot\"";
  pipe.emissivity = 0.123456789012345678;
  pipe.reflectedC = -12.000000000000002;
  pipe.shape = ZoneCylinder{{0.1, 0.2, 0.3}, {-4.5, 1e-7, 2.25}, 0.15};
  EmissivityZone wall;
  wall.name = "wall";
  wall.emissivity = 0.9;
  wall.shape = ZoneBox{{-1.5, 2, 0}, {3, 2.2, 4.125}, 37.5};
  z.zones = {pipe, wall};
  const std::filesystem::path path = test::scratchFile("radiometry", "zones.yaml");
  writeEmissivityZones(path, z);
  const EmissivityZones back = readEmissivityZones(path);
  EXPECT_EQ(back.emissivity, z.emissivity);
  EXPECT_EQ(back.reflectedC, z.reflectedC);
  ASSERT_EQ(back.zones.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.zones[i].name, z.zones[i].name);
    EXPECT_EQ(back.zones[i].emissivity, z.zones[i].emissivity);
    EXPECT_EQ(back.zones[i].reflectedC, z.zones[i].reflectedC);
    ASSERT_EQ(back.zones[i].shape.index(), z.zones[i].shape.index());
  }
  const auto& c = std::get<ZoneCylinder>(back.zones[0].shape);
  const auto& c0 = std::get<ZoneCylinder>(pipe.shape);
  EXPECT_EQ(c.a, c0.a);
  EXPECT_EQ(c.b, c0.b);
  EXPECT_EQ(c.radius, c0.radius);
  const auto& b = std::get<ZoneBox>(back.zones[1].shape);
  const auto& b0 = std::get<ZoneBox>(wall.shape);
  EXPECT_EQ(b.min, b0.min);
  EXPECT_EQ(b.max, b0.max);
  EXPECT_EQ(b.yawDeg, b0.yawDeg);
  // A site without defaults writes none, and reads back without them.
  EmissivityZones bare;
  bare.zones = {wall};
  const EmissivityZones bareBack = parseEmissivityZones(emissivityZonesYaml(bare), "bare");
  EXPECT_FALSE(bareBack.emissivity.has_value());
  EXPECT_FALSE(bareBack.reflectedC.has_value());
}

}  // namespace
}  // namespace thermomap
