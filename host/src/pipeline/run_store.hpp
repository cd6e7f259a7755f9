#pragma once
// A run's tile store (DIR/store.sqlite): made for the run from map.store and the budgets, and
// what summary.json says of it (host/store_export.hpp keeps what an export of it needs).
#include <memory>
#include <optional>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "core/time.hpp"
#include "host/mapping_run.hpp"
#include "host/tile_store.hpp"

namespace thermomap::host {

inline constexpr const char* kRunStoreName = "store.sqlite";

// A new store in o.out (an earlier run's store there is replaced; it keeps o.commandLine), or
// with o.resume the killed run's store there; null when map.store is off.
std::unique_ptr<TileStore> makeRunStore(const MapRunOptions& o);
// Where a resumed run starts: the store's last checkpoint.
struct ResumePoint {
  std::uint64_t jobs = 0;
  std::vector<gpu::VoxelRecord> resident;
  std::optional<Nanoseconds> epoch;
};
ResumePoint resumePoint(const TileStore& store);
void markRunFinished(TileStore& store);
nlohmann::json runStoreJson(const TileStore& store);
// The process's peak resident memory (VmHWM), bytes; 0 where /proc does not say.
std::size_t processPeakRssBytes();

}  // namespace thermomap::host
