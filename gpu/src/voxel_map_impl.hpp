#pragma once
// Internals of GpuVoxelMap shared with the Colouriser (not a public header).
#include <optional>

#include "gpu/colouriser.hpp"
#include "gpu/gpu_types.hpp"
#include "gpu/indirect.hpp"
#include "gpu/kernel.hpp"
#include "gpu/voxel_map.hpp"
#include "gpu/voxel_store.hpp"

namespace thermomap::gpu {

// shaders/voxel_accumulate.glsl: AccumulateParams
struct AccumulateParams {
  GpuCamera cam;
  glm::vec4 range;    // minRange maxRange depthTolerance rangeWeightScale
  glm::uvec4 flags;   // hasCamera hasRgb hasTemperature hasLabel
  glm::uvec4 window;  // neighbourhood, border margin, time (ms), point count
  glm::vec4 voxel;    // size, 1/size
  glm::uvec4 table;   // capacity, insert geometry, temperature kernel radius
  glm::vec4 taps[9];  // the temperature kernel's quadrant
  glm::uvec4 image;   // a raw RGB frame's format code (gpu/visible_format.hpp), its row stride
  glm::vec4 incidence;  // x: the least cos(incidence) of a point with a normal (0: any); y: requireNormal;
                        // z: only the points of visibleList
};
// shaders/voxel_outside.comp: Push.
struct OutsidePush {
  glm::vec4 centreRadius2;
  std::uint32_t capacity;
  float voxelSize;
};
static_assert(sizeof(OutsidePush) == 24);
// GpuVoxelMap::recordCentres' push constants (shaders/voxel_centres.glsl: Push).
struct CentresPush {
  std::uint32_t capacity, maxOut;
  float voxelSize, cosHalfAngle;
  glm::vec4 apex, axis;
  std::uint32_t onlyUnobserved, withNormals;
  float invVoxelSize;
  std::uint32_t pad = 0;
};
static_assert(sizeof(CentresPush) == 64);
// The accumulation kernel's RGB source (shaders/voxel_accumulate.glsl: kRgbSource).
inline constexpr std::uint32_t kRgba8Image = 0, kRawImage = 1, kRawBayerImage = 2;
static_assert(sizeof(AccumulateParams) == 384);
static_assert(offsetof(AccumulateParams, incidence) == 368);
static_assert(offsetof(AccumulateParams, image) == 352);
static_assert(offsetof(AccumulateParams, range) == 128);
static_assert(offsetof(AccumulateParams, flags) == 144);
static_assert(offsetof(AccumulateParams, window) == 160);
static_assert(offsetof(AccumulateParams, voxel) == 176);
static_assert(offsetof(AccumulateParams, table) == 192);

// shaders/voxel_merge.glsl: MergeParams
struct MergeParams {
  glm::uvec4 info;  // count, keepAll, counter slot, capacity
  glm::vec4 centreRadius2;
  glm::vec4 voxel;
  glm::uvec4 evict;  // room for evicted records (voxel_merge.glsl: Evicted), -, -, -
};
static_assert(sizeof(MergeParams) == 64);
static_assert(offsetof(MergeParams, centreRadius2) == 16);

// shaders/voxel_table.glsl counter slots.
enum VoxelCounter : std::uint32_t {
  cPoints, cNewVoxels, cUpdated, cDropped, cProbeFail, cProjected, cVisible, cOccluded, cRgb, cTemperature,
  cHot, cOutOfView, cMergeNew, cMergeExisting, cEvicted, cRehashNew, cOblique, cEvictListed, cSaturated, kVoxelCounters
};

// shaders/voxel_table.glsl: KeySlot
struct VoxelSlot {
  std::uint64_t key;
  glm::uvec2 time;  // first, ~last
};
static_assert(sizeof(VoxelSlot) == 16);
static_assert(offsetof(VoxelSlot, time) == 8);

struct VoxelTable {
  VoxelTable(Context& context, std::size_t capacity, bool withOwner);
  std::size_t capacity;
  Buffer<VoxelSlot> slots;
  Buffer<std::uint32_t> owner;  // 32-bit path only (one element otherwise)
  Buffer<glm::uvec4> geo;                  // touched by every point, as the slot
  Buffer<glm::uvec4> colour, temp, extra;  // touched by the camera's visible points only
  void recordClear(Stream& stream);
  std::size_t bytes() const;  // GPU memory of the table
};

struct GpuVoxelMap::Impl {
  Context* ctx = nullptr;
  VoxelMapConfig config;
  bool int64 = false;
  std::size_t maxCapacity = 0;
  std::unique_ptr<VoxelTable> table;
  std::vector<std::unique_ptr<VoxelTable>> retired;  // old tables kept until the stream completes
  std::unique_ptr<VoxelTable> spare;  // CPU devices: the table the last active-region update left, reused by the next
  Buffer<std::uint32_t> counters;
  Buffer<AccumulateParams> params;
  Buffer<MergeParams> mergeParams;
  Buffer<std::uint32_t> dummyU32;
  Buffer<float> dummyF32;
  Kernel accumulate, merge;
  std::optional<Kernel> accumulateRaw[2];  // for raw RGB frames, mono/rgb/bgr and Bayer (made at the first)
  std::optional<Kernel> finalize;
  std::optional<Kernel> accumulateList;  // kListVisible (made at the first deferred pass)
  std::optional<IndirectCount> accumulateArgs;  // an accumulation over a count on the GPU
  Kernel centres, centreNormals;
  Buffer<std::uint32_t> centreCounts;  // voxel_centres.glsl: Count
  std::optional<Kernel> outside;       // voxel_outside.comp (made at the first update that asks for it)
  std::optional<Buffer<std::uint32_t>> outsideCount;
  std::optional<Buffer<std::uint32_t>> centreList;  // the slots whose normals are wanted (made at the first such pass)
  std::vector<Buffer<std::uint32_t>> retiredLists;  // smaller lists kept until the stream completes
  std::size_t centresMaxOut = 0;                    // the last pass's output room
  CentresPush centresPush{};                        // the last pass's
  // CentreNormals::Deferred: the centroids some camera saw ([0] count, then indices) and a flag each;
  // the pass they belong to (counted up by each deferred pass).
  std::optional<Buffer<std::uint32_t>> visibleList, visibleSeen;
  std::uint64_t deferredPass = 0;
  std::size_t size = 0, pending = 0;  // voxels at the last sync; new voxels the points recorded since could make
  VoxelMapCounters totals;
  std::unique_ptr<VoxelStore> store;  // the voxels outside the active region

