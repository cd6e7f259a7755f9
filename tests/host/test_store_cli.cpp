// A run through its tile store as a user runs it: the same map as a run with the store in RAM,
// on a run that evicts and restores many tiles; `export STORE` gives map.ply's points; a full
// disk stops the run with a clear message and leaves a store that opens.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <tuple>

#include "host/map_export.hpp"
#include "host/tile_store.hpp"
#include "support/run_cli.hpp"

namespace thermomap::host {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

const fs::path kRoot = fs::temp_directory_path() / "thermomap_store_cli";

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json summaryOf(const fs::path& dir) { return nlohmann::json::parse(readAll(dir / "summary.json")); }

// A short walk whose active region is 5 m with 4 m tiles, updated every third scan: voxels
// leave and come back all the time.
fs::path smallRegionConfig(const std::string& extra = "") {
  fs::create_directories(kRoot);
  const fs::path p = kRoot / ("pipeline" + std::to_string(extra.size()) + ".yaml");
  std::ofstream(p) << "map:\n  active_radius: 5\n  active_region_every: 3\n  evict_min_share: 0\n  tile_size: 4\n" << extra;
  return p;
}

CliResult mapRun(const fs::path& out, const std::string& flags) {
  fs::remove_all(out);
  return test::runThermomap("map --in-memory --scene plaza --duration 4 --no-snapshots --cache " + (kRoot / "cache").string() +
                            " --out " + out.string() + " " + flags);
}

std::vector<MapPoint> sortedByPosition(std::vector<MapPoint> v) {
  std::sort(v.begin(), v.end(), [](const MapPoint& a, const MapPoint& b) {
    return std::tie(a.position.x, a.position.y, a.position.z) < std::tie(b.position.x, b.position.y, b.position.z);
  });
  return v;
}

bool sameFloat(float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); }

TEST(StoreCli, ARunThroughItsStoreMapsAsOneInRamAndExportsTheSameMap) {
  const fs::path config = smallRegionConfig();
  const fs::path tiled = kRoot / "tiled", ram = kRoot / "ram";
  const CliResult a = mapRun(tiled, "--config " + config.string());
  ASSERT_EQ(a.code, 0) << a.output;
  const CliResult b = mapRun(ram, "--config " + config.string() + " --no-store");
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_FALSE(fs::exists(ram / "store.sqlite"));

  const nlohmann::json s = summaryOf(tiled), r = summaryOf(ram);
  EXPECT_GT(s["counters"]["evicted_voxels"].get<std::size_t>(), 50000u);
  // Few come back in four seconds of walking (test_tile_store streams tens of thousands back).
  EXPECT_GT(s["counters"]["restored_voxels"].get<std::size_t>(), 100u);
  EXPECT_EQ(s["counters"]["evicted_voxels"], r["counters"]["evicted_voxels"]);
  EXPECT_EQ(s["counters"]["restored_voxels"], r["counters"]["restored_voxels"]);
  EXPECT_GT(s["store"]["tiles"].get<std::size_t>(), 20u);
  EXPECT_EQ(s["store"]["voxels"], s["counters"]["voxels"]);
  EXPECT_GT(s["map_memory"]["peak_gpu_bytes"].get<std::size_t>(), 0u);
  EXPECT_GT(s["map_memory"]["peak_host_bytes"].get<std::size_t>(), 0u);
  EXPECT_LE(s["map_memory"]["peak_host_bytes"].get<std::size_t>(), s["map_memory"]["host_budget_bytes"].get<std::size_t>());
  // Voxel for voxel: the same bytes.
  EXPECT_TRUE(readAll(tiled / "map.ply") == readAll(ram / "map.ply")) << "map.ply differs between the store and RAM";

  // The store, exported alone, gives map.ply's points (in tile order; anomaly ids aside).
  const CliResult e = test::runThermomap("export " + (tiled / "store.sqlite").string() + " --out " + (kRoot / "exported.ply").string());
  ASSERT_EQ(e.code, 0) << e.output;
  const auto exported = sortedByPosition(readMapPly(kRoot / "exported.ply"));
  const auto mapped = sortedByPosition(readMapPly(tiled / "map.ply"));
  ASSERT_EQ(exported.size(), mapped.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < mapped.size(); ++i) {
    const MapPoint &x = exported[i], &y = mapped[i];
    differ += !(x.position == y.position && x.rgb == y.rgb && sameFloat(x.temperature, y.temperature) &&
                sameFloat(x.apparentTemperature, y.apparentTemperature) && x.observations == y.observations &&
                x.points == y.points && sameFloat(x.hotProbability, y.hotProbability));
  }
  EXPECT_EQ(differ, 0u);

  // A box: only the points inside it.
  const CliResult boxed = test::runThermomap("export " + tiled.string() + " --out " + (kRoot / "box.pcd").string() +
                                             " --box -3 -3 -5 3 3 5");
  ASSERT_EQ(boxed.code, 0) << boxed.output;
  const std::size_t inside = std::size_t(std::count_if(mapped.begin(), mapped.end(), [](const MapPoint& p) {
    return std::abs(p.position.x) <= 3 && std::abs(p.position.y) <= 3 && std::abs(p.position.z) <= 5;
  }));
  EXPECT_GT(inside, 1000u);
  EXPECT_NE(boxed.output.find("export: " + std::to_string(inside) + " points"), std::string::npos) << boxed.output;
}

