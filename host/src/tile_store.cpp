#include "host/tile_store.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <set>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "core/error.hpp"
#include "drivers/compression.hpp"
#include "drivers/sqlite_database.hpp"
#include "tile_codec.hpp"

namespace thermomap::host {
namespace {

constexpr int kTileBias = 1 << 15;
// A tile's records decoded in RAM, as the cache counts them (the vector's own bytes).
constexpr std::size_t kCachedRecordBytes = sizeof(gpu::VoxelRecord);
// Decompression bound: a tile holds at most tileVoxels^3 records; a corrupt size field must not
// become a huge allocation, and no real tile comes near 1 GiB.
constexpr std::size_t kTileBytesLimit = std::size_t(1) << 30;

TileKey unpackTile(std::int64_t packed) {
  const auto axis = [&](int shift) { return int((packed >> shift) & 0xffff) - kTileBias; };
  return {axis(0), axis(16), axis(32)};
}

int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

struct CachedTile {
  std::vector<gpu::VoxelRecord> voxels;  // sorted by key
  bool dirty = false;
  std::uint64_t lastUse = 0;
};

// Sorted records with a key more than once become one (mergeVoxel, in their order); returns
// saturated parts.
std::uint64_t mergeDuplicates(std::vector<gpu::VoxelRecord>& sorted) {
  std::uint64_t saturated = 0;
  std::size_t out = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (out > 0 && sorted[out - 1].key == sorted[i].key) saturated += gpu::mergeVoxel(sorted[out - 1], sorted[i]);
    else sorted[out++] = sorted[i];
  }
  sorted.resize(out);
  return saturated;
}

// Merges sorted `add` into sorted `into` (mergeVoxel on equal keys); returns saturated parts.
std::uint64_t mergeSorted(std::vector<gpu::VoxelRecord>& into, const std::vector<gpu::VoxelRecord>& add) {
  std::uint64_t saturated = 0;
  std::vector<gpu::VoxelRecord> out;
  out.reserve(into.size() + add.size());
  std::size_t i = 0, j = 0;
  while (i < into.size() || j < add.size()) {
    if (j == add.size() || (i < into.size() && into[i].key < add[j].key)) {
      out.push_back(into[i++]);
    } else if (i == into.size() || add[j].key < into[i].key) {
      out.push_back(add[j++]);
    } else {
      out.push_back(into[i++]);
      saturated += gpu::mergeVoxel(out.back(), add[j++]);
    }
  }
  into = std::move(out);
  return saturated;
}

}  // namespace

std::int64_t TileKey::packed() const {
  const auto axis = [](int v) { return std::int64_t(std::uint16_t(v + kTileBias)); };
  return axis(x) | (axis(y) << 16) | (axis(z) << 32);
}

struct TileStore::Impl {
  std::filesystem::path path;
  TileStoreOptions options;
  drivers::SqliteDatabase db;
  bool writable;
  std::map<std::int64_t, std::size_t> index;  // every tile: voxels held (on disk or in the cache)
  std::map<std::int64_t, std::size_t> residentIndex;  // the last checkpoint's GPU voxels, by tile
  std::unordered_map<std::int64_t, CachedTile> cache;
  std::size_t cacheBytes = 0, peakCacheBytes = 0, voxelCount = 0;
  std::uint64_t clock = 0, commits = 0;
  bool inTransaction = false;
  // The last checkpoint's writing and commit, on a thread of its own while the map goes on;
  // every other call waits for it first (and rethrows what it threw: a full disk).
  mutable std::future<void> pending;

  void settle() const {
    if (!pending.valid()) return;
    std::future<void> done = std::move(const_cast<std::future<void>&>(pending));
    done.get();
  }

  Impl(const std::filesystem::path& p, int flags, bool canWrite)
      : path(p), db(p.string(), drivers::sqliteUri(p.string(), ""), flags), writable(canWrite) {}

  [[noreturn]] void fail(const std::string& why) const { throw InputError(path.string() + ": " + why); }

