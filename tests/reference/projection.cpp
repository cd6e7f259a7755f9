#include "reference/projection.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

namespace thermomap::reference {

namespace {

bool finiteBits(float x) { return (std::bit_cast<std::uint32_t>(x) & 0x7f800000u) != 0x7f800000u; }

}  // namespace

// Mirrors projectPoint() in shaders/camera.glsl line by line. This file is compiled with
// -ffp-contract=off so that no multiply-add is fused, as `precise` forbids on the GPU.
Outcome projectPoint(const gpu::GpuCamera& cam, const glm::vec4& p, glm::vec2& uv, float& depth,
                     std::uint32_t& pixel) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  uv = glm::vec2(nan);
  depth = nan;
  pixel = 0;
  const glm::mat4& M = cam.T_C_W;
  const float xc = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
  const float yc = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
  const float zc = ((M[0][2] * p.x + M[1][2] * p.y) + M[2][2] * p.z) + M[3][2];
  if (!finiteBits(xc) || !finiteBits(yc) || !finiteBits(zc)) return Outcome::Invalid;
  if (zc <= cam.tangential.z) return Outcome::Behind;
  if (zc > cam.tangential.w) return Outcome::Beyond;

  const float x = xc / zc;
  const float y = yc / zc;
  const float r2 = x * x + y * y;
  if (!(r2 <= cam.radial.w)) return Outcome::Outside;
  const float k1 = cam.radial.x, k2 = cam.radial.y, k3 = cam.radial.z;
  const float p1 = cam.tangential.x, p2 = cam.tangential.y;
  const float radial = 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
  const float xy2 = 2.0f * x * y;
  const float xd = x * radial + p1 * xy2 + p2 * (r2 + 2.0f * x * x);
  const float yd = y * radial + p1 * (r2 + 2.0f * y * y) + p2 * xy2;
  const float u = cam.focal_centre.x * xd + cam.focal_centre.z;
  const float v = cam.focal_centre.y * yd + cam.focal_centre.w;
  const float fu = std::floor(u + 0.5f);
  const float fv = std::floor(v + 0.5f);
  if (!(fu >= 0.0f && fv >= 0.0f && fu < static_cast<float>(cam.size.x) && fv < static_cast<float>(cam.size.y)))
    return Outcome::Outside;
  uv = {u, v};
  depth = zc;
  pixel = static_cast<std::uint32_t>(fv) * cam.size.x + static_cast<std::uint32_t>(fu);
  return Outcome::Projected;
}

void projectDepthInto(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera, unsigned threads,
                      std::vector<std::uint64_t>& depth, std::vector<glm::vec2>& pixels, gpu::ProjectionCounts& counts) {
  const std::size_t n = points.size();
  depth.assign(std::size_t(camera.size.x) * camera.size.y, ~0ull);
  pixels.resize(n);
  // Per-pixel minimum of (depth bits << 32 | index) by compare-exchange, as the GPU's atomicMin.
  std::atomic<std::uint32_t> tally[5] = {};
  auto work = [&](std::size_t begin, std::size_t end) {
    std::uint32_t local[5] = {};
    for (std::size_t i = begin; i < end; ++i) {
      float d;
      std::uint32_t pixel;
      const Outcome o = projectPoint(camera, points[i], pixels[i], d, pixel);
      ++local[static_cast<int>(o)];
      if (o != Outcome::Projected) continue;
      const std::uint64_t key = (std::uint64_t(std::bit_cast<std::uint32_t>(d)) << 32) | i;
      std::atomic_ref<std::uint64_t> slot(depth[pixel]);
      std::uint64_t seen = slot.load(std::memory_order_relaxed);
      while (key < seen && !slot.compare_exchange_weak(seen, key, std::memory_order_relaxed)) {
      }
    }
    for (int k = 0; k < 5; ++k) tally[k] += local[k];
  };
  threads = std::max(1u, threads);
  if (threads == 1) {
    work(0, n);
  } else {
    std::vector<std::thread> pool;
    const std::size_t chunk = (n + threads - 1) / threads;
    for (unsigned t = 0; t < threads; ++t)
      pool.emplace_back(work, std::min(n, t * chunk), std::min(n, (t + 1) * chunk));
    for (auto& t : pool) t.join();
  }
  counts = {tally[0], tally[1], tally[2], tally[3], tally[4]};
}

ProjectionResult projectDepth(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera, unsigned threads) {
  ProjectionResult r;
  std::vector<std::uint64_t> words;
  projectDepthInto(points, camera, threads, words, r.pixels, r.counts);
  r.depth.resize(words.size());
  std::memcpy(r.depth.data(), words.data(), words.size() * sizeof(std::uint64_t));
  return r;
}

}  // namespace thermomap::reference
