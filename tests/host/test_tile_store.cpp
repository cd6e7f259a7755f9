// The tile store (host/tile_store.hpp): the same voxels in and out as the RAM store, through a
// small cache and across reopening; bad stores (newer schema, corrupt tile, not a store), a full
// disk and a process killed while writing; and a GPU voxel map streaming through it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "core/error.hpp"
#include "gpu/stream.hpp"
#include "gpu/voxel_store.hpp"
#include "host/tile_store.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::host {
namespace {

namespace fs = std::filesystem;
using gpu::VoxelRecord;

// Voxels spread over a few tiles (5 cm voxels, 16 m tiles): 40 m x 40 m x 4 m around the origin.
std::vector<VoxelRecord> randomVoxels(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> xy(-400, 400), z(-40, 40);
  std::uniform_int_distribution<std::uint32_t> v(1, 5000);
  std::vector<VoxelRecord> out(n);
  for (auto& r : out) {
    r.key = gpu::packVoxelKey({xy(rng), xy(rng), z(rng)});
    r.geo = {v(rng), v(rng), v(rng), v(rng)};
    r.colour = {v(rng), v(rng), v(rng), v(rng)};
    r.temp = {v(rng), v(rng), v(rng), 0};
    r.extra = {~v(rng), v(rng), v(rng) % 7, v(rng) % 9};
    r.time = {v(rng), ~(v(rng) + 5000)};
  }
  return out;
}

std::map<std::uint64_t, VoxelRecord> contents(const gpu::VoxelStore& s) {
  std::map<std::uint64_t, VoxelRecord> out;
  s.forEach([&](const VoxelRecord& r) { EXPECT_TRUE(out.emplace(r.key, r).second) << "key twice: " << r.key; });
  return out;
}

bool same(const VoxelRecord& a, const VoxelRecord& b) {
  return a.key == b.key && a.geo == b.geo && a.colour == b.colour && a.temp == b.temp && a.extra == b.extra &&
         a.time == b.time;
}

void expectSame(const std::map<std::uint64_t, VoxelRecord>& a, const std::map<std::uint64_t, VoxelRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  std::size_t differ = 0;
  for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j) differ += !same(i->second, j->second);
  EXPECT_EQ(differ, 0u);
}

class TileStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("thermomap_tiles_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void sqlite(const fs::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(h);
  sqlite3_close(h);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Adding, merging duplicates and taking back the voxels of a sphere give what the RAM store
// gives, with a cache far smaller than the data (tiles leave it and come back from disk).
TEST_F(TileStoreTest, HoldsAndGivesBackWhatTheMemoryStoreDoes) {
  TileStoreOptions o;
  o.cacheBytes = 200 * sizeof(VoxelRecord);
  auto tiles = TileStore::create(dir_ / "store.sqlite", o);
  gpu::MemoryVoxelStore memory(o.voxelSize);
  const auto a = randomVoxels(20000, 1), b = randomVoxels(20000, 1);  // b repeats a: every key merges
  const auto c = randomVoxels(5000, 2);
  for (const auto* batch : {&a, &b, &c}) EXPECT_EQ(tiles->add(*batch), memory.add(*batch));
  EXPECT_GE(tiles->tiles().size(), 9u);
  EXPECT_EQ(tiles->size(), memory.size());
  expectSame(contents(*tiles), contents(memory));
  for (const std::size_t room : {std::size_t(100000), std::size_t(700)}) {
    std::size_t leftT = 0, leftM = 0;
    const Eigen::Vector3d centre = room == 700 ? Eigen::Vector3d(-9.0, 12.0, 0.0) : Eigen::Vector3d(3.0, -7.5, 0.4);
    const auto fromTiles = tiles->takeWithin(centre, 6.0, room, leftT);
    auto fromMemory = memory.takeWithin(centre, 6.0, room, leftM);
    std::sort(fromMemory.begin(), fromMemory.end(), [](auto& x, auto& y) { return x.key < y.key; });
    ASSERT_EQ(fromTiles.size(), fromMemory.size());
    EXPECT_GT(fromTiles.size(), 0u);
    for (std::size_t i = 0; i < fromTiles.size(); ++i) ASSERT_TRUE(same(fromTiles[i], fromMemory[i]));
    EXPECT_EQ(leftT, leftM);
    if (room == 700) {
      EXPECT_GT(leftT, 0u);
    }
  }
  EXPECT_EQ(tiles->size(), memory.size());
  // The cache passes its budget by at most the tiles one call works on (a restore's sphere
  // touches up to four of them here; a merge's vector may hold twice its records).
  std::size_t largest = 0;
  for (const TileKey& k : tiles->tiles()) largest = std::max(largest, tiles->readTile(k).size());
  EXPECT_LE(tiles->peakBytes(), o.cacheBytes + 8 * largest * sizeof(VoxelRecord));
  tiles->checkpoint();
  tiles.reset();
  const auto reopened = TileStore::open(dir_ / "store.sqlite");
  EXPECT_DOUBLE_EQ(reopened->options().voxelSize, o.voxelSize);
  EXPECT_EQ(reopened->options().tileVoxels, o.tileVoxels);
  expectSame(contents(*reopened), contents(memory));
}

TEST_F(TileStoreTest, WhatWasNotCheckpointedIsNotInTheStore) {
  const fs::path path = dir_ / "store.sqlite";
  auto s = TileStore::create(path, {});
  s->add(randomVoxels(1000, 3));
  s->checkpoint();
  s->add(randomVoxels(1000, 4));
  s.reset();  // no checkpoint: the second batch is rolled back
  gpu::MemoryVoxelStore first(0.05);
  first.add(randomVoxels(1000, 3));
  expectSame(contents(*TileStore::open(path)), contents(first));
}

// The resident rows (a copy of the GPU's voxels at a checkpoint) are merged into the tiles
// readTile gives, replaced at each checkpoint, and not part of what the map streams back.
TEST_F(TileStoreTest, ResidentVoxelsOfTheLastCheckpointAreReadWithTheirTiles) {
  const fs::path path = dir_ / "store.sqlite";
  auto s = TileStore::create(path, {});
  const auto stored = randomVoxels(4000, 11), resident = randomVoxels(3000, 12), later = randomVoxels(500, 13);
  s->add(stored);
  // The GPU hands over its table's voxels: one record a key.
  std::map<std::uint64_t, VoxelRecord> residentByKey;
  for (const VoxelRecord& r : resident) residentByKey.emplace(r.key, r);
  std::vector<VoxelRecord> residentOnce;
  for (const auto& [key, r] : residentByKey) residentOnce.push_back(r);
  s->checkpoint(residentOnce);
  gpu::MemoryVoxelStore own(0.05);
  own.add(stored);
  expectSame(contents(*s), contents(own));  // what streams back: the stored voxels only
  EXPECT_EQ(s->residentVoxels(), residentOnce.size());
  gpu::MemoryVoxelStore whole(0.05);
  whole.add(stored);
  whole.add(residentOnce);
  const auto readAll = [](const TileStore& t) {
    std::map<std::uint64_t, VoxelRecord> out;
    for (const TileKey& k : t.tiles())
      for (const VoxelRecord& r : t.readTile(k)) EXPECT_TRUE(out.emplace(r.key, r).second);
    return out;
  };
  expectSame(readAll(*s), contents(whole));
  s.reset();
  const auto reopened = TileStore::open(path, true);
  EXPECT_EQ(reopened->residentVoxels(), residentOnce.size());
  expectSame(readAll(*reopened), contents(whole));
  // The next checkpoint's resident voxels replace the last's.
  reopened->checkpoint(later);
  gpu::MemoryVoxelStore next(0.05);
  next.add(stored);
  next.add(later);
  expectSame(readAll(*reopened), contents(next));
  reopened->checkpoint({});
  expectSame(readAll(*reopened), contents(*reopened));
}

TEST_F(TileStoreTest, ANewerSchemaIsRefusedNamingTheVersion) {
  const fs::path path = dir_ / "store.sqlite";
  TileStore::create(path, {}).reset();
  sqlite(path, "UPDATE meta SET value = '7' WHERE key = 'schema_version'");
  const std::string e = errorOf([&] { TileStore::open(path); });
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;
  EXPECT_NE(e.find("schema version 7 is newer"), std::string::npos) << e;
}

TEST_F(TileStoreTest, ACorruptTileIsFoundByItsChecksum) {
  const fs::path path = dir_ / "store.sqlite";
  {
    auto s = TileStore::create(path, {});
    s->add(randomVoxels(3000, 5));
    s->checkpoint();
  }
  // The same compressed size, one record changed: zstd decodes it (no frame checksum), the CRC fails.
  auto s = TileStore::open(path);
  const TileKey k = s->tiles().front();
  std::vector<VoxelRecord> records = s->readTile(k);
  s.reset();
  sqlite(path, "UPDATE tiles SET crc32 = (crc32 + 1) % 4294967296 WHERE key = " + std::to_string(k.packed()));
  const std::string e = errorOf([&] { TileStore::open(path)->readTile(k); });
  EXPECT_NE(e.find("tile (" + std::to_string(k.x) + ", " + std::to_string(k.y) + ", " + std::to_string(k.z) + ")"),
            std::string::npos) << e;
  EXPECT_NE(e.find("checksum mismatch"), std::string::npos) << e;
  // A damaged blob: cut in half.
  sqlite(path, "UPDATE tiles SET data = substr(data, 1, length(data) / 2) WHERE key = " + std::to_string(k.packed()));
  const std::string cut = errorOf([&] { contents(*TileStore::open(path)); });
  EXPECT_NE(cut.find("corrupt"), std::string::npos) << cut;
  EXPECT_GT(records.size(), 0u);
}

TEST_F(TileStoreTest, NotAStoreIsAClearError) {
  const fs::path path = dir_ / "notes.sqlite";
  { std::ofstream(path) << "not a database at all, just text that is long enough to be read as a header"; }
  EXPECT_NE(errorOf([&] { TileStore::open(path); }).find(path.string()), std::string::npos);
  EXPECT_NE(errorOf([&] { TileStore::open(dir_ / "absent.sqlite"); }).find("no tile store"), std::string::npos);
  EXPECT_NE(errorOf([&] { TileStore::create(path, {}); }).find("already exists"), std::string::npos);
}

// Past maxFileBytes SQLite answers as on a full disk: the error says so, and the store keeps
// its last commit, opens and takes more once there is room.
TEST_F(TileStoreTest, AFullDiskStopsWithAClearErrorAndKeepsTheLastCommit) {
  const fs::path path = dir_ / "store.sqlite";
  TileStoreOptions o;
  o.maxFileBytes = 256 << 10;
  auto s = TileStore::create(path, o);
  s->add(randomVoxels(500, 6));
  s->checkpoint();
  std::string e;
  for (std::uint32_t seed = 100; seed < 140 && e.empty(); ++seed) {
    e = errorOf([&] {
      s->add(randomVoxels(4000, seed));
      s->checkpoint();
    });
    if (e == "(no error)") e.clear();
  }
  EXPECT_NE(e.find("disk full"), std::string::npos) << e;
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;
  s.reset();
  auto reopened = TileStore::open(path, true);
  EXPECT_GE(reopened->size(), 500u);
  reopened->add(randomVoxels(10, 7));
  reopened->checkpoint();
}

// A child process writes batches of voxels, each when the parent says go, checkpointing each and
// telling the parent; the parent lets it start one more and kills it with SIGKILL a moment
// later, at different moments of the batch. The store opens and holds exactly the committed
// batches: those it was told of, or one more.
TEST_F(TileStoreTest, AProcessKilledWhileWritingLeavesTheCommittedBatches) {
  for (const int delayUs : {0, 300, 1500, 4000}) {
    const fs::path path = dir_ / ("store_" + std::to_string(delayUs) + ".sqlite");
    int done[2], go[2];
    ASSERT_EQ(::pipe(done), 0);
    ASSERT_EQ(::pipe(go), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(done[0]);
      ::close(go[1]);
      auto s = TileStore::create(path, {});
      for (std::uint8_t batch = 1;; ++batch) {
        std::uint8_t token = 0;
        if (::read(go[0], &token, 1) != 1) ::_exit(1);
        s->add(randomVoxels(3000, 1000u + batch));
        s->checkpoint();
        if (::write(done[1], &batch, 1) != 1) ::_exit(1);
      }
    }
    ::close(done[1]);
    ::close(go[0]);
    std::uint8_t committed = 0, token = 1;
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(::write(go[1], &token, 1), 1);
      ASSERT_EQ(::read(done[0], &committed, 1), 1);
    }
    ASSERT_EQ(::write(go[1], &token, 1), 1);
    ::usleep(static_cast<useconds_t>(delayUs));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ::close(done[0]);
    ::close(go[1]);
    ASSERT_TRUE(WIFSIGNALED(status));
    const auto store = TileStore::open(path, true);
    const auto held = contents(*store);
    bool matched = false;
    for (const std::uint8_t n : {committed, std::uint8_t(committed + 1)}) {
      gpu::MemoryVoxelStore expected(0.05);
      for (std::uint8_t b = 1; b <= n; ++b) expected.add(randomVoxels(3000, 1000u + b));
      const auto want = contents(expected);
      if (want.size() != held.size()) continue;
      matched = std::equal(want.begin(), want.end(), held.begin(), [](auto& x, auto& y) { return same(x.second, y.second); });
      if (matched) break;
    }
    EXPECT_TRUE(matched) << "killed after " << delayUs << " us: the store holds " << held.size()
                         << " voxels, neither " << int(committed) << " nor " << int(committed) + 1 << " batches";
  }
}

