#include "reference/voxel_map.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <glm/geometric.hpp>
#include <optional>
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
        const std::optional<glm::vec3> n = gpu::decodeCentreNormal(p.w);
        if (r.visible && st.maxIncidenceDeg < 90.0f && n) {
          const float cosMax = float(std::cos(double(st.maxIncidenceDeg) * M_PI / 180.0));
          const glm::vec3 nc(M[0][0] * n->x + M[1][0] * n->y + M[2][0] * n->z, M[0][1] * n->x + M[1][1] * n->y + M[2][1] * n->z,
                             M[0][2] * n->x + M[1][2] * n->y + M[2][2] * n->z);
          const float along = std::abs((nc.x * xc + nc.y * yc) + nc.z * depth);
          const float len = std::sqrt((n->x * n->x + n->y * n->y) + n->z * n->z);
          if (along < (cosMax * range) * len) {
            r.visible = false;
            r.oblique = true;
          }
        }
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

int addSample(gpu::VoxelRecord& v, PointSample& s, std::uint32_t timeMs, bool insertGeometry) {
  int saturated = 0;
  if (insertGeometry) {
    if (v.geo.x < gpu::kVoxelPointLimit) gpu::addPairs64(v.geo, glm::uvec4(1u, s.q.x, s.q.y, s.q.z));
    else ++saturated;
  }
  v.time.x = std::min(v.time.x, timeMs);
  v.time.y = std::min(v.time.y, ~timeMs);
  if (!s.visible) return saturated;
  if (s.hasRgb && v.colour.w >= gpu::kVoxelColourWeightLimit) {
    s.hasRgb = false;
    ++saturated;
  }
  if (s.hasTemperature && std::abs(static_cast<std::int32_t>(v.temp.y)) >= gpu::kVoxelTemperatureSumLimit) {
    s.hasTemperature = false;
    ++saturated;
  }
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
  return saturated;
}

void count(gpu::VoxelMapCounters& n, const PointSample& s, bool touched, bool fresh) {
  ++n.points;
  n.dropped += s.dropped;
  n.projected += s.projected;
  n.visible += s.visible;
  n.occluded += s.occluded;
  n.oblique += s.oblique;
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
    PointSample s = samplePoint(p, inv_, cam, depthBuffer ? depthBuffer->data() : nullptr, images, st);
    const bool touch = !s.dropped && (st.insertGeometry || s.visible);
    bool fresh = false;
    if (touch) {
      auto [it, isNew] = voxels_.try_emplace(s.key);
      fresh = isNew;
      if (fresh) it->second.key = s.key;
      counters_.saturated += addSample(it->second, s, timeMs, st.insertGeometry);
    }
    count(counters_, s, touch, fresh);
  }
}

namespace {

glm::vec3 centroidOffset(const gpu::VoxelRecord& v) {  // in voxel edges, as offsetOf() in voxel_centres.comp
  const float n = float(v.geo.x);
  return glm::vec3((float(v.geo.y) / n + 0.5f) / 1024.0f, (float(v.geo.z) / n + 0.5f) / 1024.0f,
                   (float(v.geo.w) / n + 0.5f) / 1024.0f);
}

// neighbourhoodNormal() of shaders/voxel_centres.comp, the same operations in the same order.
std::optional<glm::vec3> neighbourhoodNormal(const std::map<std::uint64_t, const gpu::VoxelRecord*>& byKey, glm::ivec3 v,
                                             glm::vec3 o) {
  glm::vec3 sum(0.0f);
  float xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  std::uint32_t count = 1;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const auto it = byKey.find(gpu::packVoxelKey(v + glm::ivec3(dx, dy, dz)));
        if (it == byKey.end() || it->second->geo.x == 0) continue;
        const glm::vec3 q = (glm::vec3(float(dx), float(dy), float(dz)) + centroidOffset(*it->second)) - o;
        sum += q;
        xx += q.x * q.x;
        xy += q.x * q.y;
        xz += q.x * q.z;
        yy += q.y * q.y;
        yz += q.y * q.z;
        zz += q.z * q.z;
        ++count;
      }
  if (count < 4) return std::nullopt;
  const float inv = 1.0f / float(count);
  const glm::vec3 m = sum * inv;
  const float a00 = xx * inv - m.x * m.x, a01 = xy * inv - m.x * m.y, a02 = xz * inv - m.x * m.z;
  const float a11 = yy * inv - m.y * m.y, a12 = yz * inv - m.y * m.z, a22 = zz * inv - m.z * m.z;
  const float p1 = (a01 * a01 + a02 * a02) + a12 * a12;
  const float q = ((a00 + a11) + a22) / 3.0f;
  const float b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const float p2 = ((b00 * b00 + b11 * b11) + b22 * b22) + 2.0f * p1;
  const float p = std::sqrt(p2 / 6.0f);
  if (!(p > 1e-6f)) return std::nullopt;
  const float det = (b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02)) + a02 * (a01 * a12 - b11 * a02);
  const float r = std::clamp(det / (2.0f * p * p * p), -1.0f, 1.0f);
  const float phi = std::acos(r) / 3.0f;
  const float l1 = q + 2.0f * p * std::cos(phi);
  const float l3 = q + 2.0f * p * std::cos(phi + 2.0943951f);
  const float l2 = (3.0f * q - l1) - l3;
  constexpr float kPlanarity = 4.0f;
  if (!(l2 >= kPlanarity * std::max(l3, 0.0f)) || !(l2 > 1e-6f)) return std::nullopt;
  const glm::vec3 r0(a00 - l3, a01, a02), r1(a01, a11 - l3, a12), r2(a02, a12, a22 - l3);
  const glm::vec3 c01 = glm::cross(r0, r1), c02 = glm::cross(r0, r2), c12 = glm::cross(r1, r2);
  const float d01 = glm::dot(c01, c01), d02 = glm::dot(c02, c02), d12 = glm::dot(c12, c12);
  const glm::vec3 best = d01 >= d02 && d01 >= d12 ? c01 : (d02 >= d12 ? c02 : c12);
  const float len2 = std::max(std::max(d01, d02), d12);
  if (!(len2 > 0.0f)) return std::nullopt;
  return best / std::sqrt(len2);
}

}  // namespace

std::vector<glm::vec4> voxelCentres(const std::vector<gpu::VoxelRecord>& voxels, float voxelSize, bool normals) {
  std::map<std::uint64_t, const gpu::VoxelRecord*> byKey;
  for (const gpu::VoxelRecord& v : voxels) byKey[v.key] = &v;
  std::vector<glm::vec4> out;
  for (const gpu::VoxelRecord& v : voxels) {
    if (v.geo.x == 0) continue;
    const glm::ivec3 c = gpu::unpackVoxelKey(v.key);
    const glm::vec3 o = centroidOffset(v);
    const glm::vec3 centre = (glm::vec3(c) + o) * voxelSize;
    float w = 1.0f;
    if (normals)
      if (const std::optional<glm::vec3> n = neighbourhoodNormal(byKey, c, o)) w = gpu::encodeCentreNormal(*n);
    out.emplace_back(centre, w);
  }
  return out;
}

}  // namespace thermomap::reference
