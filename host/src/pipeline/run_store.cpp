#include "run_store.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/error.hpp"

namespace thermomap::host {

std::unique_ptr<TileStore> makeRunStore(const MapRunOptions& o) {
  const MapStoreConfig& c = o.config.store;
  const std::filesystem::path path = o.out / kRunStoreName;
  if (o.resume) {
    if (!c.onDisk) throw UsageError("map: --resume needs the tile store (map.store is off)");
    auto store = TileStore::open(path, true, c.hostBudgetBytes());
    if (store->meta("finished")) throw InputError(path.string() + ": the run finished; there is nothing to resume");
    return store;
  }
  if (!c.onDisk) return nullptr;
  std::filesystem::create_directories(o.out);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  TileStoreOptions t;
  t.voxelSize = o.config.map.voxelSize;
  t.tileVoxels = std::max(2, static_cast<int>(std::lround(c.tileSize / t.voxelSize)));
  t.cacheBytes = c.hostBudgetBytes();
  t.maxFileBytes = static_cast<std::uint64_t>(c.maxMb * 1048576.0);
  auto store = TileStore::create(path, t);
  if (!o.commandLine.empty()) {
    store->setMeta("command", nlohmann::json(o.commandLine).dump());
    store->setMeta("working_directory", std::filesystem::current_path().string());  // of its relative paths
    store->checkpoint();
  }
  return store;
}

ResumePoint resumePoint(const TileStore& store) {
  ResumePoint p;
  if (const auto jobs = store.meta("checkpoint_jobs")) p.jobs = std::stoull(*jobs);
  if (const auto epoch = store.meta("epoch_ns"); epoch && p.jobs > 0) p.epoch = std::stoll(*epoch);
  p.resident = store.residentRecords();
  return p;
}

ResumableCommand resumableMapCommand(const std::filesystem::path& runDir) {
  const auto store = TileStore::open(runDir / kRunStoreName);
  const std::string name = store->path().string();
  if (store->meta("finished")) throw InputError(name + ": the run finished; there is nothing to resume");
  const auto text = store->meta("command");
  if (!text) throw InputError(name + ": meta.command is missing (the store was not made by thermomap map)");
  ResumableCommand c;
  try {
    c.arguments = nlohmann::json::parse(*text).get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name + ": meta.command: " + e.what());
  }
  c.workingDirectory = store->meta("working_directory").value_or(std::string());
  return c;
}

void markRunFinished(TileStore& store) {
  store.setMeta("finished", "1");
  store.checkpoint();
}

nlohmann::json runStoreJson(const TileStore& store) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(store.path(), ec);
  const auto wal = std::filesystem::file_size(store.path().string() + "-wal", ec);
  return {{"file", store.path().filename().string()},
          {"tiles", store.tiles().size()},
          {"voxels", store.size()},
          {"tile_size_m", store.options().tileVoxels * store.options().voxelSize},
          {"bytes", bytes + (ec ? 0 : wal)},
          {"commits", store.commits()}};
}

std::size_t processPeakRssBytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    unsigned long long kb = 0;
    if (std::sscanf(line.c_str(), "VmHWM: %llu kB", &kb) == 1) return static_cast<std::size_t>(kb) * 1024;
  }
  return 0;
}

}  // namespace thermomap::host
