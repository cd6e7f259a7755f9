#include "reference/voxel_map.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <thread>

#include "reference/deblur.hpp"
#include "reference/projection.hpp"

namespace thermomap::reference {

namespace {

bool finiteBits(float x) { return (std::bit_cast<std::uint32_t>(x) & 0x7f800000u) != 0x7f800000u; }
constexpr float kBias = float(1 << 20);

bool voxelOf(const glm::vec4& p, float inv, glm::ivec3& c, glm::uvec3& q) {
  const float s[3] = {p.x * inv, p.y * inv, p.z * inv};
  for (int k = 0; k < 3; ++k) {
    const float f = std::floor(s[k]);
    if (f < -kBias || f >= kBias) return false;
    c[k] = static_cast<int>(f);
    const float frac = (s[k] - f) * 1024.0f;
    q[k] = std::min(static_cast<std::uint32_t>(frac), 1023u);
  }
  return true;
}

std::uint32_t channel(std::uint32_t packed, unsigned ch) { return (packed >> (8u * ch)) & 0xffu; }

}  // namespace

void VoxelMapReference::insert(const std::vector<glm::vec4>& points, std::uint32_t timeMs) {
  accumulate(points, nullptr, nullptr, {}, timeMs, {});
}

void VoxelMapReference::colourise(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera,
                                  const ColouriseImagesCpu& images, std::uint32_t timeMs,
                                  const gpu::ColouriseSettings& settings) {
  std::vector<std::uint32_t> depth;
  nearestDepth(points, camera, 1, depth);
  accumulate(points, &camera, &depth, images, timeMs, settings);
}

void nearestDepth(const std::vector<glm::vec4>& points, const gpu::GpuCamera& camera, unsigned threads,
                  std::vector<std::uint32_t>& depth) {
  depth.assign(std::size_t(camera.size.x) * camera.size.y, 0xffffffffu);
  auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      glm::vec2 uv;
      float d;
      std::uint32_t pixel;
      if (projectPoint(camera, points[i], uv, d, pixel) != Outcome::Projected) continue;
      const std::uint32_t bits = std::bit_cast<std::uint32_t>(d);
      std::atomic_ref<std::uint32_t> slot(depth[pixel]);
      std::uint32_t seen = slot.load(std::memory_order_relaxed);
      while (bits < seen && !slot.compare_exchange_weak(seen, bits, std::memory_order_relaxed)) {
      }
    }
  };
  const std::size_t n = points.size();
  threads = std::max(1u, threads);
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + threads - 1) / threads;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, std::min(n, t * chunk), std::min(n, (t + 1) * chunk));
  work(0, std::min(n, chunk));
  for (auto& t : pool) t.join();
}

// Mirrors the per-point part of main() in shaders/voxel_accumulate.glsl.
PointSample samplePoint(const glm::vec4& p, float inv, const gpu::GpuCamera* cam, const std::uint32_t* depthBuffer,
                        const ColouriseImagesCpu& images, const gpu::ColouriseSettings& st) {
  PointSample r;
  glm::ivec3 c;
  if (!finiteBits(p.x) || !finiteBits(p.y) || !finiteBits(p.z) || !voxelOf(p, inv, c, r.q)) {
    r.dropped = true;
    return r;
  }
  r.key = gpu::packVoxelKey(c);
  std::uint32_t pixel = 0;
  glm::vec2 uv(0.0f);
  if (cam) {
    float depth;
    if (projectPoint(*cam, p, uv, depth, pixel) == Outcome::Projected) {
      r.projected = true;
      const glm::mat4& M = cam->T_C_W;
      const float xc = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
      const float yc = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
      const float range = std::sqrt((xc * xc + yc * yc) + depth * depth);
      const int W = int(cam->size.x), H = int(cam->size.y);
      const int px = int(pixel % cam->size.x), py = int(pixel / cam->size.x), m = st.borderMargin;
      if (range >= st.minRange && range <= st.maxRange && px >= m && py >= m && px + m < W && py + m < H) {
        std::uint32_t nearest = depthBuffer[pixel];
        if (depth <= std::bit_cast<float>(nearest) * (1.0f + st.depthTolerance)) {  // else occluded already
          for (int dy = -st.neighbourhood; dy <= st.neighbourhood; ++dy)
            for (int dx = -st.neighbourhood; dx <= st.neighbourhood; ++dx) {
              const int x = px + dx, y = py + dy;
              if (x >= 0 && y >= 0 && x < W && y < H)
                nearest = std::min(nearest, depthBuffer[std::size_t(y) * W + x]);
            }
        }
        const float limit = std::bit_cast<float>(nearest) * (1.0f + st.depthTolerance);
        r.visible = depth <= limit;
        r.occluded = !r.visible;
        if (r.visible) {
          const float rs = range / st.rangeWeightScale;
          const float wf = (1.0f / (1.0f + rs * rs)) * (depth / range) * 63.0f + 0.5f;
          r.w = std::clamp(static_cast<std::uint32_t>(wf), 1u, 63u);
        }
      } else {
        r.outOfView = true;
      }
    }
  }
  if (!r.visible) return r;
  const std::uint32_t W = cam->size.x, H = cam->size.y;
  if (images.rgb) {
    const std::vector<std::uint32_t>& rgb = *images.rgb;
    const float x0 = std::floor(uv.x), y0 = std::floor(uv.y);
    const float ax = uv.x - x0, ay = uv.y - y0;
    const auto cl = [](int x, std::uint32_t size) { return std::uint32_t(std::clamp(x, 0, int(size) - 1)); };
    const std::uint32_t xa = cl(int(x0), W), xb = cl(int(x0) + 1, W), ya = cl(int(y0), H), yb = cl(int(y0) + 1, H);
    const std::uint32_t c00 = rgb[ya * W + xa], c10 = rgb[ya * W + xb], c01 = rgb[yb * W + xa], c11 = rgb[yb * W + xb];
    for (unsigned ch = 0; ch < 3; ++ch) {
      const float top = float(channel(c00, ch)) * (1.0f - ax) + float(channel(c10, ch)) * ax;
      const float bottom = float(channel(c01, ch)) * (1.0f - ax) + float(channel(c11, ch)) * ax;
      const float value = (top * (1.0f - ay) + bottom * ay) + 0.5f;
      r.rgb[ch] = std::min(static_cast<std::uint32_t>(value), 255u);
    }
    r.hasRgb = true;
  }
  if (images.temperature) {
    const float t = temperatureAt(*images.temperature, int(pixel % W), int(pixel / W), int(W), int(H), st.temperatureKernel);
    if (finiteBits(t)) {
      const float scaled = std::floor(t * 100.0f + 0.5f);
      r.tq = static_cast<int>(std::clamp(scaled, -1048576.0f, 1048576.0f));
      r.hasTemperature = true;
      r.hot = images.hotLabel && (*images.hotLabel)[pixel] != 0u;
    }
  }
  return r;
}

