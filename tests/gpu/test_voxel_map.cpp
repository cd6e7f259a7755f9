// GpuVoxelMap and Colouriser against the CPU reference (tests/reference/voxel_map): the same
// voxels, counts and fixed-point sums, bit for bit, on both insertion paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include "gpu/colouriser.hpp"
#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_deblur.hpp"
#include "gpu/voxel_map.hpp"
#include "reference/fusion.hpp"
#include "reference/voxel_map.hpp"
#include "reference/voxel_map_threaded.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

std::vector<glm::vec4> cloud(std::size_t n, std::uint32_t seed, float extent, bool withBad = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent), unit(0, 1);
  std::vector<glm::vec4> p(n);
  for (auto& v : p) {
    v = {u(rng), u(rng), u(rng) * 0.2f, 1.0f};
    const float r = unit(rng);
    if (withBad && r < 0.002f) v.x = std::numeric_limits<float>::quiet_NaN();
    else if (withBad && r < 0.004f) v.z = std::numeric_limits<float>::infinity();
    else if (withBad && r < 0.005f) v.y = 1e9f;  // outside the key range
  }
  return p;
}

std::size_t compareMaps(const std::vector<VoxelRecord>& gpu, const reference::VoxelMapReference& ref, bool colourExact) {
  const auto& expected = ref.voxels();
  EXPECT_EQ(gpu.size(), expected.size());
  std::size_t mismatches = 0, i = 0;
  for (const auto& [key, e] : expected) {
    if (i >= gpu.size()) break;
    const VoxelRecord& g = gpu[i++];
    bool same = g.key == key && g.geo == e.geo && g.temp == e.temp && g.extra == e.extra && g.time == e.time &&
                g.colour.w == e.colour.w;
    if (colourExact) same = same && g.colour == e.colour;
    else
      for (int c = 0; c < 3; ++c) same = same && std::abs(int(g.rgb()[c]) - int(e.rgb()[c])) <= 1;
    if (!same && mismatches++ < 5) ADD_FAILURE() << "voxel " << key << " differs from the reference";
  }
  EXPECT_EQ(mismatches, 0u);
  return expected.size();
}

void expectSameCounters(const VoxelMapCounters& g, const VoxelMapCounters& e) {
  EXPECT_EQ(g.points, e.points);
  EXPECT_EQ(g.inserted, e.inserted);
  EXPECT_EQ(g.updated, e.updated);
  EXPECT_EQ(g.dropped, e.dropped);
  EXPECT_EQ(g.projected, e.projected);
  EXPECT_EQ(g.visible, e.visible);
  EXPECT_EQ(g.occluded, e.occluded);
  EXPECT_EQ(g.outOfView, e.outOfView);
  EXPECT_EQ(g.oblique, e.oblique);
  EXPECT_EQ(g.rgbSamples, e.rgbSamples);
  EXPECT_EQ(g.temperatureSamples, e.temperatureSamples);
  EXPECT_EQ(g.hotSamples, e.hotSamples);
  EXPECT_EQ(g.saturated, e.saturated);
}

// Batches into a map that starts at 1024 slots: 10x that many voxels and more, so it must grow.
void insertMatchesReference(Context& ctx, bool force32) {
  VoxelMapConfig cfg;
  cfg.voxelSize = 0.05f;
  cfg.initialCapacity = 1024;
  cfg.forceTwoPass32 = force32;
  GpuVoxelMap map(ctx, cfg);
  EXPECT_EQ(map.int64Path(), !force32 && ctx.device().features.bufferInt64Atomics);
  reference::VoxelMapReference ref(cfg.voxelSize);
  Stream stream(ctx);
  Buffer<glm::vec4> points(ctx, 60000, "points");
  for (std::uint32_t batch = 0; batch < 3; ++batch) {
    const auto p = cloud(60000, 7 + batch, 4.0f);
    points.upload(p);
    stream.begin();
    map.recordInsert(stream, points, p.size(), Nanoseconds(batch) * 100'000'000 + 5'000'000);
    stream.run();
    map.sync();
    ref.insert(p, map.timeMs(Nanoseconds(batch) * 100'000'000 + 5'000'000));
  }
  const std::size_t voxels = compareMaps(map.download(), ref, true);
  EXPECT_GT(voxels, 10u * 1024u) << "10x the initial capacity";
  EXPECT_EQ(map.size(), voxels);
  EXPECT_GT(map.counters().grows, 0u);
  EXPECT_LE(map.loadFactor(), cfg.maxLoad);
  expectSameCounters(map.counters(), ref.counters());
  EXPECT_GT(map.counters().dropped, 500u);  // NaN, Inf and out-of-range points are counted
  EXPECT_EQ(map.counters().inserted + map.counters().updated + map.counters().dropped, 180000u);
}

class VoxelMapTest : public test::GpuTest {};

TEST_F(VoxelMapTest, Int64InsertAndGrowthMatchTheReferenceExactly) { insertMatchesReference(context(), false); }
TEST_F(VoxelMapTest, Fallback32InsertAndGrowthMatchTheReferenceExactly) { insertMatchesReference(context(), true); }

TEST(VoxelMapFallback, WithoutInt64AtomicsTheMapUsesThe32BitPath) {
  ContextOptions o = test::validatedOptions();
  o.disableInt64Atomics = true;
  Context ctx(o);
  {
    GpuVoxelMap map(ctx);
    EXPECT_FALSE(map.int64Path());
    const std::vector<glm::vec4> p = {{0.01f, 0.01f, 0.01f, 1}, {0.02f, 0.03f, 0.04f, 1}, {1, 1, 1, 1}};
    Buffer<glm::vec4> b(ctx, p.size(), "points");
    b.upload(p);
    Stream s(ctx);
    s.begin();
    map.recordInsert(s, b, p.size(), 0);
    s.run();
    map.sync();
    const auto v = map.download();
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0].geo.x + v[1].geo.x, 3u);
  }
  test::expectNoValidationMessages(ctx);
}

