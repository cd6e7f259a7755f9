#include "host/store_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <unordered_map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/emissivity_zones.hpp"
#include "core/error.hpp"
#include "host/isolated_voxels.hpp"
#include "host/levelling.hpp"
#include "host/map_export.hpp"
#include "host/surface.hpp"
#include "host/surface_temperature.hpp"

namespace thermomap::host {
namespace {

// Voxels of the neighbouring tiles within this many voxels of a tile: the isolated filter (1),
// the surfaces (1) and their coherence (1), the wide refinement (3) and its coherence (3) reach
// at most this far from a voxel.
constexpr int kHaloVoxels = 9;

std::string matrixText(const Eigen::Matrix3d& m) {
  std::ostringstream out;
  out.precision(17);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out << (r || c ? " " : "") << m(r, c);
  return out.str();
}

// A store's decoded tiles, the least recently used leaving past kBytes: each tile is a halo of
// up to 26 others, which then come from RAM rather than being read and decompressed again.
class TileReader {
 public:
  explicit TileReader(const TileStore& store) : store_(store) {}
  const TileStore& store() const { return store_; }

  std::shared_ptr<const std::vector<gpu::VoxelRecord>> tile(TileKey key) {
    const std::int64_t packed = key.packed();
    auto it = tiles_.find(packed);
    if (it == tiles_.end()) {
      auto records = std::make_shared<const std::vector<gpu::VoxelRecord>>(store_.readTile(key));
      bytes_ += records->size() * sizeof(gpu::VoxelRecord);
      it = tiles_.emplace(packed, Cached{std::move(records), 0}).first;
    }
    it->second.lastUse = ++clock_;
    auto records = it->second.records;
    while (bytes_ > kBytes && tiles_.size() > 1) {
      auto lru = std::min_element(tiles_.begin(), tiles_.end(),
                                  [](const auto& a, const auto& b) { return a.second.lastUse < b.second.lastUse; });
      bytes_ -= lru->second.records->size() * sizeof(gpu::VoxelRecord);
      tiles_.erase(lru);
    }
    return records;
  }

 private:
  static constexpr std::size_t kBytes = std::size_t(256) << 20;
  struct Cached {
    std::shared_ptr<const std::vector<gpu::VoxelRecord>> records;
    std::uint64_t lastUse;
  };
  const TileStore& store_;
  std::unordered_map<std::int64_t, Cached> tiles_;
  std::size_t bytes_ = 0;
  std::uint64_t clock_ = 0;
};

// The tile's voxels and those of its neighbours within the halo, with a flag for the tile's own.
std::vector<gpu::VoxelRecord> withHalo(TileReader& reader, TileKey tile, std::vector<char>& own) {
  const int n = reader.store().options().tileVoxels;
  const glm::ivec3 lo(tile.x * n - kHaloVoxels, tile.y * n - kHaloVoxels, tile.z * n - kHaloVoxels);
  const glm::ivec3 hi = lo + glm::ivec3(n + 2 * kHaloVoxels);  // exclusive
  std::vector<gpu::VoxelRecord> out = *reader.tile(tile);
  own.assign(out.size(), 1);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy && !dz) continue;
        for (const gpu::VoxelRecord& r : *reader.tile({tile.x + dx, tile.y + dy, tile.z + dz})) {
          const glm::ivec3 v = gpu::unpackVoxelKey(r.key);
          if (glm::all(glm::greaterThanEqual(v, lo)) && glm::all(glm::lessThan(v, hi))) {
            out.push_back(r);
            own.push_back(0);
          }
        }
      }
  // compactMap leaves out voxels without points: so do the flags.
  std::size_t k = 0;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (out[i].geo.x != 0) {
      out[k] = out[i];
      own[k++] = own[i];
    }
  out.resize(k);
  own.resize(k);
  return out;
}

// The flags of the points removeIsolatedVoxels kept (it keeps their order; centroids are unique).
void followRemoval(const std::vector<MapPoint>& before, const std::vector<MapPoint>& after, std::vector<char>& own) {
  std::vector<char> kept;
  kept.reserve(after.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < before.size() && j < after.size(); ++i)
    if (before[i].position == after[j].position) {
      kept.push_back(own[i]);
      ++j;
    }
  own = std::move(kept);
}