void addSample(gpu::VoxelRecord& v, const PointSample& s, std::uint32_t timeMs, bool insertGeometry) {
  if (insertGeometry) gpu::addPairs64(v.geo, glm::uvec4(1u, s.q.x, s.q.y, s.q.z));
  v.time.x = std::min(v.time.x, timeMs);
  v.time.y = std::min(v.time.y, ~timeMs);
  if (!s.visible) return;
  if (s.hasRgb) gpu::addPairs64(v.colour, glm::uvec4(s.w * s.rgb.x, s.w * s.rgb.y, s.w * s.rgb.z, s.w));
  bool hot = false;
  if (s.hasTemperature) {
    const std::uint64_t mag = static_cast<std::uint32_t>(std::abs(s.tq));
    const std::uint64_t sq = mag * mag;
    gpu::addPairs64(v.temp, glm::uvec4(1u, static_cast<std::uint32_t>(s.tq), static_cast<std::uint32_t>(sq),
                                       static_cast<std::uint32_t>(sq >> 32)));
    const std::uint32_t ordered = static_cast<std::uint32_t>(s.tq) ^ 0x80000000u;
    v.extra.x = std::max(v.extra.x, ~ordered);
    v.extra.y = std::max(v.extra.y, ordered);
    hot = s.hot;
  }
  glm::uvec4 counts(0u, 0u, v.extra.z, v.extra.w);  // hot | observations
  gpu::addPairs64(counts, glm::uvec4(0u, 0u, hot ? 1u : 0u, 1u));
  v.extra.z = counts.z;
  v.extra.w = counts.w;
}

void count(gpu::VoxelMapCounters& n, const PointSample& s, bool touched, bool fresh) {
  ++n.points;
  n.dropped += s.dropped;
  n.projected += s.projected;
  n.visible += s.visible;
  n.occluded += s.occluded;
  n.outOfView += s.outOfView;
  if (touched) ++(fresh ? n.inserted : n.updated);
  if (s.visible) {
    n.rgbSamples += s.hasRgb;
    n.temperatureSamples += s.hasTemperature;
    n.hotSamples += s.hasTemperature && s.hot;
  }
}

void VoxelMapReference::accumulate(const std::vector<glm::vec4>& points, const gpu::GpuCamera* cam,
                                   const std::vector<std::uint32_t>* depthBuffer, const ColouriseImagesCpu& images,
                                   std::uint32_t timeMs, const gpu::ColouriseSettings& st) {
  for (const glm::vec4& p : points) {
    const PointSample s = samplePoint(p, inv_, cam, depthBuffer ? depthBuffer->data() : nullptr, images, st);
    const bool touch = !s.dropped && (st.insertGeometry || s.visible);
    bool fresh = false;
    if (touch) {
      auto [it, isNew] = voxels_.try_emplace(s.key);
      fresh = isNew;
      if (fresh) it->second.key = s.key;
      addSample(it->second, s, timeMs, st.insertGeometry);
    }
    count(counters_, s, touch, fresh);
  }
}

}  // namespace thermomap::reference