  Impl(Context& context, VoxelMapConfig cfg, std::unique_ptr<VoxelStore> voxelStore);
  // Grows (records a GPU rehash into `stream`) when `incoming` new voxels could pass maxLoad.
  void reserve(Stream& stream, std::size_t incoming);
  // The same for a pass over points[0, count): the calls over one buffer since the last sync()
  // can make at most as many new voxels as the most points any of them took, since they all see
  // the buffer's content at submission (the mapper's second camera colours the first one's scan).
  // A buffer rewritten on the GPU between two such calls of one stream breaks that bound.
  void reserve(Stream& stream, const RawBuffer& points, std::size_t count);
  std::vector<std::pair<const RawBuffer*, std::size_t>> reservedFor;  // since the last sync()
  // Records one accumulation dispatch; params.window.w must hold the count. Listing: the visible
  // points into visibleList (kListVisible); OverList: only the points visibleList holds.
  enum class VisibleList { None, Listing, OverList };
  void recordAccumulate(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count,
                        const AccumulateParams& p, const RawBuffer& depth, const ColouriseImages* images,
                        VisibleList list = VisibleList::None, const GpuCount* gpuCount = nullptr);
  void recordMerge(Stream& stream, VoxelTable& src, std::size_t srcCount, bool keepAll,
                   const Eigen::Vector3d& centre, double radius, std::uint32_t counterSlot,
                   RawBuffer* evicted = nullptr, std::size_t evictRoom = 0);
  void recordFinalize(Stream& stream);
  AccumulateParams baseParams(std::size_t count, Nanoseconds stamp) const;
};

}  // namespace thermomap::gpu
