#include "reference/voxel_map_threaded.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "reference/projection.hpp"

namespace thermomap::reference {

namespace {

std::uint32_t hashKey(std::uint64_t key) {  // shaders/voxel_table.glsl: hashKey
  const std::uint64_t brick = key & ~((1ull << 0) | (1ull << 21) | (1ull << 42));
  const auto place = static_cast<std::uint32_t>((key & 1u) | ((key >> 20) & 2u) | ((key >> 40) & 4u));
  const auto lo = static_cast<std::uint32_t>(brick), hi = static_cast<std::uint32_t>(brick >> 32);
  std::uint32_t h = (lo * 0x9e3779b1u) ^ (hi * 0x85ebca77u + 0x165667b1u);
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return (h << 3) | place;
}

void add64(std::uint64_t& word, std::uint32_t lo, std::uint32_t hi) {
  std::atomic_ref<std::uint64_t>(word).fetch_add(lo | (std::uint64_t(hi) << 32), std::memory_order_relaxed);
}

void min(std::uint32_t& word, std::uint32_t v) {
  std::atomic_ref<std::uint32_t> a(word);
  std::uint32_t seen = a.load(std::memory_order_relaxed);
  while (v < seen && !a.compare_exchange_weak(seen, v, std::memory_order_relaxed)) {
  }
}

void max(std::uint32_t& word, std::uint32_t v) {
  std::atomic_ref<std::uint32_t> a(word);
  std::uint32_t seen = a.load(std::memory_order_relaxed);
  while (v > seen && !a.compare_exchange_weak(seen, v, std::memory_order_relaxed)) {
  }
}

}  // namespace

ThreadedVoxelTable::ThreadedVoxelTable(std::size_t capacity, float voxelSize)
    : capacity_(capacity), inv_(1.0f / voxelSize), slots_(capacity), camera_(capacity) {
  if (!std::has_single_bit(capacity)) throw std::invalid_argument("ThreadedVoxelTable: capacity must be a power of two");
}

void ThreadedVoxelTable::colourise(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera,
                                   const ColouriseImagesCpu& images, std::uint32_t timeMs,
                                   const gpu::ColouriseSettings& st, unsigned threads) {
  nearestDepth(points, camera, threads, depth_);
  const std::size_t mask = capacity_ - 1;
  auto work = [&](std::size_t begin, std::size_t end) {
    std::size_t created = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const PointSample s = samplePoint(points[i], inv_, &camera, depth_.data(), images, st);
      if (s.dropped || (!st.insertGeometry && !s.visible)) continue;
      std::size_t slot = hashKey(s.key) & mask;
      for (std::size_t probe = 0; probe < capacity_; ++probe, slot = (slot + 1) & mask) {
        std::atomic_ref<std::uint64_t> key(slots_[slot].key);
        std::uint64_t expected = key.load(std::memory_order_relaxed);  // as the GPU: CAS only on empty slots
        if (expected == ~0ull && key.compare_exchange_strong(expected, s.key, std::memory_order_relaxed)) {
          ++created;
          break;
        }
        if (expected == s.key) break;
      }
      Slot& g = slots_[slot];
      // The voxel's limits as the GPU tests them (gpu::kVoxelPointLimit and the others).
      const auto low = [](std::uint64_t& w) { return static_cast<std::uint32_t>(std::atomic_ref<std::uint64_t>(w).load(std::memory_order_relaxed)); };
      const auto high = [](std::uint64_t& w) { return static_cast<std::uint32_t>(std::atomic_ref<std::uint64_t>(w).load(std::memory_order_relaxed) >> 32); };
      if (st.insertGeometry && low(g.geoA) < gpu::kVoxelPointLimit) {
        add64(g.geoA, 1u, s.q.x);
        if (s.q.y || s.q.z) add64(g.geoB, s.q.y, s.q.z);
      }
      min(g.first, timeMs);
      min(g.notLast, ~timeMs);
      if (!s.visible) continue;
      Camera& v = camera_[slot];
      if (s.hasRgb && high(v.bw) < gpu::kVoxelColourWeightLimit) {
        add64(v.rg, s.w * s.rgb.x, s.w * s.rgb.y);
        add64(v.bw, s.w * s.rgb.z, s.w);
      }
      bool hot = false;
      const bool temperatureRoom = std::abs(static_cast<std::int32_t>(high(v.countSum))) < gpu::kVoxelTemperatureSumLimit;
      if (s.hasTemperature && temperatureRoom) {
        const std::uint64_t mag = static_cast<std::uint32_t>(std::abs(s.tq));
        add64(v.countSum, 1u, static_cast<std::uint32_t>(s.tq));
        std::atomic_ref<std::uint64_t>(v.squares).fetch_add(mag * mag, std::memory_order_relaxed);
        const std::uint32_t ordered = static_cast<std::uint32_t>(s.tq) ^ 0x80000000u;
        max(v.notMin, ~ordered);
        max(v.maxT, ordered);
        hot = s.hot;
      }
      add64(v.hotObs, hot ? 1u : 0u, 1u);
    }
    size_ += created;
  };
  threads = std::max(1u, threads);
  std::vector<std::thread> pool;
  const std::size_t n = points.size(), chunk = (n + threads - 1) / threads;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, std::min(n, t * chunk), std::min(n, (t + 1) * chunk));
  work(0, std::min(n, chunk));
  for (auto& t : pool) t.join();
}

std::vector<gpu::VoxelRecord> ThreadedVoxelTable::records() const {
  std::vector<gpu::VoxelRecord> out;
  for (std::size_t i = 0; i < capacity_; ++i) {
    const Slot& g = slots_[i];
    if (g.key == ~0ull) continue;
    const Camera& c = camera_[i];
    const auto lo = [](std::uint64_t w) { return static_cast<std::uint32_t>(w); };
    const auto hi = [](std::uint64_t w) { return static_cast<std::uint32_t>(w >> 32); };
    out.push_back({g.key,
                   {lo(g.geoA), hi(g.geoA), lo(g.geoB), hi(g.geoB)},
                   {lo(c.rg), hi(c.rg), lo(c.bw), hi(c.bw)},
                   {lo(c.countSum), hi(c.countSum), lo(c.squares), hi(c.squares)},
                   {c.notMin, c.maxT, lo(c.hotObs), hi(c.hotObs)},
                   {g.first, g.notLast}});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  return out;
}

}  // namespace thermomap::reference