// The tile's points as the run's buildMap made them (anomalies aside).
std::vector<MapPoint> tilePoints(TileReader& reader, TileKey tile, const StoredMapFacts& facts,
                                 const EmissivityZones* zones) {
  const double vs = reader.store().options().voxelSize;
  std::vector<char> own;
  std::vector<MapPoint> points = compactMap(withHalo(reader, tile, own), vs);
  if (facts.isolated.maxPoints > 0) {
    const std::vector<MapPoint> before = points;
    removeIsolatedVoxels(points, vs, facts.isolated);
    followRemoval(before, points, own);
  }
  const std::vector<LocalSurface> surfaces = localSurfaces(points, vs);
  if (facts.refineCentroids) refineCentroids(points, surfaces, vs);
  toSurfaceTemperature(points, facts.radiometry, zones, 0.0, facts.R_G_W);
  levelPoints(facts.R_G_W, points);
  std::vector<MapPoint> mine;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (own[i]) mine.push_back(points[i]);
  return mine;
}

}  // namespace

void writeStoredMapFacts(TileStore& store, const StoredMapFacts& f) {
  store.setMeta("levelling", matrixText(f.R_G_W));
  store.setMeta("epoch_ns", std::to_string(f.epoch));
  nlohmann::json map = {{"refine_centroids", f.refineCentroids},
                        {"isolated_max_points", f.isolated.maxPoints},
                        {"isolated_min_neighbours", f.isolated.minNeighbours},
                        {"emissivity", f.radiometry.emissivity},
                        {"reflected_temperature", f.radiometry.reflectedC ? nlohmann::json(*f.radiometry.reflectedC)
                                                                           : nlohmann::json(nullptr)}};
  store.setMeta("map_export", map.dump());
  store.setMeta("emissivity_zones", f.zonesYaml);
  store.checkpoint();
}

StoredMapFacts readStoredMapFacts(const TileStore& store) {
  StoredMapFacts f;
  const std::string name = store.path().string();
  const auto bad = [&](const std::string& key, const std::string& why) { throw InputError(name + ": meta." + key + ": " + why); };
  if (const auto text = store.meta("levelling")) {
    std::istringstream in(*text);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (!(in >> f.R_G_W(r, c)) || !std::isfinite(f.R_G_W(r, c))) bad("levelling", "not nine numbers");
  }
  if (const auto text = store.meta("epoch_ns")) f.epoch = std::atoll(text->c_str());
  if (const auto text = store.meta("map_export")) {
    try {
      const nlohmann::json j = nlohmann::json::parse(*text);
      f.refineCentroids = j.at("refine_centroids").get<bool>();
      f.isolated.maxPoints = j.at("isolated_max_points").get<std::uint32_t>();
      f.isolated.minNeighbours = j.at("isolated_min_neighbours").get<int>();
      f.radiometry.emissivity = j.at("emissivity").get<double>();
      if (!j.at("reflected_temperature").is_null()) f.radiometry.reflectedC = j.at("reflected_temperature").get<double>();
    } catch (const nlohmann::json::exception& e) {
      bad("map_export", e.what());
    }
  }
  if (const auto text = store.meta("emissivity_zones")) f.zonesYaml = *text;
  return f;
}

StoreExportResult exportStore(const std::filesystem::path& storePath, const std::filesystem::path& out,
                              const std::optional<Eigen::AlignedBox3d>& box) {
  const auto store = TileStore::open(storePath);
  const StoredMapFacts facts = readStoredMapFacts(*store);
  std::optional<EmissivityZones> zones;
  if (!facts.zonesYaml.empty()) zones = parseEmissivityZones(facts.zonesYaml, storePath.string() + ": meta.emissivity_zones");
  // The points go to a spool file first: the map files' headers give the count.
  const std::filesystem::path spool = out.string() + ".points.tmp";
  StoreExportResult result;
  bool withColoured = false;
  {
    std::ofstream s(spool, std::ios::binary | std::ios::trunc);
    if (!s) throw InputError("cannot write '" + spool.string() + "'");
    TileReader reader(*store);
    for (const TileKey& tile : store->tiles()) {
      ++result.tiles;
      for (const MapPoint& p : tilePoints(reader, tile, facts, zones ? &*zones : nullptr)) {
        if (box && !box->contains(Eigen::Vector3d(p.position.x, p.position.y, p.position.z))) continue;
        withColoured = withColoured || p.rgbSampled.has_value();
        s.write(reinterpret_cast<const char*>(&p), sizeof p);
        ++result.points;
      }
    }
    if (!s) throw InputError("cannot write '" + spool.string() + "' (disk full?)");
  }
  try {
    writeMapStreamed(out, result.points, withColoured, [&](const std::function<void(const MapPoint&)>& visit) {
      std::ifstream s(spool, std::ios::binary);
      MapPoint p;
      while (s.read(reinterpret_cast<char*>(&p), sizeof p)) visit(p);
    });
  } catch (...) {
    std::filesystem::remove(spool);
    throw;
  }
  std::filesystem::remove(spool);
  return result;
}

}  // namespace thermomap::host