  // SQLITE_FULL (a full disk, or maxFileBytes) says so; the store keeps its last commit.
  template <class F>
  void writing(const char* what, F&& f) {
    try {
      f();
    } catch (const drivers::SqliteError& e) {
      if ((e.code() & 0xff) == SQLITE_FULL) {
        if (inTransaction && !sqlite3_get_autocommit(db.handle())) sqlite3_exec(db.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
        inTransaction = false;
        fail(std::string("disk full while ") + what +
             "; the store holds the map as of its last commit and can be resumed");
      }
      throw;
    }
  }

  void begin() {
    if (inTransaction) return;
    db.exec("BEGIN");
    inTransaction = true;
  }

  // A row of `tiles` or `resident`.
  std::vector<gpu::VoxelRecord> readRow(std::int64_t packed, const char* table = "tiles") const {
    drivers::SqliteStatement s(const_cast<drivers::SqliteDatabase&>(db),
                               std::string("SELECT voxels, crc32, data FROM ") + table + " WHERE key = ?");
    s.bind(1, packed);
    const TileKey k = unpackTile(packed);
    const std::string what = path.string() + ": " + (std::string(table) == "tiles" ? "tile" : "resident tile") + " (" +
                             std::to_string(k.x) + ", " + std::to_string(k.y) + ", " + std::to_string(k.z) + ")";
    if (!s.step()) throw InputError(what + ": missing");
    const auto count = static_cast<std::size_t>(s.integer(0));
    const auto crc = static_cast<std::uint32_t>(s.integer(1));
    std::size_t size = 0;
    const std::uint8_t* data = s.blob(2, size);
    std::vector<std::uint8_t> raw;
    try {
      raw = drivers::zstdDecompress(data, size, kTileBytesLimit, what, count * kTileRecordBytes);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + " (the tile is corrupt)");
    }
    if (crc32Of(raw) != crc) throw InputError(what + ": checksum mismatch (the tile is corrupt)");
    return decodeTileRecords(raw, what);
  }

  // Resident rows are rewritten at every checkpoint: the faster zstd level.
  void writeRow(std::int64_t packed, const std::vector<gpu::VoxelRecord>& voxels, const char* table = "tiles") {
    const int level = std::string(table) == "tiles" ? 3 : 1;
    writing("writing a tile", [&] {
      begin();
      if (voxels.empty()) {
        drivers::SqliteStatement s(db, std::string("DELETE FROM ") + table + " WHERE key = ?");
        s.bind(1, packed);
        s.step();
        return;
      }
      const std::vector<std::uint8_t> raw = encodeTileRecords(voxels);
      const std::vector<std::uint8_t> packedBytes = drivers::zstdCompress(raw.data(), raw.size(), level);
      const TileKey k = unpackTile(packed);
      drivers::SqliteStatement s(db, std::string("INSERT OR REPLACE INTO ") + table +
                                         " (key, x, y, z, voxels, crc32, data) VALUES (?, ?, ?, ?, ?, ?, ?)");
      s.bind(1, packed);
      s.bind(2, std::int64_t(k.x));
      s.bind(3, std::int64_t(k.y));
      s.bind(4, std::int64_t(k.z));
      s.bind(5, std::int64_t(voxels.size()));
      s.bind(6, std::int64_t(crc32Of(raw)));
      s.bindBlob(7, packedBytes.data(), packedBytes.size());
      s.step();
    });
  }

  CachedTile& load(std::int64_t packed) {
    auto it = cache.find(packed);
    if (it == cache.end()) {
      CachedTile t;
      if (index.count(packed)) t.voxels = readRow(packed);
      cacheBytes += t.voxels.capacity() * kCachedRecordBytes;
      it = cache.emplace(packed, std::move(t)).first;
    }
    it->second.lastUse = ++clock;
    return it->second;
  }

  // After a tile's voxels changed: the index and the cache's size follow.
  void changed(std::int64_t packed, CachedTile& t, std::size_t bytesBefore) {
    t.dirty = true;
    cacheBytes = cacheBytes - bytesBefore + t.voxels.capacity() * kCachedRecordBytes;
    peakCacheBytes = std::max(peakCacheBytes, cacheBytes);
    const std::size_t before = index.count(packed) ? index[packed] : 0;
    voxelCount = voxelCount - before + t.voxels.size();
    if (t.voxels.empty()) index.erase(packed);
    else index[packed] = t.voxels.size();
  }

  void writeBack(std::int64_t packed, CachedTile& t) {
    if (!t.dirty) return;
    writeRow(packed, t.voxels);
    t.dirty = false;
  }

