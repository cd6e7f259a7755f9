#include "run_store.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/error.hpp"

namespace thermomap::host {

std::unique_ptr<TileStore> makeRunStore(const MapRunOptions& o) {
  const MapStoreConfig& c = o.config.store;
  if (!c.onDisk) return nullptr;
  std::filesystem::create_directories(o.out);
  const std::filesystem::path path = o.out / kRunStoreName;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  TileStoreOptions t;
  t.voxelSize = o.config.map.voxelSize;
  t.tileVoxels = std::max(2, static_cast<int>(std::lround(c.tileSize / t.voxelSize)));
  t.cacheBytes = c.hostBudgetBytes();
  t.maxFileBytes = static_cast<std::uint64_t>(c.maxMb * 1048576.0);
  return TileStore::create(path, t);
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
