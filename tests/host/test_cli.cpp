// The command-line program as a user runs it: output and exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/run_cli.hpp"

namespace {

using thermomap::test::CliResult;

CliResult run(const std::string& args, const std::string& environment = {}) {
  return thermomap::test::runThermomap(args, environment);
}

TEST(Cli, DevicesListsTheSelectedDeviceWithFeaturesAndLimits) {
  const CliResult r = run("devices");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("llvmpipe"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[selected]"), std::string::npos) << r.output;
  for (const char* key : {"maxStorageBufferRange", "maxPushConstantsSize", "subgroup size", "shaderBufferInt64Atomics",
                          "16-bit storage", "work groups"})
    EXPECT_NE(r.output.find(key), std::string::npos) << key << " missing in:\n" << r.output;
}

TEST(Cli, DeviceFlagSelectsByIndexAndRejectsUnknownNames) {
  EXPECT_EQ(run("--device 0 devices").code, 0);
  const CliResult bad = run("--device no-such-gpu devices");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("no Vulkan device matches 'no-such-gpu'"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("llvmpipe"), std::string::npos) << "the error should list the devices: " << bad.output;
}

TEST(Cli, UsageErrorsExitWithTwoAndHelpWithZero) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("--no-such-flag devices").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  const CliResult help = run("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.output.find("devices"), std::string::npos) << help.output;
  const CliResult devicesHelp = run("devices --help");
  EXPECT_EQ(devicesHelp.code, 0);
  EXPECT_NE(devicesHelp.output.find("List the Vulkan devices"), std::string::npos) << devicesHelp.output;
}

TEST(Cli, NoVulkanDriverIsOneClearLine) {
  const CliResult r = run("devices", "VK_DRIVER_FILES=/nonexistent.json VK_ICD_FILENAMES=/nonexistent.json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("vkCreateInstance failed: VK_ERROR_INCOMPATIBLE_DRIVER"), std::string::npos) << r.output;
}

TEST(Cli, UnknownFeatureInThermomapDisableIsAUsageError) {
  const CliResult bad = run("devices", "THERMOMAP_DISABLE=warp-drive");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("THERMOMAP_DISABLE: unknown feature 'warp-drive'"), std::string::npos) << bad.output;
}

// map's radiometric flags and emissivity zones are read before anything is simulated or opened.
TEST(Cli, MapRadiometryFlagsAndSiteAreCheckedBeforeTheRun) {
  const std::string out = " --out " + (std::filesystem::temp_directory_path() / "thermomap_cli_radiometry").string();
  const CliResult e = run("map --emissivity 1.5" + out);
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.output.find("map: --emissivity must be in (0, 1]"), std::string::npos) << e.output;
  const CliResult t = run("map --reflected-temperature warm" + out);
  EXPECT_EQ(t.code, 2);
  EXPECT_NE(t.output.find("map: --reflected-temperature must be degrees C above -273.15 or auto, not 'warm'"),
            std::string::npos) << t.output;
  const std::filesystem::path site = std::filesystem::temp_directory_path() / "thermomap_cli_zones.yaml";
  std::ofstream(site) << "zones:\n  - {name: tank, emissivity: 2, cylinder: {a: [0, 0, 0], b: [0, 0, 1], radius: 1}}\n";
  const CliResult z = run("map --site " + site.string() + out);
  EXPECT_EQ(z.code, 1);
  EXPECT_NE(z.output.find(site.string() + ": zones[0].emissivity: must be in (0, 1], not 2"), std::string::npos) << z.output;
  const CliResult missing = run("map --site /nonexistent/zones.yaml" + out);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("/nonexistent/zones.yaml: cannot open the emissivity zones"), std::string::npos)
      << missing.output;
  std::filesystem::remove(site);
}

// A sequence simulated in memory is scored with its scene's emissivity zones, as a cached one is
// with the emissivity_zones.yaml beside it; --site none leaves every voxel to the global values.
TEST(Cli, MapInMemoryTakesTheScenesEmissivityZones) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "thermomap_cli_scene_zones";
  for (const std::string site : {"", " --site none"}) {
    SCOPED_TRACE(site);
    std::filesystem::remove_all(out);
    const CliResult r = run("map --in-memory --scene plaza --duration 1 --no-snapshots" + site + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json radiometry = nlohmann::json::parse(std::ifstream(out / "summary.json"))["radiometry"];
    if (site.empty()) {
      EXPECT_EQ(radiometry["site"], "scene plaza");
      EXPECT_GT(radiometry["zones"].get<int>(), 10);
    } else {
      EXPECT_TRUE(radiometry["site"].is_null()) << radiometry.dump();
      EXPECT_EQ(radiometry["zones"], 0);
    }
  }
  std::filesystem::remove_all(out);
}

}  // namespace