TEST(StoreCli, AFullDiskStopsTheRunWithAClearMessageAndTheStoreStillOpens) {
  const fs::path out = kRoot / "full";
  const CliResult r = mapRun(out, "--config " + smallRegionConfig("  store_max_mb: 3\n").string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find((out / "store.sqlite").string() + ": disk full"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("can be resumed"), std::string::npos) << r.output;
  // The map of the last checkpoint that fitted.
  const auto store = TileStore::open(out / "store.sqlite");
  std::size_t held = 0;
  for (const TileKey& k : store->tiles()) held += store->readTile(k).size();
  EXPECT_GT(held, 10000u);
  EXPECT_FALSE(store->meta("finished").has_value());
}

// Waits until the run's store has checkpointed at least `jobs` submissions, then kills it.
void killAfterCheckpoint(pid_t child, const fs::path& out, std::uint64_t jobs) {
  for (int i = 0; i < 600; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    try {
      const auto store = TileStore::open(out / "store.sqlite");
      const auto done = store->meta("checkpoint_jobs");
      if (done && std::stoull(*done) >= jobs) break;
    } catch (const std::exception&) {  // not made yet
    }
  }
  EXPECT_EQ(test::stopChild(child, SIGKILL), -1) << "the run ended before it was killed";
}

// SIGKILL twice in a run, each after a checkpoint: the store opens and exports the map of its
// last checkpoint, `map --resume DIR` goes on (killed again), and the final map.ply is the
// same, byte for byte, as that of a run never killed.
TEST(StoreCli, ARunKilledAndResumedEndsWithTheMapOfARunNeverKilled) {
  const std::string flags = "--config " + smallRegionConfig().string();
  const fs::path whole = kRoot / "never_killed", out = kRoot / "killed";
  ASSERT_EQ(mapRun(whole, flags).code, 0);
  fs::remove_all(out);
  fs::create_directories(out);
  // Started in kRoot with relative paths: a resume from anywhere finds them.
  const std::vector<std::string> command = {"map", "--in-memory", "--scene", "plaza", "--duration", "4", "--no-snapshots",
                                            "--cache", "cache", "--out", "killed", "--config",
                                            smallRegionConfig().filename().string()};
  const fs::path here = fs::current_path();
  fs::current_path(kRoot);
  const pid_t first = test::startThermomap(command, out / "stderr1.txt");
  fs::current_path(here);
  killAfterCheckpoint(first, out, 8);
  {
    const auto store = TileStore::open(out / "store.sqlite");
    EXPECT_FALSE(store->meta("finished").has_value());
    EXPECT_GT(store->residentVoxels(), 1000u);
  }
  const CliResult e = test::runThermomap("export " + out.string() + " --out " + (kRoot / "killed.ply").string());
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_GT(readMapPly(kRoot / "killed.ply").size(), 10000u);
  killAfterCheckpoint(test::startThermomap({"map", "--resume", out.string()}, out / "stderr2.txt"), out, 20);
  const CliResult last = test::runThermomap("map --resume " + out.string());
  ASSERT_EQ(last.code, 0) << last.output;
  EXPECT_TRUE(readAll(out / "map.ply") == readAll(whole / "map.ply")) << "the resumed run's map.ply differs";
  const CliResult again = test::runThermomap("map --resume " + out.string());
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.output.find("the run finished; there is nothing to resume"), std::string::npos) << again.output;
}

// A GPU budget far below the map (16 MiB: 65536 slots, 49k voxels at max_load, for a map of
// 230k): the active region shrinks to keep room, nothing is dropped, and the map holds the same
// voxels as a run without a budget.
TEST(StoreCli, AGpuBudgetBelowTheMapKeepsTheTableWithinItAndDropsNothing) {
  const fs::path budget = kRoot / "budget", free = kRoot / "no_budget";
  const CliResult a = mapRun(budget, "--gpu-budget-mb 16");
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(mapRun(free, "").code, 0);
  const nlohmann::json s = summaryOf(budget), r = summaryOf(free);
  EXPECT_EQ(s["map_memory"]["gpu_budget_bytes"], 16u << 20);
  EXPECT_LE(s["map_memory"]["peak_gpu_bytes"].get<std::size_t>(), 16u << 20);
  EXPECT_EQ(s["map_memory"]["slots"], 65536);
  EXPECT_GT(s["counters"]["active_region_shrinks"].get<int>(), 0);
  EXPECT_EQ(s["counters"]["map_dropped_points"], 0);
  EXPECT_EQ(s["counters"]["voxels"], r["counters"]["voxels"]);
  EXPECT_GT(r["map_memory"]["peak_gpu_bytes"].get<std::size_t>(), 4 * (16u << 20));
}

TEST(StoreCli, ResumeNeedsAStoreMadeByMap) {
  const CliResult none = test::runThermomap("map --resume " + (kRoot / "no_such_run").string());
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.output.find("no_such_run/store.sqlite: no tile store here"), std::string::npos) << none.output;
}

TEST(StoreCli, ExportOfAStoreChecksItsArguments) {
  const CliResult box = test::runThermomap("export /nonexistent/store.sqlite --out x.ply --box 1 2 3");
  EXPECT_EQ(box.code, 2) << box.output;
  const CliResult missing = test::runThermomap("export /nonexistent/store.sqlite --out " + (kRoot / "x.ply").string());
  EXPECT_EQ(missing.code, 1) << missing.output;
  EXPECT_NE(missing.output.find("/nonexistent/store.sqlite: no tile store here"), std::string::npos) << missing.output;
  fs::create_directories(kRoot / "empty_run");
  const CliResult noStore = test::runThermomap("export " + (kRoot / "empty_run").string() + " --out " + (kRoot / "x.ply").string());
  EXPECT_EQ(noStore.code, 1) << noStore.output;
  EXPECT_NE(noStore.output.find("no store.sqlite in this folder"), std::string::npos) << noStore.output;
}

}  // namespace
}  // namespace thermomap::host
