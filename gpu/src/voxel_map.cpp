#include "gpu/voxel_map.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#include <unordered_map>

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/stream.hpp"
#include "gpu/voxel_store.hpp"
#include "voxel_map_impl.hpp"

namespace thermomap::gpu {

namespace {

constexpr int kKeyBias = 1 << 20;

// Bindings 6..12 of every kernel that includes shaders/voxel_table.glsl.
const std::vector<Access> kTableAccess(7, Access::ReadWrite);

KernelDesc accumulateDesc(bool int64, std::uint32_t rgbSource, bool listVisible = false) {
  // shaders/voxel_accumulate.glsl: the depth and temperature images as texels; VisibleList, Seen
  std::vector<Access> b = {Access::Read, Access::Read, Access::ReadTexels, Access::Read, Access::ReadTexels, Access::Read};
  b.insert(b.end(), kTableAccess.begin(), kTableAccess.end());
  b.insert(b.end(), {Access::ReadWrite, Access::ReadWrite});
  return {int64 ? "voxel_accumulate_int64" : "voxel_accumulate_32", b, 0, 128, {rgbSource, listVisible ? 1u : 0u}};
}

KernelDesc mergeDesc(bool int64) {
  // The source's geometry and extra words are written: merged voxels are marked gone.
  std::vector<Access> b = {Access::Read, Access::ReadWrite, Access::Read, Access::Read, Access::ReadWrite, Access::Read};
  b.insert(b.end(), kTableAccess.begin(), kTableAccess.end());
  b.push_back(Access::Write);  // voxel_merge.glsl: Evicted
  return {int64 ? "voxel_merge_int64" : "voxel_merge_32", b, 0, 128, {}};
}

KernelDesc centresDesc() {
  std::vector<Access> b = {Access::Write, Access::ReadWrite, Access::Write, Access::Read, Access::Read, Access::Read};
  b.insert(b.end(), kTableAccess.begin(), kTableAccess.end());
  return {"voxel_centres", b, sizeof(CentresPush), 128, {}};
}

KernelDesc centreNormalsDesc() {
  return {"voxel_centre_normals",
          {Access::ReadWrite, Access::ReadWrite, Access::Read, Access::ReadTexels4, Access::ReadTexels4, Access::Read},
          sizeof(CentresPush), 128, {}};
}

std::size_t powerOfTwoAtLeast(std::size_t n) { return std::bit_ceil(std::max<std::size_t>(n, 64)); }

}  // namespace

std::uint64_t packVoxelKey(glm::ivec3 c) {
  const auto b = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v + kKeyBias)); };
  return b(c.x) | (b(c.y) << 21) | (b(c.z) << 42);
}

glm::ivec3 unpackVoxelKey(std::uint64_t key) {
  return {static_cast<int>(key & 0x1fffff) - kKeyBias, static_cast<int>((key >> 21) & 0x1fffff) - kKeyBias,
          static_cast<int>((key >> 42) & 0x1fffff) - kKeyBias};
}

// shaders/centre_normal.glsl, the same arithmetic.
namespace {
glm::vec2 octahedralFold(glm::vec2 o) {
  return {(1.0f - std::abs(o.y)) * (o.x >= 0.0f ? 1.0f : -1.0f), (1.0f - std::abs(o.x)) * (o.y >= 0.0f ? 1.0f : -1.0f)};
}
}  // namespace

float encodeCentreNormal(glm::vec3 n) {
  const float l1 = (std::abs(n.x) + std::abs(n.y)) + std::abs(n.z);
  glm::vec2 o(n.x / l1, n.y / l1);
  if (n.z < 0.0f) o = octahedralFold(o);
  const auto quantise = [](float v) {
    const float scaled = (v * 0.5f + 0.5f) * 1023.0f + 0.5f;
    return std::min(static_cast<std::uint32_t>(scaled), 1023u);
  };
  return float(2u + (quantise(o.x) | (quantise(o.y) << 10)));
}

std::optional<glm::vec3> decodeCentreNormal(float w) {
  if (!(w >= 2.0f) || !(w < 16777216.0f)) return std::nullopt;
  const std::uint32_t code = static_cast<std::uint32_t>(w) - 2u;
  glm::vec2 o(float(code & 1023u) * (2.0f / 1023.0f) - 1.0f, float((code >> 10) & 1023u) * (2.0f / 1023.0f) - 1.0f);
  const float z = (1.0f - std::abs(o.x)) - std::abs(o.y);
  return glm::vec3(z < 0.0f ? octahedralFold(o) : o, z);
}

