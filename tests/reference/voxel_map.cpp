#include "reference/voxel_map.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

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
  std::vector<std::uint64_t> depth;
  std::vector<glm::vec2> pixels;
  gpu::ProjectionCounts counts;
  projectDepthInto(points, camera, 1, depth, pixels, counts);
  accumulate(points, &camera, &depth, images, timeMs, settings);
}

// Mirrors main() of shaders/voxel_accumulate.glsl.
void VoxelMapReference::accumulate(const std::vector<glm::vec4>& points, const gpu::GpuCamera* cam,
                                   const std::vector<std::uint64_t>* depthBuffer, const ColouriseImagesCpu& images,
                                   std::uint32_t timeMs, const gpu::ColouriseSettings& st) {
  gpu::VoxelMapCounters& n = counters_;
  for (const glm::vec4& p : points) {
    ++n.points;
    glm::ivec3 c;
    glm::uvec3 q;
    if (!finiteBits(p.x) || !finiteBits(p.y) || !finiteBits(p.z) || !voxelOf(p, inv_, c, q)) {
      ++n.dropped;
      continue;
    }
    bool visible = false;
    std::uint32_t pixel = 0, w = 0;
    glm::vec2 uv(0.0f);
    if (cam) {
      float depth;
      if (projectPoint(*cam, p, uv, depth, pixel) == Outcome::Projected) {
        ++n.projected;
        const glm::mat4& M = cam->T_C_W;
        const float xc = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
        const float yc = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
        const float r = std::sqrt((xc * xc + yc * yc) + depth * depth);
        const int W = int(cam->size.x), H = int(cam->size.y);
        const int px = int(pixel % cam->size.x), py = int(pixel / cam->size.x), m = st.borderMargin;
        if (r >= st.minRange && r <= st.maxRange && px >= m && py >= m && px + m < W && py + m < H) {
          std::uint32_t nearest = 0xffffffffu;
          for (int dy = -st.neighbourhood; dy <= st.neighbourhood; ++dy)
            for (int dx = -st.neighbourhood; dx <= st.neighbourhood; ++dx) {
              const int x = px + dx, y = py + dy;
              if (x >= 0 && y >= 0 && x < W && y < H)
                nearest = std::min(nearest, static_cast<std::uint32_t>((*depthBuffer)[std::size_t(y) * W + x] >> 32));
            }
          const float limit = std::bit_cast<float>(nearest) * (1.0f + st.depthTolerance);
          visible = depth <= limit;
          ++(visible ? n.visible : n.occluded);
          if (visible) {
            const float rs = r / st.rangeWeightScale;
            const float wf = (1.0f / (1.0f + rs * rs)) * (depth / r) * 63.0f + 0.5f;
            w = std::clamp(static_cast<std::uint32_t>(wf), 1u, 63u);
          }
        } else {
          ++n.outOfView;
        }
      }
    }
    auto [it, fresh] = voxels_.try_emplace(gpu::packVoxelKey(c));
    gpu::VoxelRecord& v = it->second;
    if (fresh) {
      v = gpu::VoxelRecord{};
      v.key = it->first;
    }
    ++(fresh ? n.inserted : n.updated);
    v.geo += glm::uvec4(1u, q.x, q.y, q.z);
    v.time.x = std::max(v.time.x, ~timeMs);
    v.time.y = std::max(v.time.y, timeMs);
    if (!visible) continue;
    ++v.extra.w;
    const std::uint32_t W = cam->size.x, H = cam->size.y;
    if (images.rgb) {
      const std::vector<std::uint32_t>& rgb = *images.rgb;
      const float x0 = std::floor(uv.x), y0 = std::floor(uv.y);
      const float ax = uv.x - x0, ay = uv.y - y0;
      const auto cl = [](int x, std::uint32_t size) { return std::uint32_t(std::clamp(x, 0, int(size) - 1)); };
      const std::uint32_t xa = cl(int(x0), W), xb = cl(int(x0) + 1, W), ya = cl(int(y0), H), yb = cl(int(y0) + 1, H);
      const std::uint32_t c00 = rgb[ya * W + xa], c10 = rgb[ya * W + xb], c01 = rgb[yb * W + xa], c11 = rgb[yb * W + xb];
      std::uint32_t sampled[3];
      for (unsigned ch = 0; ch < 3; ++ch) {
        const float top = float(channel(c00, ch)) * (1.0f - ax) + float(channel(c10, ch)) * ax;
        const float bottom = float(channel(c01, ch)) * (1.0f - ax) + float(channel(c11, ch)) * ax;
        const float value = (top * (1.0f - ay) + bottom * ay) + 0.5f;
        sampled[ch] = std::min(static_cast<std::uint32_t>(value), 255u);
      }
      v.colour += glm::uvec4(w * sampled[0], w * sampled[1], w * sampled[2], w);
      ++n.rgbSamples;
    }
    if (images.temperature) {
      const float t = (*images.temperature)[pixel];
      if (finiteBits(t)) {
        const float scaled = std::floor(t * 100.0f + 0.5f);
        const int tq = static_cast<int>(std::clamp(scaled, -1048576.0f, 1048576.0f));
        const std::uint64_t mag = static_cast<std::uint32_t>(std::abs(tq));
        const std::uint64_t sq = ((std::uint64_t(v.temp.w) << 32) | v.temp.z) + mag * mag;
        v.temp.x += 1;
        v.temp.y += static_cast<std::uint32_t>(tq);
        v.temp.z = static_cast<std::uint32_t>(sq);
        v.temp.w = static_cast<std::uint32_t>(sq >> 32);
        const std::uint32_t ordered = static_cast<std::uint32_t>(tq) ^ 0x80000000u;
        v.extra.x = std::max(v.extra.x, ~ordered);
        v.extra.y = std::max(v.extra.y, ordered);
        ++n.temperatureSamples;
        if (images.hotLabel && (*images.hotLabel)[pixel] != 0u) {
          ++v.extra.z;
          ++n.hotSamples;
        }
      }
    }
  }
}

}  // namespace thermomap::reference