  // Least recently used tiles leave the cache (written first when changed) until it fits.
  void trim() {
    peakCacheBytes = std::max(peakCacheBytes, cacheBytes);
    while (cacheBytes > options.cacheBytes && !cache.empty()) {
      auto lru = std::min_element(cache.begin(), cache.end(),
                                  [](const auto& a, const auto& b) { return a.second.lastUse < b.second.lastUse; });
      writeBack(lru->first, lru->second);
      cacheBytes -= lru->second.voxels.capacity() * kCachedRecordBytes;
      cache.erase(lru);
    }
  }

  void writeMeta(const std::string& key, const std::string& value) {
    writing("writing the store's metadata", [&] {
      begin();
      drivers::SqliteStatement s(db, "INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)");
      s.bind(1, key);
      s.bind(2, value);
      s.step();
    });
  }

  std::optional<std::string> readMeta(const std::string& key) const {
    drivers::SqliteStatement s(const_cast<drivers::SqliteDatabase&>(db), "SELECT value FROM meta WHERE key = ?");
    s.bind(1, key);
    if (!s.step()) return std::nullopt;
    return s.text(0);
  }

  void configure() {
    db.exec("PRAGMA journal_mode = WAL");
    // In WAL mode a commit survives the process being killed; only a power loss may take the last.
    db.exec("PRAGMA synchronous = NORMAL");
    if (options.maxFileBytes > 0) {
      drivers::SqliteStatement s(db, "PRAGMA page_size");
      s.step();
      const auto pageSize = std::max<std::int64_t>(s.integer(0), 512);
      db.exec("PRAGMA max_page_count = " + std::to_string(std::max<std::uint64_t>(options.maxFileBytes / pageSize, 8)));
    }
  }
};

TileStore::TileStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TileStore::~TileStore() {
  // An unfinished transaction is rolled back by SQLite: the store keeps its last checkpoint.
  try {
    impl_->settle();
  } catch (const std::exception&) {  // a checkpoint that failed: the store keeps the one before
  }
}

std::unique_ptr<TileStore> TileStore::create(const std::filesystem::path& path, const TileStoreOptions& options) {
  if (std::filesystem::exists(path)) throw InputError(path.string() + ": a tile store already exists here");
  if (!(options.voxelSize > 0) || options.tileVoxels < 1 || options.tileVoxels > 4096)
    throw InputError(path.string() + ": voxel size must be positive and tile voxels in [1, 4096]");
  auto impl = std::make_unique<Impl>(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, true);
  impl->options = options;
  impl->configure();
  impl->db.exec("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)");
  for (const char* table : {"tiles", "resident"})
    impl->db.exec(std::string("CREATE TABLE ") + table +
                  " (key INTEGER PRIMARY KEY, x INTEGER NOT NULL, y INTEGER NOT NULL, z INTEGER NOT NULL,"
                  " voxels INTEGER NOT NULL, crc32 INTEGER NOT NULL, data BLOB NOT NULL)");
  impl->writeMeta("schema_version", std::to_string(kTileStoreSchema));
  impl->writeMeta("voxel_size", number(options.voxelSize));
  impl->writeMeta("tile_voxels", std::to_string(options.tileVoxels));
  impl->writeMeta("record_bytes", std::to_string(kTileRecordBytes));
  auto store = std::unique_ptr<TileStore>(new TileStore(std::move(impl)));
  store->checkpoint();
  return store;
}