void streamingKeepsEveryVoxel(Context& ctx, bool force32) {
  VoxelMapConfig cfg;
  cfg.initialCapacity = 1 << 15;
  cfg.forceTwoPass32 = force32;
  GpuVoxelMap map(ctx, cfg);
  reference::VoxelMapReference ref(cfg.voxelSize);
  const auto p = cloud(40000, 99, 3.0f, false);
  Buffer<glm::vec4> b(ctx, p.size(), "points");
  b.upload(p);
  Stream s(ctx);
  s.begin();
  map.recordInsert(s, b, p.size(), 0);
  s.run();
  map.sync();
  ref.insert(p, 0);
  const std::size_t total = map.size();
  map.updateActiveRegion(Eigen::Vector3d(2, 0, 0), 1.5);
  EXPECT_GT(map.counters().evicted, total / 2);
  EXPECT_EQ(map.hostStoreSize(), map.counters().evicted);
  EXPECT_EQ(map.size() + map.hostStoreSize(), total);
  compareMaps(map.download(), ref, true);  // host store included
  // Revisit: new points land in both resident and streamed-out voxels, then everything comes back.
  s.begin();
  map.recordInsert(s, b, p.size(), 2'000'000'000);
  s.run();
  map.sync();
  ref.insert(p, map.timeMs(2'000'000'000));
  compareMaps(map.download(), ref, true);  // duplicates of stored voxels are merged
  map.updateActiveRegion(Eigen::Vector3d(0, 0, 0), 100.0);
  EXPECT_EQ(map.hostStoreSize(), 0u);
  EXPECT_GT(map.counters().restored, 0u);
  EXPECT_EQ(map.size(), total);
  compareMaps(map.download(), ref, true);
}

TEST_F(VoxelMapTest, StreamingOutAndBackInKeepsEveryVoxel) { streamingKeepsEveryVoxel(context(), false); }

// With a least share, an update counts the voxels outside first (as the rehash tests them; the
// count equals the host's): below the share nothing leaves and the map is untouched; at it, the
// same voxels leave as without one.
TEST_F(VoxelMapTest, FewVoxelsOutsideTheActiveRegionStayUntilTheyAreEnough) {
  const auto p = cloud(40000, 99, 3.0f, false);
  Buffer<glm::vec4> b(context(), p.size(), "points");
  b.upload(p);
  Stream s(context());
  const auto filled = [&](GpuVoxelMap& map) {
    s.begin();
    map.recordInsert(s, b, p.size(), 0);
    s.run();
    map.sync();
  };
  GpuVoxelMap always(context()), batched(context());
  filled(always);
  filled(batched);
  const std::vector<VoxelRecord> before = batched.download();
  // Voxels whose centre lies beyond 3.4 m of the origin: the cloud's corners.
  const double vs = batched.config().voxelSize;
  const std::size_t outside = std::size_t(std::count_if(before.begin(), before.end(), [&](const VoxelRecord& r) {
    const glm::dvec3 c = (glm::dvec3(unpackVoxelKey(r.key)) + 0.5) * vs;
    return glm::length(c) > 3.4;
  }));
  const double share = double(outside) / double(before.size());
  ASSERT_GT(outside, 100u);
  ASSERT_LT(share, 0.2);
  // Half a voxel above and below the host's count: the GPU's count is exactly that.
  const double half = 0.5 / double(before.size());
  EXPECT_FALSE(batched.updateActiveRegion(Eigen::Vector3d::Zero(), 3.4, share + half));
  EXPECT_EQ(batched.counters().evictionsDeferred, 1u);
  EXPECT_EQ(batched.counters().evicted, 0u);
  EXPECT_EQ(batched.hostStoreSize(), 0u);
  EXPECT_EQ(batched.size(), before.size());
  const std::vector<VoxelRecord> kept = batched.download();
  ASSERT_EQ(kept.size(), before.size());
  EXPECT_TRUE(std::equal(kept.begin(), kept.end(), before.begin(), [](const VoxelRecord& a, const VoxelRecord& c) {
    return a.key == c.key && a.geo == c.geo && a.colour == c.colour && a.temp == c.temp && a.extra == c.extra;
  }));
  EXPECT_TRUE(batched.updateActiveRegion(Eigen::Vector3d::Zero(), 3.4, share - half));
  EXPECT_TRUE(always.updateActiveRegion(Eigen::Vector3d::Zero(), 3.4));
  EXPECT_EQ(batched.counters().evicted, outside);
  EXPECT_EQ(always.counters().evicted, outside);
  EXPECT_EQ(batched.hostStoreSize(), outside);
  EXPECT_EQ(batched.size(), before.size() - outside);
  EXPECT_EQ(always.counters().evictionsDeferred, 0u);
}
// Passes over one points buffer within a stream reserve room for its points once: they can make
// no more voxels together than the most points one of them took (the mapper's second camera
// colours the first one's scan). A buffer the map rewrites (recordCentres) is reserved for again.
TEST_F(VoxelMapTest, PassesOverOneBufferReserveRoomOnce) {
  Context& ctx = context();
  VoxelMapConfig cfg;
  cfg.initialCapacity = 1024;  // room for 768 voxels below maxLoad
  GpuVoxelMap map(ctx, cfg);
  reference::VoxelMapReference ref(cfg.voxelSize);
  const auto p = cloud(700, 17, 2.0f, false);
  Buffer<glm::vec4> b(ctx, p.size(), "points");
  b.upload(p);
  Stream s(ctx);
  s.begin();
  map.recordInsert(s, b, p.size(), 0);
  map.recordInsert(s, b, p.size(), 1'000'000);
  s.run();
  map.sync();
  ref.insert(p, 0);
  ref.insert(p, map.timeMs(1'000'000));
  EXPECT_EQ(map.capacity(), 1024u) << "700 points, twice: room for 700 new voxels";
  EXPECT_EQ(map.counters().grows, 0u);
  compareMaps(map.download(), ref, true);
  const std::size_t voxels = map.size();
  // The centroids overwrite the buffer in the stream; a pass over them reserves again.
  s.begin();
  map.recordInsert(s, b, p.size(), 2'000'000);
  map.recordCentres(s, b);
  map.recordInsert(s, b, p.size(), 3'000'000);
  s.run();
  map.sync();
  EXPECT_GT(map.capacity(), 2048u) << "room for the points and the centroids, 1400 new voxels past " << voxels;
  ref.insert(p, map.timeMs(2'000'000));
  EXPECT_LT(map.centreCount(), p.size()) << "some voxels hold two points: the buffer's tail keeps its points";
  ref.insert(b.download(), map.timeMs(3'000'000));  // the centroids, then those points
  compareMaps(map.download(), ref, true);
}

TEST_F(VoxelMapTest, StreamingOnThe32BitPathKeepsEveryVoxel) { streamingKeepsEveryVoxel(context(), true); }

// A map made ahead of its data takes its time base later (the pipeline makes the map with itself
// and learns the first stamp from the first message), and only while it holds nothing.
TEST_F(VoxelMapTest, TheEpochMovesOnlyWhileTheMapIsEmpty) {
  GpuVoxelMap map(context());
  map.setEpoch(5'000'000'000);
  EXPECT_EQ(map.timeMs(5'250'000'000), 250u);
  EXPECT_EQ(map.timeMs(4'000'000'000), 0u);  // before the epoch: clamped to it
  const std::vector<glm::vec4> p{{0.01f, 0.01f, 0.01f, 1}, {1.01f, 0.01f, 0.01f, 1}};
  Buffer<glm::vec4> b(context(), p.size(), "points");
  b.upload(p);
  Stream s(context());
  s.begin();
  map.recordInsert(s, b, p.size(), 5'250'000'000);
  s.run();
  map.sync();
  for (const VoxelRecord& v : map.download()) EXPECT_EQ(v.time, glm::uvec2(250u, ~250u));
  EXPECT_THROW(map.setEpoch(0), std::logic_error);
  EXPECT_EQ(map.timeMs(5'250'000'000), 250u);
}

// Inserts the points' geometry into the map (one submission).
void insertAll(Context& context, GpuVoxelMap& map, Stream& s, const std::vector<glm::vec4>& p) {
  Buffer<glm::vec4> b(context, p.size(), "points");
  b.upload(p);
  s.begin();
  map.recordInsert(s, b, p.size(), 0);
  s.run();
  map.sync();
}

bool byPosition(const glm::vec4& a, const glm::vec4& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); }

// All of the map's centroids (with normals as asked), sorted by position.
std::vector<glm::vec4> sortedCentres(Context& context, GpuVoxelMap& map, Stream& s, GpuVoxelMap::CentreNormals normals) {
  Buffer<glm::vec4> out(context, map.size(), "centres");
  s.begin();
  map.recordCentres(s, out, {}, GpuVoxelMap::CentreFilter::All, normals);
  s.run();
  EXPECT_EQ(map.centresLeftOut(), 0u);
  std::vector<glm::vec4> c = out.download();
  c.resize(map.centreCount());
  std::sort(c.begin(), c.end(), byPosition);
  return c;
}

// The map's own centroids, coloured by a new image without adding geometry: each voxel gets
// exactly one more observation where the camera sees it, and the GPU equals the reference.
TEST_F(VoxelMapTest, CentroidsRecolourTheMap) {
  GpuVoxelMap map(context());
  const auto p = cloud(30000, 5, 3.0f, false);
  Stream s(context());
  insertAll(context(), map, s, p);
  Buffer<glm::vec4> centres(context(), map.size(), "centres"), tooSmall(context(), 100, "few");
  s.begin();
  map.recordCentres(s, centres);
  s.run();
  ASSERT_EQ(map.centreCount(), map.size());
  EXPECT_EQ(map.centresLeftOut(), 0u);
  std::vector<glm::vec4> c = centres.download();
  std::sort(c.begin(), c.end(), byPosition);
  centres.upload(c);  // a deterministic order for the comparison below
  reference::VoxelMapReference ref(map.config().voxelSize);
  ref.insert(p, 0);
  CameraModel cam{200, 150, 120, 120, 99.5, 74.5, 0, 0, 0, 0, 0};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // looking down -z
  T.translation() = Eigen::Vector3d(0, 0, 6);
  Colouriser colouriser(context(), cam, c.size());
  Buffer<std::uint32_t> rgb(context(), 200 * 150, "rgb");
  rgb.upload(std::vector<std::uint32_t>(rgb.size(), 0xff3366ccu));
  ColouriseSettings st;
  st.insertGeometry = false;
  s.begin();
  colouriser.record(s, map, centres, c.size(), T, {&rgb, nullptr, nullptr}, 1'000'000, st);
  s.run();
  map.sync();
  ref.colourise(c, toGpuCamera(cam, T.inverse(), 0.01f, 200.0f), {nullptr, nullptr, nullptr}, 1, st);
  std::size_t seen = 0;
  const auto v = map.download();
  for (const auto& r : v) {
    EXPECT_LE(r.extra.w, 1u);
    seen += r.extra.w;
    if (r.coloured()) {
      EXPECT_EQ(r.rgb(), glm::u8vec3(0xcc, 0x66, 0x33));
    }
  }
  EXPECT_EQ(v.size(), map.size()) << "no voxel was created by its own centroid";
  EXPECT_EQ(seen, ref.counters().visible);
  EXPECT_GT(seen, 1000u);
  s.begin();
  map.recordCentres(s, tooSmall);
  s.run();
  EXPECT_EQ(map.centreCount(), 100u);
  EXPECT_EQ(map.centresLeftOut(), map.size() - 100);
}

// Only the centroids a camera may see: those in a cone, as the CPU finds them among all of them.
TEST_F(VoxelMapTest, CentroidsInAViewCone) {
  GpuVoxelMap map(context());
  Stream s(context());
  insertAll(context(), map, s, cloud(30000, 9, 3.0f, false));
  Buffer<glm::vec4> all(context(), map.size(), "all"), seen(context(), map.size(), "seen");
  ViewCone cone;
  cone.apex = Eigen::Vector3d(-1, 0.5, 0);
  cone.axis = Eigen::Vector3d(1, 1, 0).normalized();
  cone.halfAngleRad = M_PI / 6;
  cone.maxRange = 2.5;
  s.begin();
  map.recordCentres(s, all);
  s.run();
  ASSERT_EQ(map.centreCount(), map.size());
  const std::vector<glm::vec4> c = all.download();
  s.begin();
  map.recordCentres(s, seen, cone);
  s.run();
  const std::size_t n = map.centreCount();
  EXPECT_EQ(map.centresLeftOut(), 0u);
  const auto inCone = [&](const glm::vec4& q, double slack) {
    const Eigen::Vector3d d = Eigen::Vector3d(q.x, q.y, q.z) - cone.apex;
    return d.norm() <= cone.maxRange + slack && d.dot(cone.axis) >= std::cos(cone.halfAngleRad) * d.norm() - slack;
  };
  const std::size_t expected = std::size_t(std::count_if(c.begin(), c.end(), [&](const glm::vec4& q) { return inCone(q, 0); }));
  EXPECT_GT(expected, 500u);
  EXPECT_LT(expected, c.size() / 4);
  EXPECT_NEAR(double(n), double(expected), 2.0);  // float rounding on the boundary
  const std::vector<glm::vec4> got = seen.download();
  for (std::size_t i = 0; i < n; ++i) EXPECT_TRUE(inCone(got[i], 1e-4)) << got[i].x << " " << got[i].y << " " << got[i].z;
}

// 80k points of the plane z = 0.3 x + 0.1 y + 0.2 over [-1, 1]^2.
std::vector<glm::vec4> tiltedPlane(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<glm::vec4> p;
  for (int i = 0; i < 80000; ++i) {
    const float x = u(rng), y = u(rng);
    p.emplace_back(x, y, 0.3f * x + 0.1f * y + 0.2f, 1.0f);
  }
  return p;
}

// The tilted plane, a square occluder 1.3 m above it and a thin pole (voxels without a normal).
std::vector<glm::vec4> planeOccluderAndPole(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
  std::vector<glm::vec4> p = tiltedPlane(rng);
  for (int i = 0; i < 8000; ++i) p.emplace_back(0.25f * u(rng), 0.25f * u(rng), 1.5f, 1.0f);
  for (int i = 0; i < 2000; ++i) p.emplace_back(0.512f + 0.004f * unit(rng), 0.512f + 0.004f * unit(rng), 0.6f + unit(rng), 1.0f);
  return p;
}

// Looking down from 3 m onto the middle of the plane (the camera's z along -z of the world), with
// pixels about as large as the occluder's voxels there (so that its centroids cover it).
const CameraModel kDownCamera{96, 80, 60, 60, 47.5, 39.5, 0, 0, 0, 0, 0};
Eigen::Isometry3d lookingDown() {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  T_W_C.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_W_C.translation() = Eigen::Vector3d(0.1, 0.0, 3.0);
  return T_W_C;
}

// A deferred map pass up to its normals, as the mapper records it: the centroids (their own
// submission, for the count), then the camera's list and the listed ones' normals, recorded into
// `s` and not yet run. Returns the count.
std::size_t recordDeferredPass(GpuVoxelMap& map, Stream& s, Buffer<glm::vec4>& out, Colouriser& colouriser,
                               const Eigen::Isometry3d& T_W_C, const ColouriseSettings& st) {
  s.begin();
  map.recordCentres(s, out, {}, GpuVoxelMap::CentreFilter::All, GpuVoxelMap::CentreNormals::Deferred);
  s.run();
  const std::size_t n = map.centreCount();
  s.begin();
  colouriser.recordVisible(s, map, out, n, T_W_C, st);
  map.recordDeferredNormals(s, out, n);
  return n;
}

// Deferred normals (the mapper's passes): every centroid goes out with w = 0; those a camera sees
// (its depth test over the centroids) get the normal the Required pass gives them, or 1 where
// there is none, and only those, also when the table has grown in between; sampling them on the same depth pass counts each listed centroid
// as visible, or oblique where it has no normal, and no other.
TEST_F(VoxelMapTest, DeferredNormalsAreThoseOfWhatTheCameraSees) {
  std::mt19937 rng(6);
  const std::vector<glm::vec4> p = planeOccluderAndPole(rng);
  GpuVoxelMap map(context());
  Stream s(context());
  insertAll(context(), map, s, p);
  const std::vector<glm::vec4> required = sortedCentres(context(), map, s, GpuVoxelMap::CentreNormals::Required);
  const CameraModel& cam = kDownCamera;
  Eigen::Isometry3d T_W_C = lookingDown();
  Buffer<glm::vec4> out(context(), map.size(), "centres");
  Colouriser colouriser(context(), cam, map.size());
  ColouriseSettings st;
  st.insertGeometry = false;
  st.depthTolerance = 0.005f;
  st.requireNormal = st.reuseDepthPass = true;
  s.begin();
  map.recordCentres(s, out, {}, GpuVoxelMap::CentreFilter::All, GpuVoxelMap::CentreNormals::Deferred);
  s.run();
  const std::size_t n = map.centreCount();
  ASSERT_EQ(n, map.size());
  // The table grows between the pass and its normals (as a frame's scan may grow it): the normals
  // find their voxels by position in the new table.
  const std::size_t capacity = map.capacity();
  std::vector<glm::vec4> far;
  for (int i = 0; i < 200000; ++i) far.emplace_back(100.0f + 0.05f * float(i % 400), 0.05f * float(i / 400), 0.0f, 1.0f);
  insertAll(context(), map, s, far);
  ASSERT_GT(map.capacity(), capacity);
  s.begin();
  colouriser.recordVisible(s, map, out, n, T_W_C, st);
  map.recordDeferredNormals(s, out, n);
  s.run();
  std::vector<glm::vec4> got = out.download();
  got.resize(n);
  std::size_t listed = 0, withoutNormal = 0, mismatched = 0, occluded = 0;
  for (const glm::vec4& c : got) {
    if (std::abs(c.x - 0.1f) < 0.2f && std::abs(c.y) < 0.2f && c.z < 1.0f) occluded += c.w != 0.0f;
    if (c.w == 0.0f) continue;
    ++listed;
    const auto it = std::lower_bound(required.begin(), required.end(), c, byPosition);
    const bool inRequired = it != required.end() && glm::vec3(*it) == glm::vec3(c);
    if (c.w == 1.0f) {
      ++withoutNormal;
      mismatched += inRequired;
    } else {
      mismatched += !inRequired || it->w != c.w;
    }
  }
  EXPECT_EQ(mismatched, 0u);
  EXPECT_GT(listed, 100u);
  EXPECT_LT(double(listed), 0.8 * double(n));  // out of view, or hidden
  EXPECT_GT(withoutNormal, 0u);  // the occluder's rim
  EXPECT_EQ(occluded, 0u) << "plane voxels under the occluder were listed";
  map.sync();
  const VoxelMapCounters before = map.counters();
  s.begin();
  colouriser.record(s, map, out, n, T_W_C, {}, 0, st);
  s.run();
  map.sync();
  const VoxelMapCounters after = map.counters();
  EXPECT_EQ(after.visible - before.visible + (after.oblique - before.oblique), listed);
  EXPECT_EQ(after.oblique - before.oblique, withoutNormal);
  // The depth pass to reuse is recordVisible's: not for other points or another pose.
  T_W_C.translation().x() += 0.01;
  EXPECT_THROW(colouriser.record(s, map, out, n, T_W_C, {}, 0, st), GpuError);
}

// A deferred pass's sampling on recordVisible's depth pass visits only the listed centroids; it
// colours the map exactly as a walk over every centroid on a depth pass of its own (which skips
// the unlisted ones, w = 0, by their w), with the same visible and oblique views (a pole's voxels
// have no normal). A depth pass listed for an earlier deferred pass is refused.
void samplingOverTheListEqualsTheWalk(Context& ctx, bool force32) {
  std::mt19937 rng(7);
  const std::vector<glm::vec4> p = planeOccluderAndPole(rng);
  const CameraModel& cam = kDownCamera;
  const Eigen::Isometry3d T_W_C = lookingDown();
  std::vector<std::uint32_t> rgbWords(std::size_t(cam.width) * cam.height);
  std::vector<float> temperatures(rgbWords.size());
  for (std::size_t i = 0; i < rgbWords.size(); ++i) {
    rgbWords[i] = static_cast<std::uint32_t>(rng());
    temperatures[i] = 20.0f + float(i % 97) * 0.1f;
  }
  Buffer<std::uint32_t> rgb(ctx, rgbWords.size(), "rgb");
  Buffer<float> temperature(ctx, temperatures.size(), "temperature");
  rgb.upload(rgbWords);
  temperature.upload(temperatures);
  const ColouriseImages images{&rgb, &temperature, nullptr};
  Stream s(ctx);
  std::vector<VoxelRecord> maps[2];
  VoxelMapCounters sampled[2];
  for (int overList = 0; overList < 2; ++overList) {
    VoxelMapConfig cfg;
    cfg.forceTwoPass32 = force32;
    GpuVoxelMap map(ctx, cfg);
    ASSERT_EQ(map.int64Path(), !force32 && ctx.device().features.bufferInt64Atomics);
    insertAll(ctx, map, s, p);
    Buffer<glm::vec4> out(ctx, map.size(), "centres");
    Colouriser colouriser(ctx, cam, map.size());
    ColouriseSettings st;
    st.insertGeometry = false;
    st.depthTolerance = 0.02f;
    st.neighbourhood = 1;
    st.maxIncidenceDeg = 20.0f;  // the plane's normal is 17.5 degrees off the camera's axis: part of it is oblique
    st.requireNormal = true;
    const std::size_t n = recordDeferredPass(map, s, out, colouriser, T_W_C, st);
    s.run();
    map.sync();
    const VoxelMapCounters before = map.counters();
    st.reuseDepthPass = overList == 1;
    s.begin();
    colouriser.record(s, map, out, n, T_W_C, images, 0, st);
    s.run();
    map.sync();
    const VoxelMapCounters after = map.counters();
    sampled[overList].visible = after.visible - before.visible;
    sampled[overList].oblique = after.oblique - before.oblique;
    sampled[overList].rgbSamples = after.rgbSamples - before.rgbSamples;
    maps[overList] = map.download();
    if (overList == 1) {
      s.begin();  // a new deferred pass: the colouriser's list is of the one before
      map.recordCentres(s, out, {}, GpuVoxelMap::CentreFilter::All, GpuVoxelMap::CentreNormals::Deferred);
      s.run();
      EXPECT_THROW(colouriser.record(s, map, out, n, T_W_C, images, 0, st), GpuError);
    }
  }
  EXPECT_GT(sampled[1].visible, 300u) << sampled[1].oblique;
  EXPECT_GT(sampled[1].oblique, 30u) << sampled[1].visible;
  EXPECT_EQ(sampled[1].visible, sampled[0].visible);
  EXPECT_EQ(sampled[1].oblique, sampled[0].oblique);
  EXPECT_EQ(sampled[1].rgbSamples, sampled[0].rgbSamples);
  ASSERT_EQ(maps[1].size(), maps[0].size());
  std::size_t differing = 0, coloured = 0;
  for (std::size_t i = 0; i < maps[0].size(); ++i) {
    const VoxelRecord &a = maps[0][i], &b = maps[1][i];
    differing += !(a.key == b.key && a.geo == b.geo && a.colour == b.colour && a.temp == b.temp &&
                   a.extra == b.extra && a.time == b.time);
    coloured += b.coloured();
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(coloured, sampled[1].visible);
}

TEST_F(VoxelMapTest, DeferredSamplingOverTheListEqualsTheWalkOverEveryCentroid) {
  samplingOverTheListEqualsTheWalk(context(), false);
}
TEST_F(VoxelMapTest, DeferredSamplingOverTheListOnThe32BitPathEqualsTheWalk) {
  samplingOverTheListEqualsTheWalk(context(), true);
}

// A deferred pass's sampling (requireNormal: its points are the map's own centroids) reserves no
// room for new voxels, so a map whose voxels could not all be new again once more does not grow;
// the same sampling of points that may be new does.
TEST_F(VoxelMapTest, ADeferredPassReservesNoRoomForNewVoxels) {
  std::vector<glm::vec4> p;  // one point a voxel: the insertion's reserve leaves the table near full
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const float x = -1.0f + 0.05f * float(i) + 0.025f, y = -1.0f + 0.05f * float(j) + 0.025f;
      p.emplace_back(x, y, 0.3f * x + 0.1f * y + 0.2f, 1.0f);
    }
  VoxelMapConfig cfg;
  cfg.initialCapacity = 4096;
  const Eigen::Isometry3d T_W_C = lookingDown();
  Stream s(context());
  for (const bool requireNormal : {true, false}) {
    GpuVoxelMap map(context(), cfg);
    insertAll(context(), map, s, p);
    const std::size_t capacity = map.capacity();
    ASSERT_GT(2.0 * double(map.size()), cfg.maxLoad * double(capacity)) << "room for the voxels once more";
    Buffer<glm::vec4> out(context(), map.size(), "centres");
    Colouriser colouriser(context(), kDownCamera, map.size());
    ColouriseSettings st;
    st.insertGeometry = false;
    st.requireNormal = requireNormal;
    st.reuseDepthPass = true;
    const std::size_t n = recordDeferredPass(map, s, out, colouriser, T_W_C, st);
    colouriser.record(s, map, out, n, T_W_C, {}, 0, st);
    s.run();
    map.sync();
    EXPECT_GT(map.counters().visible, 100u);
    if (requireNormal) EXPECT_EQ(map.capacity(), capacity);
    else EXPECT_GT(map.capacity(), capacity);
  }
}

// A tilted plane and a thin pole: the GPU's centroid normals equal the CPU reference's (the
// closed-form eigenvalues use acos and cos, so within a quantisation step), lie along the plane's
// normal, and a voxel of the pole (a line, not a plane) has none.
TEST_F(VoxelMapTest, CentroidNormalsMatchTheReferenceAndTheSurface) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
  std::vector<glm::vec4> p = tiltedPlane(rng);
  for (int i = 0; i < 2000; ++i) p.emplace_back(2.012f + 0.004f * unit(rng), 2.012f + 0.004f * unit(rng), unit(rng), 1.0f);
  GpuVoxelMap map(context());
  Stream s(context());
  insertAll(context(), map, s, p);
  const std::vector<glm::vec4> got = sortedCentres(context(), map, s, GpuVoxelMap::CentreNormals::Where);
  ASSERT_EQ(got.size(), map.size());
  std::vector<glm::vec4> expected = reference::voxelCentres(map.download(), map.config().voxelSize, true);
  ASSERT_EQ(got.size(), expected.size());
  std::sort(expected.begin(), expected.end(), byPosition);
  const glm::vec3 truth = glm::normalize(glm::vec3(-0.3f, -0.1f, 1.0f));
  std::size_t presence = 0, apart = 0, planeVoxels = 0, alongPlane = 0, pole = 0, poleNormals = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(glm::vec3(got[i]), glm::vec3(expected[i])) << "centroid " << i;
    const auto g = decodeCentreNormal(got[i].w), e = decodeCentreNormal(expected[i].w);
    if (bool(g) != bool(e)) {
      ++presence;
      continue;
    }
    if (g && double(std::abs(glm::dot(glm::normalize(*g), glm::normalize(*e)))) < std::cos(0.5 * M_PI / 180)) ++apart;
    if (got[i].x > 1.5f) {
      ++pole;
      poleNormals += bool(g);
    } else if (std::abs(got[i].x) < 0.9f && std::abs(got[i].y) < 0.9f) {
      ++planeVoxels;
      alongPlane += g && double(std::abs(glm::dot(glm::normalize(*g), truth))) > std::cos(5 * M_PI / 180);
    }
  }
  EXPECT_LE(presence, got.size() / 500) << "a voxel on the planarity threshold may go either way";
  EXPECT_EQ(apart, 0u);
  EXPECT_GT(planeVoxels, 1000u);
  EXPECT_GE(double(alongPlane), 0.95 * double(planeVoxels));
  EXPECT_GE(pole, 15u);
  EXPECT_EQ(poleNormals, 0u);
  // Required: only the voxels with a normal, the same normals.
  const std::vector<glm::vec4> required = sortedCentres(context(), map, s, GpuVoxelMap::CentreNormals::Required);
  std::vector<glm::vec4> withNormal;
  std::copy_if(got.begin(), got.end(), std::back_inserter(withNormal), [](const glm::vec4& q) { return decodeCentreNormal(q.w).has_value(); });
  EXPECT_EQ(required, withNormal);
  // The normals come from a list of the voxels in view (two kernels): too small an output keeps
  // as many as fit and counts the rest, and a larger output in the same stream (the list grows
  // while the first pass may still use it) gets them all.
  Buffer<glm::vec4> few(context(), 100, "few"), all(context(), map.size(), "all");
  s.begin();
  map.recordCentres(s, few, {}, GpuVoxelMap::CentreFilter::All, GpuVoxelMap::CentreNormals::Where);
  map.recordCentres(s, all, {}, GpuVoxelMap::CentreFilter::All, GpuVoxelMap::CentreNormals::Where);
  s.run();
  std::vector<glm::vec4> again = all.download();
  std::sort(again.begin(), again.end(), byPosition);
  EXPECT_EQ(again, got);
  s.begin();
  map.recordCentres(s, few, {}, GpuVoxelMap::CentreFilter::All, GpuVoxelMap::CentreNormals::Where);
  s.run();
  EXPECT_EQ(map.centreCount(), 100u);
  EXPECT_EQ(map.centresLeftOut(), map.size() - 100);
  const std::vector<glm::vec4> kept = few.download();
  const auto inGot = [&](const glm::vec4& q) {
    const auto it = std::lower_bound(got.begin(), got.end(), q, byPosition);
    return it != got.end() && *it == q;
  };
  EXPECT_EQ(std::count_if(kept.begin(), kept.end(), inGot), 100);
}

// ---- colouriser -------------------------------------------------------------------------

CameraModel smallCamera() { return {160, 120, 150, 150, 79.5, 59.5, -0.05, 0.01, 0.001, -0.001, 0.0}; }

Eigen::Isometry3d cameraPose() {  // T_W_C: camera 1 m up, looking along world +x
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera z -> world x, camera x -> -world y, camera y -> -world z
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0, 0, 1);
  return T;
}

struct Scene {
  std::vector<glm::vec4> points;
  std::vector<std::uint32_t> rgb, label;
  std::vector<float> temperature;
};

// Boxes at several depths in front of the camera (occlusion happens), random images.
Scene scene(const CameraModel& cam, std::uint32_t seed) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0, 1);
  for (int i = 0; i < 80000; ++i) {
    const float depth = 2.0f + 1.5f * float(i % 4) + unit(rng) * 0.3f;
    s.points.push_back({depth, (unit(rng) - 0.5f) * depth * (1.2f - 0.2f * float(i % 4)), 1.0f + (unit(rng) - 0.5f) * depth, 1});
  }
  s.points.push_back({0, 0, 1, 1});  // at the camera centre: z = 0, behind
  const std::size_t px = std::size_t(cam.width) * cam.height;
  for (std::size_t i = 0; i < px; ++i) {
    s.rgb.push_back(static_cast<std::uint32_t>(rng()));
    const float r = unit(rng);
    s.temperature.push_back(r < 0.1f ? std::numeric_limits<float>::quiet_NaN() : 15.0f + 40.0f * unit(rng));
    s.label.push_back(r > 0.8f ? 1u + static_cast<std::uint32_t>(rng() % 3) : 0u);
  }
  return s;
}

// A Scene's points and images on the GPU.
struct SceneBuffers {
  SceneBuffers(Context& ctx, const Scene& sc)
      : points(ctx, sc.points.size(), "points"),
        rgb(ctx, sc.rgb.size(), "rgb"),
        label(ctx, sc.label.size(), "label"),
        temperature(ctx, sc.temperature.size(), "temperature") {
    points.upload(sc.points);
    rgb.upload(sc.rgb);
    label.upload(sc.label);
    temperature.upload(sc.temperature);
  }
  Buffer<glm::vec4> points;
  Buffer<std::uint32_t> rgb, label;
  Buffer<float> temperature;
};

void colouriseMatchesReference(Context& ctx, bool force32,
                               ColouriseSettings::Window window = ColouriseSettings::Window::Auto,
                               int neighbourhood = 2, int margin = 2, std::vector<float> temperatureKernel = {}) {
  const CameraModel cam = smallCamera();
  const Scene sc = scene(cam, 5);
  const std::size_t n = sc.points.size();
  SceneBuffers g(ctx, sc);
  VoxelMapConfig cfg;
  cfg.forceTwoPass32 = force32;
  GpuVoxelMap map(ctx, cfg);
  Colouriser colouriser(ctx, cam, n);
  ColouriseSettings st;
  st.maxRange = 8.0f;
  st.window = window;
  st.neighbourhood = neighbourhood;
  st.borderMargin = margin;
  st.temperatureKernel = std::move(temperatureKernel);
  reference::VoxelMapReference ref(cfg.voxelSize);
  Stream stream(ctx);
  Eigen::Isometry3d T = cameraPose();
  for (int frame = 0; frame < 2; ++frame) {
    stream.begin();
    colouriser.record(stream, map, g.points, n, T, {&g.rgb, &g.temperature, &g.label}, Nanoseconds(frame) * 50'000'000, st);
    stream.run();
    map.sync();
    ref.colourise(sc.points, toGpuCamera(cam, T.inverse(), 0.01f, 16.0f), {&sc.rgb, &sc.temperature, &sc.label},
                  map.timeMs(Nanoseconds(frame) * 50'000'000), st);
    T.translation() += Eigen::Vector3d(0.1, 0.05, 0);
  }
  // A second camera (here: the same one, moved) adds samples only: no geometry.
  ColouriseSettings samplesOnly = st;
  samplesOnly.insertGeometry = false;
  stream.begin();
  colouriser.record(stream, map, g.points, n, T, {nullptr, &g.temperature, nullptr}, 200'000'000, samplesOnly);
  stream.run();
  map.sync();
  ref.colourise(sc.points, toGpuCamera(cam, T.inverse(), 0.01f, 16.0f), {nullptr, &sc.temperature, nullptr},
                map.timeMs(200'000'000), samplesOnly);
  compareMaps(map.download(), ref, true);
  expectSameCounters(map.counters(), ref.counters());
  const VoxelMapCounters c = map.counters();
  EXPECT_GT(c.visible, 5000u) << c.visible;
  EXPECT_GT(c.occluded, 20000u) << "the boxes hide each other: " << c.occluded;
  if (margin > 0) {
    EXPECT_GT(c.outOfView, 1000u) << "in the border margin";
  }
  EXPECT_GT(c.hotSamples, 1000u);
  EXPECT_LT(c.temperatureSamples, c.visible) << "NaN pixels give no sample";
}

class ColouriserTest : public test::GpuTest {};

// 80k points in 160x120 pixels: Auto takes the image passes for the window minimum.
TEST_F(ColouriserTest, Int64PathMatchesTheCpuReferenceExactly) { colouriseMatchesReference(context(), false); }
TEST_F(ColouriserTest, PerPointWindowMatchesTheCpuReferenceExactly) {
  colouriseMatchesReference(context(), false, ColouriseSettings::Window::PerPoint);
}
// Windows that reach the image border (margin 0) and the widest radius of the image passes.
TEST_F(ColouriserTest, ImagePassesAtTheBorderAndWideWindowsMatchTheReference) {
  colouriseMatchesReference(context(), false, ColouriseSettings::Window::ImagePasses, 4, 0);
  colouriseMatchesReference(context(), false, ColouriseSettings::Window::ImagePasses, 1, 0);
}
// Temperatures sampled through the thermal deblur kernel (taps reaching the border and NaN
// pixels; margin 0), on both insertion paths.
TEST_F(ColouriserTest, TemperatureKernelMatchesTheCpuReferenceExactly) {
  for (int iterations : {2, 8}) {
    SCOPED_TRACE(iterations);
    colouriseMatchesReference(context(), false, ColouriseSettings::Window::Auto, 2, 0, thermalDeblurKernel(0.7, iterations));
    colouriseMatchesReference(context(), true, ColouriseSettings::Window::PerPoint, 2, 0, thermalDeblurKernel(1.2, iterations));
  }
}
TEST_F(ColouriserTest, Fallback32PathMatchesTheCpuReferenceExactly) {
  colouriseMatchesReference(context(), true, ColouriseSettings::Window::PerPoint);
  colouriseMatchesReference(context(), true, ColouriseSettings::Window::ImagePasses);
}

// A camera's samples of points the map was never given make voxels without points; they keep
// their samples through growth, streaming out and back in, like every other voxel.
void sampleOnlyVoxelsAreKept(Context& ctx, bool force32) {
  const CameraModel cam = smallCamera();
  const Scene sc = scene(cam, 13);
  const std::size_t n = sc.points.size();
  SceneBuffers g(ctx, sc);
  VoxelMapConfig cfg;
  cfg.initialCapacity = 1024;
  cfg.forceTwoPass32 = force32;
  GpuVoxelMap map(ctx, cfg);
  reference::VoxelMapReference ref(cfg.voxelSize);
  Colouriser colouriser(ctx, cam, n);
  ColouriseSettings st;
  st.insertGeometry = false;
  const Eigen::Isometry3d T = cameraPose();
  Stream stream(ctx);
  stream.begin();
  colouriser.record(stream, map, g.points, n, T, {&g.rgb, &g.temperature, &g.label}, 0, st);
  stream.run();
  map.sync();
  ref.colourise(sc.points, toGpuCamera(cam, T.inverse(), 0.01f, 16.0f), {&sc.rgb, &sc.temperature, &sc.label}, 0, st);
  const std::size_t sampleOnly = map.size();
  ASSERT_GT(sampleOnly, 1000u);
  for (const VoxelRecord& v : map.download()) ASSERT_EQ(v.geo.x, 0u) << "no points were inserted";
  // Far away geometry makes the table grow past its first capacity.
  const auto far = cloud(100000, 21, 3.0f, false);  // more than the table had room for
  std::vector<glm::vec4> shifted = far;
  for (glm::vec4& v : shifted) v.x -= 50.0f;
  Buffer<glm::vec4> farPoints(ctx, shifted.size(), "far points");
  farPoints.upload(shifted);
  const std::size_t capacityBefore = map.capacity();
  stream.begin();
  map.recordInsert(stream, farPoints, shifted.size(), 1'000'000);
  stream.run();
  map.sync();
  ref.insert(shifted, map.timeMs(1'000'000));
  EXPECT_GT(map.capacity(), capacityBefore);
  compareMaps(map.download(), ref, true);
  // Out to the host store (the camera's voxels lie 1-8 m along +x, the far ones at -50 m) and back.
  map.updateActiveRegion(Eigen::Vector3d(-50, 0, 0), 10.0);
  EXPECT_GE(map.hostStoreSize(), sampleOnly);
  compareMaps(map.download(), ref, true);
  map.updateActiveRegion(Eigen::Vector3d(0, 0, 0), 200.0);
  EXPECT_EQ(map.hostStoreSize(), 0u);
  compareMaps(map.download(), ref, true);
  expectSameCounters(map.counters(), ref.counters());
}

TEST_F(ColouriserTest, SampleOnlyVoxelsKeepTheirSamplesThroughGrowthAndStreaming) {
  sampleOnlyVoxelsAreKept(context(), false);
  sampleOnlyVoxelsAreKept(context(), true);
}

// Points on one plane inside one voxel, the camera 1 m before it: every point is visible.
std::vector<glm::vec4> voxelPatch(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.001f, 0.049f);
  std::vector<glm::vec4> p(n);
  for (auto& v : p) v = {u(rng), u(rng), 1.0125f, 1.0f};
  return p;
}

// A voxel's point count, colour weight and temperature sum stop at their limits (a long static
// capture would otherwise wrap the 32-bit sums); what is left out is counted. Each limit is
// crossed by a dispatch of one point, so the GPU and the reference agree exactly.
TEST_F(ColouriserTest, AVoxelStopsTakingSamplesAtItsLimits) {
  Context& ctx = context();
  {
    SCOPED_TRACE("points");
    GpuVoxelMap map(ctx);
    reference::VoxelMapReference ref(map.config().voxelSize);
    const auto p = voxelPatch(kVoxelPointLimit + 1000, 3);
    Stream s(ctx);
    std::size_t done = 0;
    for (std::size_t count : {std::size_t(kVoxelPointLimit - 1), std::size_t(1), std::size_t(1000)}) {
      const std::vector<glm::vec4> batch(p.begin() + std::ptrdiff_t(done), p.begin() + std::ptrdiff_t(done + count));
      insertAll(ctx, map, s, batch);
      ref.insert(batch, 0);
      done += count;
    }
    const auto v = map.download();
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0].geo.x, kVoxelPointLimit);
    EXPECT_EQ(map.counters().saturated, 1000u);
    compareMaps(v, ref, true);
    expectSameCounters(map.counters(), ref.counters());
    const glm::dvec3 c = v[0].centroid(map.config().voxelSize);
    EXPECT_NEAR(c.x, 0.025, 1e-3) << "sums that wrapped would move the centroid";
    EXPECT_NEAR(c.z, 1.0125, 1e-3);
  }
  SCOPED_TRACE("temperature and colour");
  const CameraModel cam = smallCamera();
  const std::size_t px = std::size_t(cam.width) * cam.height;
  Buffer<std::uint32_t> rgb(ctx, px, "rgb"), label(ctx, px, "label");
  Buffer<float> temperature(ctx, px, "temperature");
  const std::vector<std::uint32_t> grey(px, 0xff808080u), labels(px, 1u);
  const std::vector<float> hot(px, 1000.0f);  // 100000 in 1/100 C: the sum's limit after 5369 samples
  rgb.upload(grey);
  label.upload(labels);
  temperature.upload(hot);
  const std::size_t most = 70000;
  const auto p = voxelPatch(most, 4);
  Buffer<glm::vec4> points(ctx, most, "points");
  points.upload(p);
  GpuVoxelMap map(ctx);
  reference::VoxelMapReference ref(map.config().voxelSize);
  Colouriser colouriser(ctx, cam, most);
  const ColouriseSettings st;
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // looking along +z at the patch
  Stream s(ctx);
  const auto colourise = [&](std::size_t count) {
    s.begin();
    colouriser.record(s, map, points, count, T, {&rgb, &temperature, &label}, 0, st);
    s.run();
    map.sync();
    ref.colourise(std::vector<glm::vec4>(p.begin(), p.begin() + std::ptrdiff_t(count)),
                  toGpuCamera(cam, T.inverse(), 0.01f, 16.0f), {&grey, &hot, &labels}, 0, st);
  };
  // Batches that cannot reach a limit (at most 63 weight and 100000 a sample), then one point.
  const auto approach = [&](auto remaining, std::int64_t perSample) {
    for (int i = 0; i < 64; ++i) {
      const std::int64_t room = remaining(map.download().at(0));
      if (room <= 0) return;
      const auto count = std::size_t(std::clamp<std::int64_t>((room - 1) / perSample, 1, std::int64_t(most)));
      colourise(count);
    }
    FAIL() << "the limit was not reached";
  };
  colourise(1);
  approach([](const VoxelRecord& v) { return std::int64_t(kVoxelTemperatureSumLimit) - std::int32_t(v.temp.y); }, 100000);
  approach([](const VoxelRecord& v) { return std::int64_t(kVoxelColourWeightLimit) - std::int64_t(v.colour.w); }, 63);
  colourise(100);
  const auto v = map.download();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_GE(v[0].colour.w, kVoxelColourWeightLimit);
  EXPECT_LT(v[0].colour.w, kVoxelColourWeightLimit + 64);
  EXPECT_GE(std::int32_t(v[0].temp.y), kVoxelTemperatureSumLimit);
  EXPECT_LT(std::int32_t(v[0].temp.y), kVoxelTemperatureSumLimit + 100000);
  EXPECT_EQ(v[0].rgb(), glm::u8vec3(128, 128, 128)) << "sums that wrapped would change the colour";
  EXPECT_NEAR(v[0].temperatureMean(), 1000.0, 1e-9);
  EXPECT_DOUBLE_EQ(v[0].hotProbability(), 1.0);
  EXPECT_GT(map.counters().saturated, 100u);
  compareMaps(v, ref, true);
  expectSameCounters(map.counters(), ref.counters());
}

// A table that may not grow past maxCapacity counts the points it has no slot for, and leaves
// stored voxels in the host store when bringing them back would fill it past maxLoad.
TEST_F(VoxelMapTest, AMapAtItsMaxCapacityCountsWhatItCannotHoldAndKeepsTheStore) {
  Context& ctx = context();
  VoxelMapConfig cfg;
  cfg.initialCapacity = 256;
  cfg.maxCapacity = 1024;
  GpuVoxelMap map(ctx, cfg);
  EXPECT_EQ(map.maxCapacity(), 1024u);
  std::vector<glm::vec4> p;  // 2000 voxels, one point each (their centres)
  for (int i = 0; i < 2000; ++i)
    p.push_back({(float(i % 50) + 0.5f) * cfg.voxelSize, (float(i / 50) + 0.5f) * cfg.voxelSize, 0.025f, 1.0f});
  Stream s(ctx);
  insertAll(ctx, map, s, p);
  EXPECT_EQ(map.capacity(), 1024u);
  EXPECT_EQ(map.size(), 1024u);
  EXPECT_EQ(map.counters().inserted, 1024u);
  EXPECT_EQ(map.counters().dropped, 2000u - 1024u) << "no slot: counted, not lost silently";
  const auto held = map.download();
  ASSERT_EQ(held.size(), 1024u);
  map.updateActiveRegion(Eigen::Vector3d(100, 0, 0), 1.0);  // everything out
  EXPECT_EQ(map.size(), 0u);
  EXPECT_EQ(map.hostStoreSize(), 1024u);
  map.updateActiveRegion(Eigen::Vector3d(0, 0, 0), 100.0);  // all within: room for 768
  EXPECT_EQ(map.size(), 768u);
  EXPECT_EQ(map.hostStoreSize(), 256u);
  EXPECT_EQ(map.counters().restoresDeferred, 256u);
  const auto after = map.download();
  ASSERT_EQ(after.size(), held.size());
  for (std::size_t i = 0; i < held.size(); ++i) {
    EXPECT_EQ(after[i].key, held[i].key);
    EXPECT_EQ(after[i].geo, held[i].geo);
  }
  // New voxels fill the table; the stored ones then stay in the store rather than find no slot.
  std::vector<glm::vec4> more;
  for (int i = 0; i < 500; ++i) more.push_back({(float(i) + 0.5f) * cfg.voxelSize, 0.025f, 1.025f, 1.0f});
  insertAll(ctx, map, s, more);
  EXPECT_EQ(map.size(), 1024u);
  map.updateActiveRegion(Eigen::Vector3d(0, 0, 0), 100.0);
  EXPECT_EQ(map.hostStoreSize(), 256u);
  EXPECT_EQ(map.counters().restoresDeferred, 512u);
  EXPECT_EQ(map.download().size(), 1024u + 256u);
}

// The benchmark's CPU path (two threads, the GPU's table layout and atomics) equals the reference.
TEST(ThreadedVoxelTable, TwoThreadsMatchTheReferenceExactly) {
  const CameraModel cam = smallCamera();
  const Scene sc = scene(cam, 9);
  const GpuCamera g = toGpuCamera(cam, cameraPose().inverse(), 0.01f, 16.0f);
  ColouriseSettings st;
  st.maxRange = 8.0f;
  reference::ThreadedVoxelTable table(1 << 18, 0.05f);
  reference::VoxelMapReference ref(0.05f);
  for (std::uint32_t t : {10u, 20u}) {
    table.colourise(sc.points, g, {&sc.rgb, &sc.temperature, &sc.label}, t, st, 2);
    ref.colourise(sc.points, g, {&sc.rgb, &sc.temperature, &sc.label}, t, st);
  }
  const auto got = table.records();
  ASSERT_EQ(got.size(), ref.voxels().size());
  EXPECT_EQ(table.size(), got.size());
  std::size_t i = 0, mismatches = 0, coloured = 0;
  for (const auto& [key, e] : ref.voxels()) {
    const VoxelRecord& v = got[i++];
    coloured += e.coloured();
    mismatches += !(v.key == key && v.geo == e.geo && v.colour == e.colour && v.temp == e.temp &&
                    v.extra == e.extra && v.time == e.time);
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(coloured, 1000u);
}

// Raw frames (rows padded to an odd stride) sampled where the points fall give the map of the
// frame decoded first: bit for bit for mono8, rgb8 and bgr8 (OpenCV's cvtColor as the decoder);
// the Bayer demosaic is the decode kernel's, which matches OpenCV's within 1 LSB.
TEST_F(ColouriserTest, RawFramesColourAsTheirDecodedImage) {
  const CameraModel cam = smallCamera();
  const Scene sc = scene(cam, 7);
  const std::size_t n = sc.points.size();
  Buffer<glm::vec4> points(context(), n, "points");
  points.upload(sc.points);
  ColouriseSettings st;
  st.maxRange = 8.0f;
  const Eigen::Isometry3d T = cameraPose();
  std::mt19937 rng(11);
  for (PixelFormat format : {PixelFormat::Gray8, PixelFormat::Rgb8, PixelFormat::Bgr8, PixelFormat::BayerRggb8}) {
    SCOPED_TRACE(encodingName(format));
    Image raw(cam.width, cam.height, format);
    raw.stride = std::size_t(cam.width) * bytesPerPixel(format) + 3;
    raw.data.resize(raw.stride * std::size_t(cam.height));
    for (auto& b : raw.data) b = static_cast<std::uint8_t>(rng());
    const cv::Mat rgb = reference::decodeVisible(raw);
    std::vector<std::uint32_t> rgba;
    for (int y = 0; y < rgb.rows; ++y)
      for (int x = 0; x < rgb.cols; ++x) {
        const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
        rgba.push_back(c[0] | (std::uint32_t(c[1]) << 8) | (std::uint32_t(c[2]) << 16) | 0xff000000u);
      }
    Buffer<std::uint32_t> rawBuf(context(), (raw.data.size() + 3) / 4, "raw frame");
    rawBuf.upload(raw.data.data(), raw.data.size());
    GpuVoxelMap map(context());
    Colouriser colouriser(context(), cam, n);
    Stream stream(context());
    stream.begin();
    ColouriseImages images(&rawBuf, nullptr, nullptr);
    images.rgbRaw = ColouriseImages::Raw{format, raw.stride};
    colouriser.record(stream, map, points, n, T, images, 0, st);
    stream.run();
    map.sync();
    reference::VoxelMapReference ref(map.config().voxelSize);
    ref.colourise(sc.points, toGpuCamera(cam, T.inverse(), 0.01f, 16.0f), {&rgba, nullptr, nullptr}, 0, st);
    EXPECT_GT(compareMaps(map.download(), ref, format != PixelFormat::BayerRggb8), 5000u);
    EXPECT_GT(map.counters().rgbSamples, 5000u);
    // A frame too small for its stride, and an encoding the GPU does not decode, are clear errors.
    stream.begin();
    images.rgbRaw->stride = raw.stride + 8;
    EXPECT_THROW(colouriser.record(stream, map, points, n, T, images, 0, st), GpuError);
    images.rgbRaw = ColouriseImages::Raw{PixelFormat::Gray16, raw.stride};
    EXPECT_THROW(colouriser.record(stream, map, points, n, T, images, 0, st), GpuError);
    stream.run();
  }
}

// A wall seen from 25 to 105 degrees off its normal: with maxIncidenceDeg 60, the centroids that
// carry a normal and are seen more obliquely get no sample (counted as oblique) exactly as in the
// CPU reference; the same centroids without normals (w = 1), or with the limit at 90, are all sampled.
TEST_F(ColouriserTest, ObliqueCentroidsGetNoSample) {
  std::vector<glm::vec4> p;
  for (int i = 0; i < 400; ++i)
    for (int j = 0; j < 200; ++j) p.emplace_back(-2.0f + 0.04f * float(i) + 0.003f, 3.0f, 0.01f * float(j) + 0.003f, 1.0f);
  GpuVoxelMap map(context());
  Stream s(context());
  insertAll(context(), map, s, p);
  const std::vector<glm::vec4> c = sortedCentres(context(), map, s, GpuVoxelMap::CentreNormals::Where);
  const std::size_t n = c.size();
  std::vector<glm::vec4> plain = c;
  for (glm::vec4& q : plain) q.w = 1.0f;
  const auto withNormal = std::count_if(c.begin(), c.end(), [](const glm::vec4& q) { return decodeCentreNormal(q.w).has_value(); });
  EXPECT_GT(double(withNormal), 0.9 * double(n));
  // Camera at (0, 0, 1), its axis 65 degrees from the wall's normal (+y), image rows down -z.
  const double a = 65 * M_PI / 180;
  const Eigen::Vector3d z(std::sin(a), std::cos(a), 0), y(0, 0, -1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = Eigen::Vector3d(0, 0, 1);
  const CameraModel cam{200, 150, 120, 120, 99.5, 74.5, 0, 0, 0, 0, 0};
  const GpuCamera g = toGpuCamera(cam, T.inverse(), 0.01f, 200.0f);
  Buffer<std::uint32_t> rgb(context(), 200 * 150, "rgb");
  rgb.upload(std::vector<std::uint32_t>(rgb.size(), 0xff204060u));
  const std::vector<std::uint32_t> rgbCpu(rgb.size(), 0xff204060u);
  Colouriser colouriser(context(), cam, n);
  Buffer<glm::vec4> points(context(), n, "points");
  ColouriseSettings st;
  st.insertGeometry = false;
  const auto run = [&](const std::vector<glm::vec4>& q, float limit) {
    st.maxIncidenceDeg = limit;
    GpuVoxelMap fresh(context());
    insertAll(context(), fresh, s, p);
    points.upload(q);
    s.begin();
    colouriser.record(s, fresh, points, n, T, {&rgb, nullptr, nullptr}, 0, st);
    s.run();
    fresh.sync();
    reference::VoxelMapReference ref(fresh.config().voxelSize);
    ref.insert(p, 0);
    ref.colourise(q, g, {&rgbCpu, nullptr, nullptr}, 0, st);
    expectSameCounters(fresh.counters(), ref.counters());
    compareMaps(fresh.download(), ref, true);
    return std::make_pair(fresh.counters(), fresh.download());
  };
  const auto [limited, limitedMap] = run(c, 60.0f);
  const auto [any, anyMap] = run(c, 90.0f);
  const auto [noNormals, noNormalsMap] = run(plain, 60.0f);
  EXPECT_GT(limited.oblique, 1000u);
  EXPECT_GT(limited.visible, 1000u);
  EXPECT_EQ(limited.visible + limited.oblique, any.visible);
  EXPECT_EQ(any.oblique, 0u);
  EXPECT_EQ(noNormals.oblique, 0u);
  const auto coloured = [](const std::vector<VoxelRecord>& m) {
    return std::count_if(m.begin(), m.end(), [](const VoxelRecord& r) { return r.coloured(); });
  };
  EXPECT_EQ(coloured(noNormalsMap), coloured(anyMap));
  // What the limit kept is seen within 60 degrees, what it dropped beyond (a margin for the
  // normals' own error and the voxel centre standing in for the centroid).
  const auto incidenceDeg = [&](const VoxelRecord& r) {
    const glm::dvec3 x = r.centroid(0.05);
    const Eigen::Vector3d ray = (Eigen::Vector3d(x.x, x.y, x.z) - T.translation()).normalized();
    return std::acos(std::abs(ray.y())) * 180 / M_PI;
  };
  std::set<std::uint64_t> kept;
  for (const VoxelRecord& r : limitedMap)
    if (r.coloured()) {
      kept.insert(r.key);
      EXPECT_LT(incidenceDeg(r), 63.0);
    }
  std::size_t dropped = 0;
  for (const VoxelRecord& r : anyMap)
    if (r.coloured() && !kept.count(r.key)) {
      ++dropped;
      EXPECT_GT(incidenceDeg(r), 57.0);
    }
  EXPECT_GT(dropped, 100u);
}

// CentreFilter::Unobserved: exactly the voxels that lack an RGB or a temperature sample.
TEST_F(ColouriserTest, UnobservedCentroidsAreTheVoxelsWithoutACameraSample) {
  const CameraModel cam = smallCamera();
  const Scene sc = scene(cam, 3);
  const std::size_t n = sc.points.size(), px = sc.rgb.size();
  Buffer<glm::vec4> points(context(), n, "points");
  points.upload(sc.points);
  Buffer<std::uint32_t> rgb(context(), px, "rgb");
  Buffer<float> temperature(context(), px, "temperature");
  rgb.upload(sc.rgb);
  temperature.upload(sc.temperature);
  GpuVoxelMap map(context());
  Colouriser colouriser(context(), cam, n);
  Stream s(context());
  s.begin();
  ColouriseSettings st;
  st.maxRange = 8.0f;
  colouriser.record(s, map, points, n, cameraPose(), {&rgb, &temperature, nullptr}, 0, st);
  s.run();
  map.sync();
  std::vector<glm::dvec3> expected;
  std::size_t all = 0;
  for (const VoxelRecord& v : map.download()) {
    if (v.geo.x == 0) continue;
    ++all;
    if (!v.coloured() || !v.hasTemperature()) expected.push_back(v.centroid(map.config().voxelSize));
  }
  ASSERT_GT(expected.size(), 1000u);
  ASSERT_LT(expected.size() + 1000, all) << "some voxels have both samples";
  Buffer<glm::vec4> out(context(), all, "centres");
  s.begin();
  map.recordCentres(s, out, {}, GpuVoxelMap::CentreFilter::Unobserved);
  s.run();
  ASSERT_EQ(map.centreCount(), expected.size());
  std::vector<glm::vec4> got = out.download();
  got.resize(expected.size());
  const auto less = [](const auto& a, const auto& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
  std::sort(got.begin(), got.end(), less);
  std::sort(expected.begin(), expected.end(), less);
  std::size_t far = 0;
  for (std::size_t i = 0; i < got.size(); ++i) far += glm::length(glm::dvec3(got[i]) - expected[i]) > 1e-4;
  EXPECT_EQ(far, 0u);
}

// A wall at 2 m in front of a wall at 4 m. A narrow camera sees only the front wall: no back-wall
// voxel gets colour. A wide camera sees the back wall around the front one: it colours both,
// but still nothing of the back wall behind the front one.
TEST_F(ColouriserTest, AWallBehindAWallGetsNoColour) {
  std::vector<glm::vec4> p;
  for (int i = 0; i < 400; ++i)
    for (int j = 0; j < 400; ++j) p.push_back({-2.0f + 0.01f * float(i), -2.0f + 0.01f * float(j), 2.0f, 1});
  const std::size_t front = p.size();
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; ++j) p.push_back({-6.0f + 0.04f * float(i), -6.0f + 0.04f * float(j), 4.0f, 1});
  Buffer<glm::vec4> points(context(), p.size(), "walls");
  points.upload(p);
  const auto colouredBack = [&](const CameraModel& cam, std::size_t& colouredFront, std::size_t& hiddenColoured) {
    Buffer<std::uint32_t> rgb(context(), std::size_t(cam.width) * cam.height, "grey");
    rgb.upload(std::vector<std::uint32_t>(rgb.size(), 0xff808080u));
    GpuVoxelMap map(context());
    Colouriser colouriser(context(), cam, p.size());
    Stream s(context());
    s.begin();
    ColouriseSettings st;
    colouriser.record(s, map, points, p.size(), Eigen::Isometry3d::Identity(), {&rgb, nullptr, nullptr}, 0, st);
    s.run();
    map.sync();
    std::size_t back = 0;
    colouredFront = hiddenColoured = 0;
    for (const VoxelRecord& v : map.download()) {
      const glm::dvec3 c = v.centroid(0.05);
      if (!v.coloured()) continue;
      EXPECT_EQ(v.rgb(), glm::u8vec3(128, 128, 128));
      if (c.z < 3) ++colouredFront;
      else {
        ++back;
        hiddenColoured += std::abs(c.x) < 3.6 && std::abs(c.y) < 3.6;  // behind the front wall
      }
    }
    (void)front;
    return back;
  };
  std::size_t front1, hidden1, front2, hidden2;
  EXPECT_EQ(colouredBack({64, 64, 64, 64, 31.5, 31.5, 0, 0, 0, 0, 0}, front1, hidden1), 0u);
  EXPECT_GT(front1, 500u);
  EXPECT_GT(colouredBack({64, 64, 16, 16, 31.5, 31.5, 0, 0, 0, 0, 0}, front2, hidden2), 100u);
  EXPECT_GT(front2, 500u);
  EXPECT_EQ(hidden2, 0u);
}

// One colouriser, frame after frame: a frame's depths must not occlude the next frame's points,
// after the per-point window and after the image passes (which overwrite the depth image with
// window minima) alike. A wall at 4 m, seen after frames that saw only a wall at 2 m in front of
// it, is visible every time.
TEST_F(ColouriserTest, AFramesDepthsAreGoneByTheNextFrame) {
  const auto wall = [](float z, float half) {
    std::vector<glm::vec4> p;
    for (float x = -half; x <= half + 1e-4f; x += 0.1f)
      for (float y = -half; y <= half + 1e-4f; y += 0.1f) p.push_back({x, y, z, 1});
    return p;
  };
  const std::vector<glm::vec4> front = wall(2.0f, 0.8f), back = wall(4.0f, 2.0f);  // all of front in view
  const CameraModel cam{64, 64, 64, 64, 31.5, 31.5, 0, 0, 0, 0, 0};
  ASSERT_LT(2 * back.size(), std::size_t(cam.width * cam.height)) << "sparse: the per-point window";
  Buffer<glm::vec4> frontBuf(context(), front.size(), "front"), backBuf(context(), back.size(), "back");
  frontBuf.upload(front);
  backBuf.upload(back);
  Buffer<std::uint32_t> rgb(context(), std::size_t(cam.width) * cam.height, "grey");
  rgb.upload(std::vector<std::uint32_t>(rgb.size(), 0xff808080u));
  GpuVoxelMap map(context());
  Colouriser colouriser(context(), cam, back.size());
  Stream s(context());
  const auto frame = [&](const Buffer<glm::vec4>& b, std::size_t n, ColouriseSettings::Window window) {
    const VoxelMapCounters before = map.counters();
    ColouriseSettings st;
    st.window = window;
    s.begin();
    colouriser.record(s, map, b, n, Eigen::Isometry3d::Identity(), {&rgb, nullptr, nullptr}, 0, st);
    s.run();
    map.sync();
    return std::pair(map.counters().visible - before.visible, map.counters().occluded - before.occluded);
  };
  using W = ColouriseSettings::Window;
  const auto [frontSeen, frontHidden] = frame(frontBuf, front.size(), W::Auto);
  EXPECT_EQ(frontSeen, front.size());
  EXPECT_EQ(frontHidden, 0u);
  const auto [backSeen, backHidden] = frame(backBuf, back.size(), W::Auto);
  EXPECT_GT(backSeen, back.size() / 2);  // the wall's middle: behind the first frame's wall
  EXPECT_EQ(backHidden, 0u);
  frame(frontBuf, front.size(), W::ImagePasses);
  const auto [afterPassesSeen, afterPassesHidden] = frame(backBuf, back.size(), W::Auto);
  EXPECT_EQ(afterPassesSeen, backSeen);
  EXPECT_EQ(afterPassesHidden, 0u);
  // A frame of few points (under a 16th of the pixels): the next one empties just its pixels.
  const std::vector<glm::vec4> patch = wall(2.0f, 0.5f);
  ASSERT_LT(16 * patch.size(), std::size_t(cam.width * cam.height));
  Buffer<glm::vec4> patchBuf(context(), patch.size(), "patch");
  patchBuf.upload(patch);
  EXPECT_EQ(frame(patchBuf, patch.size(), W::Auto).first, patch.size());
  const auto [afterPatchSeen, afterPatchHidden] = frame(backBuf, back.size(), W::Auto);
  EXPECT_EQ(afterPatchSeen, backSeen);
  EXPECT_EQ(afterPatchHidden, 0u);
  EXPECT_EQ(frame(patchBuf, patch.size(), W::Auto).first, patch.size());
  EXPECT_EQ(frame(patchBuf, patch.size(), W::Auto).first, patch.size()) << "a patch behind nothing";
}

TEST_F(ColouriserTest, BadInputIsAClearErrorOrCounted) {
  const CameraModel cam = smallCamera();
  GpuVoxelMap map(context());
  Colouriser colouriser(context(), cam, 16);
  Buffer<glm::vec4> points(context(), 16, "points");
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<glm::vec4> p(16, glm::vec4(5, 0, 1, 1));
  p[0] = {nan, 0, 0, 1};
  p[1] = {inf, 0, 0, 1};
  p[2] = {0, 0, 1, 1};  // the camera centre
  points.upload(p);
  Buffer<std::uint32_t> tiny(context(), 10, "tiny");
  Stream s(context());
  s.begin();
  EXPECT_THROW(colouriser.record(s, map, points, 16, cameraPose(), {&tiny, nullptr, nullptr}, 0), GpuError);
  EXPECT_THROW(colouriser.record(s, map, points, 17, cameraPose(), {}, 0), GpuError);
  ColouriseSettings bad;
  bad.maxRange = -1;
  EXPECT_THROW(colouriser.record(s, map, points, 16, cameraPose(), {}, 0, bad), GpuError);
  ColouriseSettings badKernel;
  badKernel.temperatureKernel = {1.0f, 0.0f, 0.0f};  // no square quadrant
  EXPECT_THROW(colouriser.record(s, map, points, 16, cameraPose(), {}, 0, badKernel), GpuError);
  colouriser.record(s, map, points, 0, cameraPose(), {}, 0);  // empty cloud: nothing happens
  colouriser.record(s, map, points, 16, cameraPose(), {}, 0);
  s.run();
  map.sync();
  EXPECT_EQ(map.counters().dropped, 2u);
  EXPECT_EQ(map.counters().points, 16u);
  EXPECT_EQ(map.size(), 2u);  // the camera centre's voxel and the 13 points at (5, 0, 1)
  EXPECT_EQ(map.counters().visible, 13u);
  EXPECT_THROW(Colouriser(context(), CameraModel{}, 4), std::exception);
  VoxelMapConfig badCfg;
  badCfg.voxelSize = 0;
  EXPECT_THROW(GpuVoxelMap(context(), badCfg), GpuError);
}

}  // namespace
}  // namespace thermomap::gpu