class TileStoreGpuTest : public test::GpuTest {};

// A GPU voxel map streaming out and back in through a tile store ends with the same voxels as
// one streaming through RAM, and flushToStore leaves the whole map in the store.
TEST_F(TileStoreGpuTest, AVoxelMapStreamsThroughTilesAsThroughRam) {
  const fs::path dir = fs::temp_directory_path() / ("thermomap_tiles_gpu_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  gpu::VoxelMapConfig cfg;
  cfg.initialCapacity = 1 << 15;
  TileStoreOptions o;
  o.cacheBytes = 64 << 10;
  gpu::GpuVoxelMap ram(context(), cfg);
  gpu::GpuVoxelMap tiled(context(), cfg, TileStore::create(dir / "store.sqlite", o));
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  std::vector<glm::vec4> p(60000);
  for (auto& v : p) v = {u(rng), u(rng), u(rng) * 0.05f, 1.0f};
  gpu::Buffer<glm::vec4> b(context(), p.size(), "points");
  b.upload(p);
  gpu::Stream s(context());
  for (gpu::GpuVoxelMap* map : {&ram, &tiled}) {
    for (int step = 0; step < 5; ++step) {
      s.begin();
      map->recordInsert(s, b, p.size(), Nanoseconds(step) * 1'000'000'000);
      s.run();
      map->sync();
      map->updateActiveRegion(Eigen::Vector3d(-16.0 + 8.0 * step, 0, 0), 9.0);
    }
  }
  EXPECT_GT(tiled.counters().evicted, 20000u);
  EXPECT_GT(tiled.counters().restored, 5000u);
  EXPECT_EQ(tiled.counters().evicted, ram.counters().evicted);
  EXPECT_EQ(tiled.counters().restored, ram.counters().restored);
  const auto a = ram.download(), c = tiled.download();
  ASSERT_EQ(a.size(), c.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(same(a[i], c[i])) << "voxel " << i;
  // The store alone (another connection, the map still open) holds the whole map as of the last
  // update: its tiles with the GPU's voxels of that moment.
  {
    const auto reader = TileStore::open(dir / "store.sqlite");
    std::map<std::uint64_t, VoxelRecord> held;
    for (const TileKey& k : reader->tiles())
      for (const VoxelRecord& r : reader->readTile(k)) held.emplace(r.key, r);
    ASSERT_EQ(held.size(), a.size());
    std::size_t j = 0;
    for (const auto& [key, r] : held) ASSERT_TRUE(same(r, a[j++]));
  }
  tiled.flushToStore();
  EXPECT_EQ(tiled.size(), 0u);
  EXPECT_EQ(tiled.hostStoreSize(), a.size());
  const auto stored = contents(*TileStore::open(dir / "store.sqlite"));
  ASSERT_EQ(stored.size(), a.size());
  std::size_t i = 0;
  for (const auto& [key, r] : stored) ASSERT_TRUE(same(r, a[i++]));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace thermomap::host