std::unique_ptr<TileStore> TileStore::open(const std::filesystem::path& path, bool writable, std::size_t cacheBytes) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string() + ": no tile store here");
  auto impl = std::make_unique<Impl>(path, writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY, writable);
  Impl& m = *impl;
  try {
    if (!m.db.hasTable("meta") || !m.db.hasTable("tiles") || !m.db.hasTable("resident"))
      m.fail("not a thermomap tile store (no meta, tiles and resident tables)");
  } catch (const drivers::SqliteError& e) {
    m.fail(std::string("not a thermomap tile store: ") + e.what());
  }
  const auto field = [&](const char* key) {
    const auto v = m.readMeta(key);
    if (!v) m.fail(std::string("meta.") + key + " is missing");
    return *v;
  };
  const int schema = std::atoi(field("schema_version").c_str());
  if (schema > kTileStoreSchema)
    m.fail("schema version " + std::to_string(schema) + " is newer than this thermomap reads (" +
           std::to_string(kTileStoreSchema) + "); open it with a newer thermomap");
  if (schema < 1) m.fail("meta.schema_version '" + field("schema_version") + "' is not a version");
  if (field("record_bytes") != std::to_string(kTileRecordBytes)) m.fail("meta.record_bytes is not " + std::to_string(kTileRecordBytes));
  m.options.voxelSize = std::atof(field("voxel_size").c_str());
  m.options.tileVoxels = std::atoi(field("tile_voxels").c_str());
  m.options.cacheBytes = cacheBytes;
  if (!(m.options.voxelSize > 0) || m.options.tileVoxels < 1) m.fail("meta.voxel_size or meta.tile_voxels is not valid");
  if (writable) m.configure();
  drivers::SqliteStatement s(m.db, "SELECT key, voxels FROM tiles");
  while (s.step()) {
    m.index[s.integer(0)] = static_cast<std::size_t>(s.integer(1));
    m.voxelCount += static_cast<std::size_t>(s.integer(1));
  }
  drivers::SqliteStatement r(m.db, "SELECT key, voxels FROM resident");
  while (r.step()) m.residentIndex[r.integer(0)] = static_cast<std::size_t>(r.integer(1));
  return std::unique_ptr<TileStore>(new TileStore(std::move(impl)));
}

TileKey TileStore::tileOf(std::uint64_t voxelKey) const {
  const glm::ivec3 v = gpu::unpackVoxelKey(voxelKey);
  const int n = impl_->options.tileVoxels;
  return {floorDiv(v.x, n), floorDiv(v.y, n), floorDiv(v.z, n)};
}

