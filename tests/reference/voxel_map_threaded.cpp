#include "reference/voxel_map_threaded.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <thread>

#include "reference/projection.hpp"

namespace thermomap::reference {

namespace {

std::uint32_t hashKey(std::uint64_t key) {  // shaders/voxel_table.glsl: hashKey
  const auto lo = static_cast<std::uint32_t>(key), hi = static_cast<std::uint32_t>(key >> 32);
  std::uint32_t h = (lo * 0x9e3779b1u) ^ (hi * 0x85ebca77u + 0x165667b1u);
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return h;
}

void add(std::uint32_t& word, std::uint32_t v) {
  if (v) std::atomic_ref<std::uint32_t>(word).fetch_add(v, std::memory_order_relaxed);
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
    : capacity_(capacity), inv_(1.0f / voxelSize), keys_(capacity, ~0ull), fields_(capacity) {
  if (!std::has_single_bit(capacity)) throw std::invalid_argument("ThreadedVoxelTable: capacity must be a power of two");
}

void ThreadedVoxelTable::colourise(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera,
                                   const ColouriseImagesCpu& images, std::uint32_t timeMs,
                                   const gpu::ColouriseSettings& st, unsigned threads) {
  gpu::ProjectionCounts counts;
  projectDepthInto(points, camera, threads, depth_, pixels_, counts);
  const std::size_t mask = capacity_ - 1;
  auto work = [&](std::size_t begin, std::size_t end) {
    std::size_t created = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const PointSample s = samplePoint(points[i], inv_, &camera, depth_.data(), images, st);
      if (s.dropped || (!st.insertGeometry && !s.visible)) continue;
      std::size_t slot = hashKey(s.key) & mask;
      for (std::size_t probe = 0; probe < capacity_; ++probe, slot = (slot + 1) & mask) {
        std::atomic_ref<std::uint64_t> key(keys_[slot]);
        std::uint64_t expected = key.load(std::memory_order_relaxed);  // as the GPU: CAS only on empty slots
        if (expected == ~0ull && key.compare_exchange_strong(expected, s.key, std::memory_order_relaxed)) {
          ++created;
          break;
        }
        if (expected == s.key) break;
      }
      gpu::VoxelRecord& v = fields_[slot];
      if (st.insertGeometry) {
        add(v.geo.x, 1);
        add(v.geo.y, s.q.x);
        add(v.geo.z, s.q.y);
        add(v.geo.w, s.q.z);
      }
      min(v.time.x, timeMs);
      min(v.time.y, ~timeMs);
      if (!s.visible) continue;
      add(v.extra.w, 1);
      if (s.hasRgb) {
        add(v.colour.x, s.w * s.rgb.x);
        add(v.colour.y, s.w * s.rgb.y);
        add(v.colour.z, s.w * s.rgb.z);
        add(v.colour.w, s.w);
      }
      if (s.hasTemperature) {
        const std::uint64_t mag = static_cast<std::uint32_t>(std::abs(s.tq));
        const std::uint64_t sq = mag * mag;
        add(v.temp.x, 1);
        add(v.temp.y, static_cast<std::uint32_t>(s.tq));
        const std::uint32_t lo = static_cast<std::uint32_t>(sq);
        const std::uint32_t old = std::atomic_ref<std::uint32_t>(v.temp.z).fetch_add(lo, std::memory_order_relaxed);
        add(v.temp.w, static_cast<std::uint32_t>(sq >> 32) + (old + lo < old ? 1u : 0u));
        const std::uint32_t ordered = static_cast<std::uint32_t>(s.tq) ^ 0x80000000u;
        max(v.extra.x, ~ordered);
        max(v.extra.y, ordered);
        if (s.hot) add(v.extra.z, 1);
      }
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
  for (std::size_t i = 0; i < capacity_; ++i)
    if (keys_[i] != ~0ull) {
      out.push_back(fields_[i]);
      out.back().key = keys_[i];
    }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  return out;
}

}  // namespace thermomap::reference