glm::dvec3 VoxelRecord::centroid(double voxelSize) const {
  const glm::dvec3 c(unpackVoxelKey(key));
  if (geo.x == 0) return (c + 0.5) * voxelSize;
  const double n = geo.x;
  const glm::dvec3 offset((geo.y / n + 0.5) / 1024.0, (geo.z / n + 0.5) / 1024.0, (geo.w / n + 0.5) / 1024.0);
  return (c + offset) * voxelSize;
}

glm::u8vec3 VoxelRecord::rgb() const {
  if (colour.w == 0) return {0, 0, 0};
  const auto mean = [&](std::uint32_t s) {
    return static_cast<std::uint8_t>(std::min<std::uint64_t>(255, (2ull * s + colour.w) / (2ull * colour.w)));
  };
  return {mean(colour.x), mean(colour.y), mean(colour.z)};
}

double VoxelRecord::temperatureMean() const {
  if (temp.x == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(static_cast<std::int32_t>(temp.y)) / temp.x / 100.0;
}

double VoxelRecord::temperatureStd() const {
  if (temp.x == 0) return std::numeric_limits<double>::quiet_NaN();
  const double n = temp.x;
  const double mean = static_cast<double>(static_cast<std::int32_t>(temp.y)) / n;
  const double sq = static_cast<double>((std::uint64_t(temp.w) << 32) | temp.z) / n;
  return std::sqrt(std::max(0.0, sq - mean * mean)) / 100.0;
}

double VoxelRecord::temperatureMin() const {
  if (temp.x == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<std::int32_t>(~extra.x ^ 0x80000000u) / 100.0;
}

double VoxelRecord::temperatureMax() const {
  if (temp.x == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<std::int32_t>(extra.y ^ 0x80000000u) / 100.0;
}

double VoxelRecord::hotProbability() const { return temp.x == 0 ? 0.0 : double(extra.z) / double(temp.x); }

void addPairs64(glm::uvec4& g, const glm::uvec4& add) {
  const auto add64 = [](std::uint32_t& lo, std::uint32_t& hi, std::uint32_t addLo, std::uint32_t addHi) {
    const std::uint64_t sum = ((std::uint64_t(hi) << 32) | lo) + ((std::uint64_t(addHi) << 32) | addLo);
    lo = static_cast<std::uint32_t>(sum);
    hi = static_cast<std::uint32_t>(sum >> 32);
  };
  add64(g.x, g.y, add.x, add.y);
  add64(g.z, g.w, add.z, add.w);
}

int mergeVoxel(VoxelRecord& a, const VoxelRecord& b) {
  int keptOne = 0;
  if (std::uint64_t(a.geo.x) + b.geo.x <= 2ull * kVoxelPointLimit) {
    addPairs64(a.geo, b.geo);
  } else {
    ++keptOne;
    if (b.geo.x > a.geo.x) a.geo = b.geo;
  }
  if (std::uint64_t(a.colour.w) + b.colour.w <= 2ull * kVoxelColourWeightLimit) {
    addPairs64(a.colour, b.colour);
  } else {
    ++keptOne;
    if (b.colour.w > a.colour.w) a.colour = b.colour;
  }
  const std::int64_t tempSum = std::int64_t(std::int32_t(a.temp.y)) + std::int32_t(b.temp.y);
  if (std::abs(tempSum) <= 2ll * kVoxelTemperatureSumLimit) {
    addPairs64(a.temp, b.temp);
    a.extra.x = std::max(a.extra.x, b.extra.x);
    a.extra.y = std::max(a.extra.y, b.extra.y);
    a.extra.z += b.extra.z;  // hot samples, at most the temperature samples: no carry
  } else {
    ++keptOne;
    if (b.temp.x > a.temp.x) {
      a.temp = b.temp;
      a.extra.x = b.extra.x;
      a.extra.y = b.extra.y;
      a.extra.z = b.extra.z;
    }
  }
  a.extra.w += b.extra.w;  // observations
  a.time = glm::min(a.time, b.time);
  return keptOne;
}

VoxelTable::VoxelTable(Context& context, std::size_t cap, bool withOwner)
    : capacity(cap),
      slots(context, cap, "voxel keys and times"),
      owner(context, withOwner ? cap : 1, "voxel owners"),
      geo(context, cap, "voxel geometry"),
      colour(context, cap, "voxel colour"),
      temp(context, cap, "voxel temperature"),
      extra(context, cap, "voxel extra") {}

void VoxelTable::recordClear(Stream& stream) {
  stream.fill(slots, 0xffffffffu);  // empty key, no observation time
  stream.fill(owner, 0);
  stream.fill(geo, 0);
  stream.fill(colour, 0);
  stream.fill(temp, 0);
  stream.fill(extra, 0);
}

std::size_t VoxelTable::bytes() const {
  return slots.bytes() + owner.bytes() + geo.bytes() + colour.bytes() + temp.bytes() + extra.bytes();
}

GpuVoxelMap::Impl::Impl(Context& context, VoxelMapConfig cfg, std::unique_ptr<VoxelStore> voxelStore)
    : ctx(&context),
      config(cfg),
      int64(context.device().features.bufferInt64Atomics && !cfg.forceTwoPass32),
      counters(context, kVoxelCounters, "voxel counters"),
      params(context, 1, "accumulate params"),
      mergeParams(context, 1, "merge params"),
      dummyU32(context, 1, "no image"),
      dummyF32(context, 1, "no temperature"),
      accumulate(context, accumulateDesc(int64, kRgba8Image)),
      merge(context, mergeDesc(int64)),
      centres(context, centresDesc()),
      centreNormals(context, centreNormalsDesc()),
      centreCounts(context, 3, "voxel centre counts"),
      store(voxelStore ? std::move(voxelStore) : std::make_unique<MemoryVoxelStore>(cfg.voxelSize)) {
  if (!(cfg.voxelSize > 0.0f) || !std::isfinite(cfg.voxelSize))
    throw GpuError("GpuVoxelMap: voxelSize must be positive and finite");
  if (!(cfg.maxLoad > 0.05 && cfg.maxLoad < 0.95)) throw GpuError("GpuVoxelMap: maxLoad must be in (0.05, 0.95)");
  if (!int64) finalize.emplace(context, KernelDesc{"voxel_finalize32", {Access::ReadWrite}, 4, 256, {}});
  maxCapacity = std::bit_floor(std::min({maxBindableElements(context, sizeof(glm::uvec4)), std::size_t(1) << 31}));
  if (cfg.maxCapacity != 0) maxCapacity = std::min(maxCapacity, std::bit_floor(std::max<std::size_t>(cfg.maxCapacity, 64)));
  table = std::make_unique<VoxelTable>(context, std::min(maxCapacity, powerOfTwoAtLeast(cfg.initialCapacity)), !int64);
  Stream s(context);
  s.begin();
  table->recordClear(s);
  s.fill(counters, 0);
  s.run();
}

AccumulateParams GpuVoxelMap::Impl::baseParams(std::size_t count, Nanoseconds stamp) const {
  AccumulateParams p{};
  p.window = {0u, 0u, 0u, static_cast<std::uint32_t>(count)};
  const Nanoseconds ms = std::max<Nanoseconds>(0, (stamp - config.epoch) / 1'000'000);
  p.window.z = static_cast<std::uint32_t>(std::min<Nanoseconds>(ms, 0xffffffffll));
  p.voxel = {config.voxelSize, 1.0f / config.voxelSize, 0.0f, 0.0f};
  p.table = {static_cast<std::uint32_t>(table->capacity), 1u, 0u, 0u};
  return p;
}

void GpuVoxelMap::Impl::recordFinalize(Stream& stream) {
  if (!finalize) return;
  const auto cap = static_cast<std::uint32_t>(table->capacity);
  stream.dispatch(*finalize, finalize->groupsFor(cap), {&table->owner}, cap);
}

void GpuVoxelMap::Impl::recordMerge(Stream& stream, VoxelTable& src, std::size_t srcCount, bool keepAll,
                                    const Eigen::Vector3d& centre, double radius, std::uint32_t counterSlot,
                                    RawBuffer* evicted, std::size_t evictRoom) {
  MergeParams m{};
  m.info = {static_cast<std::uint32_t>(srcCount), keepAll ? 1u : 0u, counterSlot,
            static_cast<std::uint32_t>(table->capacity)};
  m.centreRadius2 = {static_cast<float>(centre.x()), static_cast<float>(centre.y()), static_cast<float>(centre.z()),
                     static_cast<float>(radius * radius)};
  m.voxel = {config.voxelSize, 1.0f / config.voxelSize, 0.0f, 0.0f};
  m.evict = {evicted ? static_cast<std::uint32_t>(evictRoom) : 0u, 0u, 0u, 0u};
  stream.update(mergeParams, &m, sizeof(m));
  VoxelTable& t = *table;
  stream.dispatch(merge, merge.groupsFor(srcCount),
                  {&src.slots, &src.geo, &src.colour, &src.temp, &src.extra, &mergeParams, &t.slots, &t.owner,
                   &t.geo, &t.colour, &t.temp, &t.extra, &counters, evicted ? evicted : &dummyU32},
                  nullptr, 0);
  recordFinalize(stream);
}

void GpuVoxelMap::Impl::reserve(Stream& stream, const RawBuffer& points, std::size_t count) {
  auto it = std::find_if(reservedFor.begin(), reservedFor.end(), [&](const auto& r) { return r.first == &points; });
  if (it == reservedFor.end()) {
    reservedFor.emplace_back(&points, count);
    reserve(stream, count);
  } else if (count > it->second) {
    reserve(stream, count - it->second);
    it->second = count;
  }
}

void GpuVoxelMap::Impl::reserve(Stream& stream, std::size_t incoming) {
  pending += incoming;
  std::size_t cap = table->capacity;
  while (cap < maxCapacity && double(size + pending) > config.maxLoad * double(cap)) cap *= 2;
  if (cap == table->capacity) return;
  spare.reset();  // of the old capacity
  stream.stage("voxel grow");
  auto old = std::move(table);
  table = std::make_unique<VoxelTable>(*ctx, cap, !int64);
  table->recordClear(stream);
  recordMerge(stream, *old, old->capacity, true, Eigen::Vector3d::Zero(), 0.0, cRehashNew);
  retired.push_back(std::move(old));
  ++totals.grows;
}

void GpuVoxelMap::Impl::recordAccumulate(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count,
                                         const AccumulateParams& p, const RawBuffer& depth,
                                         const ColouriseImages* images, VisibleList list, const GpuCount* gpuCount) {
  if (count > points.size())
    throw GpuError("GpuVoxelMap: " + std::to_string(count) + " points in a buffer of " + std::to_string(points.size()));
  if (count == 0) return;
  AccumulateParams q = p;
  q.table.x = static_cast<std::uint32_t>(table->capacity);
  stream.update(params, &q, sizeof(q));
  const RawBuffer* rgb = images && images->rgb ? images->rgb : &dummyU32;
  const RawBuffer* temperature = images && images->temperature ? static_cast<const RawBuffer*>(images->temperature)
                                                               : &dummyF32;
  const RawBuffer* label = images && images->hotLabel ? images->hotLabel : &dummyU32;
  // shaders/voxel_accumulate.glsl: kRgbSource
  const std::uint32_t source = !images || !images->rgb || !images->rgbRaw        ? kRgba8Image
                               : images->rgbRaw->format == PixelFormat::BayerRggb8 ? kRawBayerImage
                                                                                   : kRawImage;
  std::optional<Kernel>& variant = accumulateRaw[source == kRawBayerImage ? 1 : 0];
  if (source != kRgba8Image && !variant) variant.emplace(*ctx, accumulateDesc(int64, source));
  const bool listVisible = list == VisibleList::Listing;
  if (listVisible && !accumulateList) accumulateList.emplace(*ctx, accumulateDesc(int64, kRgba8Image, true));
  if (list != VisibleList::None && (!visibleList || visibleList->size() < count + 1))
    throw GpuError("GpuVoxelMap: listing the visible ones of " + std::to_string(count) +
                   " points without a deferred centroid pass of that many (recordCentres, CentreNormals::Deferred)");
  Kernel& kernel = listVisible ? *accumulateList : source == kRgba8Image ? accumulate : *variant;
  VoxelTable& t = *table;
  const std::initializer_list<const RawBuffer*> bindings = {
      &points, &params, &depth, rgb, temperature, label, &t.slots, &t.owner, &t.geo, &t.colour,
      &t.temp, &t.extra, &counters, list != VisibleList::None ? &*visibleList : &dummyU32,
      listVisible ? &*visibleSeen : &dummyU32};
  if (gpuCount) {
    // The point count (window.w, `count` being its bound) comes from the GPU, and with it the groups.
    if (!accumulateArgs) accumulateArgs.emplace(*ctx, "voxel accumulate count");
    accumulateArgs->record(stream, *gpuCount->buffer, gpuCount->word, static_cast<std::uint32_t>(count), kernel);
    stream.copy(accumulateArgs->buffer(), params, sizeof(std::uint32_t), IndirectCount::kCountWord * sizeof(std::uint32_t),
                offsetof(AccumulateParams, window) + 3 * sizeof(std::uint32_t));
    accumulateArgs->dispatch(stream, kernel, bindings, nullptr, 0);
  } else {
    stream.dispatch(kernel, kernel.groupsFor(count), bindings, nullptr, 0);
  }
  if (!listVisible) recordFinalize(stream);
}

GpuVoxelMap::GpuVoxelMap(Context& context, VoxelMapConfig config) : GpuVoxelMap(context, config, nullptr) {}
GpuVoxelMap::GpuVoxelMap(Context& context, VoxelMapConfig config, std::unique_ptr<VoxelStore> store)
    : impl_(std::make_unique<Impl>(context, config, std::move(store))) {}
GpuVoxelMap::~GpuVoxelMap() = default;

const VoxelMapConfig& GpuVoxelMap::config() const { return impl_->config; }
bool GpuVoxelMap::int64Path() const { return impl_->int64; }
std::size_t GpuVoxelMap::capacity() const { return impl_->table->capacity; }
std::size_t GpuVoxelMap::maxCapacity() const { return impl_->maxCapacity; }
std::size_t GpuVoxelMap::size() const { return impl_->size; }
std::size_t GpuVoxelMap::gpuBytes() const {
  const Impl& m = *impl_;
  return m.table->bytes() + (m.spare ? m.spare->bytes() : 0) + (m.centreList ? m.centreList->bytes() : 0);
}
std::size_t GpuVoxelMap::hostStoreSize() const { return impl_->store->size(); }
VoxelStore& GpuVoxelMap::store() { return *impl_->store; }
VoxelMapCounters GpuVoxelMap::counters() const { return impl_->totals; }

std::uint32_t GpuVoxelMap::timeMs(Nanoseconds stamp) const { return impl_->baseParams(0, stamp).window.z; }

void GpuVoxelMap::setEpoch(Nanoseconds epoch) {
  Impl& m = *impl_;
  // (A store may hold a resumed run's voxels: the pipeline checks that their epoch is this one.)
  if (m.size != 0 || m.pending != 0 || m.totals.points != 0)
    throw std::logic_error("GpuVoxelMap::setEpoch: the map already holds points (times are stored against its epoch)");
  m.config.epoch = epoch;
}

void GpuVoxelMap::recordInsert(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count, Nanoseconds stamp) {
  impl_->reserve(stream, points, count);
  stream.stage("voxel insert");
  impl_->recordAccumulate(stream, points, count, impl_->baseParams(count, stamp), impl_->dummyU32, nullptr);
}

void GpuVoxelMap::sync() {
  Impl& m = *impl_;
  const auto c = m.counters.download();
  VoxelMapCounters& t = m.totals;
  t.points += c[cPoints];
  t.inserted += c[cNewVoxels];
  t.updated += c[cUpdated];
  t.dropped += c[cDropped] + c[cProbeFail];
  t.projected += c[cProjected];
  t.visible += c[cVisible];
  t.occluded += c[cOccluded];
  t.outOfView += c[cOutOfView];
  t.oblique += c[cOblique];
  t.rgbSamples += c[cRgb];
  t.temperatureSamples += c[cTemperature];
  t.hotSamples += c[cHot];
  t.saturated += c[cSaturated];
  m.size += c[cNewVoxels];
  m.pending = 0;
  m.reservedFor.clear();
  m.retired.clear();
  m.retiredLists.clear();
  const std::vector<std::uint32_t> zeros(kVoxelCounters, 0u);
  m.counters.upload(zeros);
}

void GpuVoxelMap::recordCentres(Stream& stream, Buffer<glm::vec4>& out, const ViewCone& cone, CentreFilter filter,
                                CentreNormals normals) {
  Impl& m = *impl_;
  const CentresPush push{static_cast<std::uint32_t>(m.table->capacity), static_cast<std::uint32_t>(out.size()),
                  m.config.voxelSize, cone.halfAngleRad >= M_PI ? -2.0f : float(std::cos(cone.halfAngleRad)),
                  glm::vec4(float(cone.apex.x()), float(cone.apex.y()), float(cone.apex.z()),
                            std::isfinite(cone.maxRange) ? float(cone.maxRange) : std::numeric_limits<float>::max()),
                  glm::vec4(glm::vec3(float(cone.axis.x()), float(cone.axis.y()), float(cone.axis.z())), 0.0f),
                  filter == CentreFilter::Unobserved ? 1u : 0u, static_cast<std::uint32_t>(normals),
                  1.0f / m.config.voxelSize};  // as baseParams' voxel.y
  VoxelTable& t = *m.table;
  const bool withNormals = normals == CentreNormals::Where || normals == CentreNormals::Required;
  const auto ensure = [&](std::optional<Buffer<std::uint32_t>>& b, std::size_t n, const char* label) {
    if (b && b->size() >= n) return;
    if (b) m.retiredLists.push_back(std::move(*b));  // the stream may still use it
    b.emplace(*m.ctx, std::max<std::size_t>(n, 1), label);
  };
  if (withNormals) ensure(m.centreList, out.size(), "voxel centre list");
  // `out` gets new content: a later pass over it may make voxels an earlier one could not.
  std::erase_if(m.reservedFor, [&](const auto& r) { return r.first == &out; });
  m.centresMaxOut = out.size();
  m.centresPush = push;
  stream.stage("voxel centres");
  stream.fill(m.centreCounts, 0);
  if (normals == CentreNormals::Deferred) {
    ensure(m.visibleList, out.size() + 1, "visible centre list");
    ensure(m.visibleSeen, out.size(), "visible centre flags");
    ++m.deferredPass;
    stream.fill(*m.visibleList, 0);
    stream.fill(*m.visibleSeen, 0);
  }
  stream.dispatch(m.centres, m.centres.groupsFor(t.capacity),
                  {&out, &m.centreCounts, withNormals ? &*m.centreList : &m.dummyU32, &m.dummyU32, &m.dummyU32,
                   &m.dummyU32, &t.slots, &t.owner, &t.geo, &t.colour, &t.temp, &t.extra, &m.counters},
                  push);
  if (!withNormals) return;
  stream.stage("voxel normals");
  stream.dispatch(m.centreNormals, m.centreNormals.groupsFor(out.size()),
                  {&out, &m.centreCounts, &*m.centreList, &t.slots, &t.geo, &m.dummyU32}, push);
}

void GpuVoxelMap::recordDeferredNormals(Stream& stream, Buffer<glm::vec4>& out, std::size_t count) {
  Impl& m = *impl_;
  if (!m.visibleList || m.centresPush.withNormals != static_cast<std::uint32_t>(CentreNormals::Deferred) ||
      count > m.centresMaxOut || out.size() < m.centresMaxOut)
    throw GpuError("GpuVoxelMap::recordDeferredNormals: not after a deferred centroid pass into this buffer");
  if (count == 0) return;
  VoxelTable& t = *m.table;
  CentresPush push = m.centresPush;
  push.capacity = static_cast<std::uint32_t>(t.capacity);  // the table may have grown since the pass
  stream.stage("voxel normals");
  stream.dispatch(m.centreNormals, m.centreNormals.groupsFor(count),
                  {&out, &m.centreCounts, &m.dummyU32, &t.slots, &t.geo, &*m.visibleList}, push);
}

std::size_t GpuVoxelMap::centreCount() const {
  return std::min<std::size_t>(impl_->centreCounts.download()[0], impl_->centresMaxOut);
}

std::size_t GpuVoxelMap::centresLeftOut() const { return impl_->centreCounts.download()[1]; }

GpuCount GpuVoxelMap::centreCountOnGpu() const { return {&impl_->centreCounts, 0, impl_->centresMaxOut}; }

namespace {

// shaders/voxel_key.glsl: voxelPresent
bool present(const glm::uvec4& geo, const glm::uvec4& extra) { return geo.x != 0 || extra.w != 0; }

// In blocks of slots: a few MB of scratch stay in cache, where whole-table copies (80 bytes a
// slot, fresh pages) cost more than the reading itself (a checkpoint reads the table each time).
std::vector<VoxelRecord> readTable(const VoxelTable& t, std::size_t count) {
  constexpr std::size_t kBlock = 1 << 14;
  std::vector<VoxelSlot> slots(kBlock);
  std::vector<glm::uvec4> geo(kBlock), colour(kBlock), temp(kBlock), extra(kBlock);
  std::vector<VoxelRecord> out;
  const std::size_t n = std::min(count, t.capacity);
  for (std::size_t first = 0; first < n; first += kBlock) {
    const std::size_t m = std::min(kBlock, n - first);
    t.slots.download(std::span<VoxelSlot>(slots.data(), m), first);
    t.geo.download(std::span<glm::uvec4>(geo.data(), m), first);
    t.colour.download(std::span<glm::uvec4>(colour.data(), m), first);
    t.temp.download(std::span<glm::uvec4>(temp.data(), m), first);
    t.extra.download(std::span<glm::uvec4>(extra.data(), m), first);
    for (std::size_t i = 0; i < m; ++i) {
      if (slots[i].key == kEmptyVoxelKey || !present(geo[i], extra[i])) continue;
      out.push_back({slots[i].key, geo[i], colour[i], temp[i], extra[i], slots[i].time});
    }
  }
  return out;
}

void recordOutsidePass(GpuVoxelMap::Impl& m, Stream& s, const Eigen::Vector3d& centre, double radius) {
  if (!m.outside) {
    m.outside.emplace(*m.ctx, KernelDesc{"voxel_outside", {Access::Read, Access::Read, Access::ReadWrite, Access::Read},
                                         sizeof(OutsidePush), 128, {}});
    m.outsideCount.emplace(*m.ctx, 1, "voxels outside");
  }
  const OutsidePush push{glm::vec4(float(centre.x()), float(centre.y()), float(centre.z()), float(radius * radius)),
                         static_cast<std::uint32_t>(m.table->capacity), m.config.voxelSize};  // as recordMerge's
  s.stage("voxel outside");
  s.fill(*m.outsideCount, 0);
  s.dispatch(*m.outside, m.outside->groupsFor(m.table->capacity),
             {&m.table->slots, &m.table->geo, &*m.outsideCount, &m.table->extra}, push);
}

std::size_t countOutside(GpuVoxelMap::Impl& m, const Eigen::Vector3d& centre, double radius) {
  Stream s(*m.ctx);
  s.begin();
  recordOutsidePass(m, s, centre, radius);
  s.run();
  return m.outsideCount->download()[0];
}

void streamOut(GpuVoxelMap::Impl& m, const Eigen::Vector3d& centre, double radius) {
  // Rehash the table into a fresh one of the same capacity, keeping what is within the sphere.
  Stream s(*m.ctx);
  s.begin();
  auto old = std::move(m.table);
  if (m.spare && m.spare->capacity == old->capacity) m.table = std::move(m.spare);
  else m.table = std::make_unique<VoxelTable>(*m.ctx, old->capacity, !m.int64);
  m.table->recordClear(s);
  // The voxels that leave come back packed (at most every voxel held leaves), so that only they
  // are read back, not the whole old table.
  const std::size_t room = m.size + 1;
  Buffer<glm::uvec4> evicted(*m.ctx, 5 * room, "evicted voxels");
  m.recordMerge(s, *old, old->capacity, false, centre, radius, cRehashNew, &evicted, room);
  s.run();
  const auto c = m.counters.download();
  const std::size_t listed = std::min<std::size_t>(c[cEvictListed], room);
  std::vector<glm::uvec4> words(5 * listed);
  if (listed > 0) evicted.download(words.data(), words.size() * sizeof(glm::uvec4));
  std::vector<VoxelRecord> leaving(listed);
  for (std::size_t i = 0; i < listed; ++i) {
    const glm::uvec4* w = &words[5 * i];
    VoxelRecord& r = leaving[i];
    r.key = std::uint64_t(w[0].x) | (std::uint64_t(w[0].y) << 32);
    r.time = {w[0].z, w[0].w};
    r.geo = w[1];
    r.colour = w[2];
    r.temp = w[3];
    r.extra = w[4];
  }
  m.totals.saturatedMerges += m.store->add(leaving);
  // No room left (the voxel count was off): what kept a count in the old table was evicted.
  if (c[cEvictListed] > room) m.totals.saturatedMerges += m.store->add(readTable(*old, old->capacity));
  m.size = c[cRehashNew];
  m.totals.evicted += c[cEvicted];
  // On a CPU device the old table stays as the next update's target: a fresh one's first touch
  // (page faults over 80 bytes a slot) cost more than the rehash itself.
  if (m.ctx->device().type == DeviceType::Cpu) m.spare = std::move(old);
  else old.reset();
  const std::vector<std::uint32_t> zeros(kVoxelCounters, 0u);
  m.counters.upload(zeros);
}

void mergeIntoTable(GpuVoxelMap::Impl& m, const std::vector<VoxelRecord>& records);

void streamIn(GpuVoxelMap::Impl& m, const Eigen::Vector3d& centre, double radius) {
  // A table at maxCapacity takes stored voxels only up to maxLoad: the merge must find a slot
  // for every one (a voxel that found none would be lost); the farther ones wait in the store.
  const auto room = static_cast<std::size_t>(std::max(0.0, m.config.maxLoad * double(m.maxCapacity) - double(m.size)));
  std::size_t leftWithin = 0;
  const std::vector<VoxelRecord> back = m.store->takeWithin(centre, radius, room, leftWithin);
  m.totals.restoresDeferred += leftWithin;
  mergeIntoTable(m, back);
  m.totals.restored += back.size();
}

void mergeIntoTable(GpuVoxelMap::Impl& m, const std::vector<VoxelRecord>& back) {
  if (back.empty()) return;
  const Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // keepAll: the sphere does not matter
  const double radius = 0.0;
  const std::vector<std::uint32_t> zeros(kVoxelCounters, 0u);
  const std::size_t n = back.size();
  VoxelTable src(*m.ctx, n, false);
  std::vector<VoxelSlot> slots(n);
  std::vector<glm::uvec4> geo(n), colour(n), temp(n), extra(n);
  for (std::size_t i = 0; i < n; ++i) {
    slots[i] = {back[i].key, back[i].time};
    geo[i] = back[i].geo;
    colour[i] = back[i].colour;
    temp[i] = back[i].temp;
    extra[i] = back[i].extra;
  }
  src.slots.upload(slots);
  src.geo.upload(geo);
  src.colour.upload(colour);
  src.temp.upload(temp);
  src.extra.upload(extra);
  Stream in(*m.ctx);
  in.begin();
  m.reserve(in, n);
  m.recordMerge(in, src, n, true, centre, radius, cMergeNew);
  in.run();
  const auto c2 = m.counters.download();
  // Below maxLoad every probe finds a slot; a failure would be a bug, so it fails loudly.
  if (c2[cProbeFail] != 0)
    throw GpuError("GpuVoxelMap: " + std::to_string(c2[cProbeFail]) + " stored voxels found no slot streaming back in");
  m.size += c2[cMergeNew];
  m.pending = 0;
  m.reservedFor.clear();
  m.retired.clear();
  m.retiredLists.clear();
  m.counters.upload(zeros);
}

void checkpointStore(GpuVoxelMap::Impl& m) {
  m.store->checkpoint(m.store->keepsResident() ? readTable(*m.table, m.table->capacity) : std::vector<VoxelRecord>{});
}

}  // namespace

void GpuVoxelMap::recordOutsideCount(Stream& stream, const Eigen::Vector3d& centre, double radius) {
  recordOutsidePass(*impl_, stream, centre, radius);
}

std::size_t GpuVoxelMap::outsideCount() const {
  if (!impl_->outsideCount) throw GpuError("GpuVoxelMap::outsideCount: no recordOutsideCount before");
  return impl_->outsideCount->download()[0];
}

bool GpuVoxelMap::updateActiveRegion(const Eigen::Vector3d& centre, double radius, double minOutsideShare,
                                     std::optional<std::size_t> outsideCounted) {
  Impl& m = *impl_;
  sync();
  const auto outside = [&] { return outsideCounted ? *outsideCounted : countOutside(m, centre, radius); };
  const bool out = minOutsideShare <= 0.0 || m.size == 0 || double(outside()) >= minOutsideShare * double(m.size);
  if (out) streamOut(m, centre, radius);
  else ++m.totals.evictionsDeferred;
  streamIn(m, centre, radius);
  checkpointStore(m);
  return out;
}

void GpuVoxelMap::loadRecords(const std::vector<VoxelRecord>& records) {
  sync();
  mergeIntoTable(*impl_, records);
}

void GpuVoxelMap::flushToStore() {
  Impl& m = *impl_;
  sync();
  // A sphere no voxel centre lies in: everything leaves (not counted as the run's evictions).
  const std::uint64_t evicted = m.totals.evicted;
  streamOut(m, Eigen::Vector3d::Zero(), 0.0);
  m.totals.evicted = evicted;
  m.store->checkpoint({});
}

std::vector<VoxelRecord> GpuVoxelMap::download() const {
  const Impl& m = *impl_;
  std::unordered_map<std::uint64_t, VoxelRecord> all;
  m.store->forEach([&](const VoxelRecord& r) { all.emplace(r.key, r); });
  for (const VoxelRecord& r : readTable(*m.table, m.table->capacity)) {
    auto [it, fresh] = all.try_emplace(r.key, r);
    if (!fresh) mergeVoxel(it->second, r);
  }
  std::vector<VoxelRecord> out;
  out.reserve(all.size());
  for (auto& [k, r] : all) out.push_back(r);
  std::sort(out.begin(), out.end(), [](const VoxelRecord& a, const VoxelRecord& b) { return a.key < b.key; });
  return out;
}

}  // namespace thermomap::gpu