std::uint64_t TileStore::add(std::span<const gpu::VoxelRecord> records) {
  Impl& m = *impl_;
  m.settle();
  if (!m.writable) m.fail("opened read only");
  std::map<std::int64_t, std::vector<gpu::VoxelRecord>> byTile;
  for (const gpu::VoxelRecord& r : records) byTile[tileOf(r.key).packed()].push_back(r);
  std::uint64_t saturated = 0;
  for (auto& [packed, add] : byTile) {
    std::stable_sort(add.begin(), add.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
    saturated += mergeDuplicates(add);
    CachedTile& t = m.load(packed);
    const std::size_t before = t.voxels.capacity() * kCachedRecordBytes;
    saturated += mergeSorted(t.voxels, add);
    m.changed(packed, t, before);
    m.trim();
  }
  return saturated;
}

std::vector<gpu::VoxelRecord> TileStore::takeWithin(const Eigen::Vector3d& centre, double radius, std::size_t maxCount,
                                                    std::size_t& leftWithin) {
  Impl& m = *impl_;
  m.settle();
  const double edge = m.options.tileVoxels * m.options.voxelSize;
  std::vector<std::int64_t> candidates;
  for (const auto& [packed, count] : m.index) {
    const TileKey k = unpackTile(packed);
    const Eigen::Vector3d lo(k.x * edge, k.y * edge, k.z * edge), hi = lo + Eigen::Vector3d::Constant(edge);
    const Eigen::Vector3d nearest = centre.cwiseMax(lo).cwiseMin(hi);
    if ((nearest - centre).norm() < radius) candidates.push_back(packed);
  }
  std::vector<std::pair<double, std::uint64_t>> within;
  for (const std::int64_t packed : candidates)
    for (const gpu::VoxelRecord& r : m.load(packed).voxels) {
      const double d = gpu::voxelCentreDistance(r.key, m.options.voxelSize, centre);
      if (d < radius) within.emplace_back(d, r.key);
    }
  gpu::keepNearest(within, maxCount, leftWithin);
  std::unordered_set<std::uint64_t> taken;
  for (const auto& [d, key] : within) taken.insert(key);
  std::vector<gpu::VoxelRecord> out;
  out.reserve(taken.size());
  for (const std::int64_t packed : candidates) {
    CachedTile& t = m.load(packed);
    const std::size_t before = t.voxels.capacity() * kCachedRecordBytes;
    const auto gone = std::stable_partition(t.voxels.begin(), t.voxels.end(),
                                            [&](const gpu::VoxelRecord& r) { return !taken.count(r.key); });
    if (gone == t.voxels.end()) continue;
    out.insert(out.end(), gone, t.voxels.end());
    t.voxels.erase(gone, t.voxels.end());
    t.voxels.shrink_to_fit();
    m.changed(packed, t, before);
  }
  m.trim();
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  return out;
}

std::size_t TileStore::size() const {
  impl_->settle();
  return impl_->voxelCount;
}

void TileStore::forEach(const std::function<void(const gpu::VoxelRecord&)>& visit) const {
  impl_->settle();
  for (const auto& [packed, count] : impl_->index) {
    auto it = impl_->cache.find(packed);
    if (it != impl_->cache.end()) {
      for (const gpu::VoxelRecord& r : it->second.voxels) visit(r);
    } else {
      for (const gpu::VoxelRecord& r : impl_->readRow(packed)) visit(r);
    }
  }
}

void TileStore::checkpoint() {
  Impl& m = *impl_;
  m.settle();
  commitNow();
}

void TileStore::commitNow() {
  Impl& m = *impl_;
  if (!m.writable) return;
  for (auto& [packed, t] : m.cache) m.writeBack(packed, t);
  // Tiles emptied and left the cache already have their rows deleted inside the transaction.
  if (!m.inTransaction) return;
  m.writing("committing", [&] { m.db.exec("COMMIT"); });
  m.inTransaction = false;
  ++m.commits;
}

void TileStore::checkpoint(std::vector<gpu::VoxelRecord> resident) {
  Impl& m = *impl_;
  m.settle();
  if (!m.writable) m.fail("opened read only");
  m.pending = std::async(std::launch::async, [this, records = std::move(resident)]() mutable {
    Impl& w = *impl_;
    std::map<std::int64_t, std::vector<gpu::VoxelRecord>> byTile;
    for (const gpu::VoxelRecord& r : records) byTile[tileOf(r.key).packed()].push_back(r);
    records = {};
    for (const auto& [packed, count] : w.residentIndex)
      if (!byTile.count(packed)) w.writeRow(packed, {}, "resident");
    w.residentIndex.clear();
    for (auto& [packed, tile] : byTile) {
      std::sort(tile.begin(), tile.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
      w.writeRow(packed, tile, "resident");
      w.residentIndex[packed] = tile.size();
    }
    commitNow();
  });
}

std::vector<gpu::VoxelRecord> TileStore::residentRecords() const {
  impl_->settle();
  std::vector<gpu::VoxelRecord> out;
  for (const auto& [packed, count] : impl_->residentIndex) {
    const auto rows = impl_->readRow(packed, "resident");
    out.insert(out.end(), rows.begin(), rows.end());
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  return out;
}

std::size_t TileStore::residentVoxels() const {
  impl_->settle();
  std::size_t n = 0;
  for (const auto& [packed, count] : impl_->residentIndex) n += count;
  return n;
}

const TileStoreOptions& TileStore::options() const { return impl_->options; }
const std::filesystem::path& TileStore::path() const { return impl_->path; }

std::vector<TileKey> TileStore::tiles() const {
  impl_->settle();
  std::set<std::int64_t> keys;
  for (const auto& [packed, count] : impl_->index) keys.insert(packed);
  for (const auto& [packed, count] : impl_->residentIndex) keys.insert(packed);
  std::vector<TileKey> out;
  for (const std::int64_t packed : keys) out.push_back(unpackTile(packed));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<gpu::VoxelRecord> TileStore::readTile(TileKey key) const {
  impl_->settle();
  const std::int64_t packed = key.packed();
  std::vector<gpu::VoxelRecord> out;
  if (auto it = impl_->cache.find(packed); it != impl_->cache.end()) out = it->second.voxels;
  else if (impl_->index.count(packed)) out = impl_->readRow(packed);
  if (impl_->residentIndex.count(packed)) mergeSorted(out, impl_->readRow(packed, "resident"));
  return out;
}

void TileStore::setMeta(const std::string& key, const std::string& value) {
  impl_->settle();
  if (!impl_->writable) impl_->fail("opened read only");
  impl_->writeMeta(key, value);
}

std::optional<std::string> TileStore::meta(const std::string& key) const {
  impl_->settle();
  return impl_->readMeta(key);
}
std::size_t TileStore::peakBytes() const { return impl_->peakCacheBytes; }
std::uint64_t TileStore::commits() const {
  impl_->settle();
  return impl_->commits;
}

}  // namespace thermomap::host
