#pragma once
// A sparse voxel map that lives on the GPU: an open-addressing hash table (linear probing, power
// of two capacity) keyed by 64-bit packed voxel coordinates, inserted by 64-bit atomicCompSwap or,
// without 64-bit atomics, by a 32-bit owner word per slot (shaders/voxel_table.glsl explains it).
// Every per-voxel field is an integer sum, min or max updated with atomics, so the map's content
// does not depend on thread order: tests compare it bit for bit with tests/reference/voxel_map.
// The map grows (a GPU rehash into twice the capacity) before the load factor could pass
// maxLoad, and streams voxels outside a sphere to a store and back (updateActiveRegion; the store
// is gpu/voxel_store.hpp's, in RAM unless another is given).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "core/time.hpp"
#include "gpu/buffer.hpp"
#include "gpu/indirect.hpp"

namespace thermomap::gpu {

class Context;
class Stream;
class VoxelStore;

inline constexpr std::uint64_t kEmptyVoxelKey = ~0ull;
std::uint64_t packVoxelKey(glm::ivec3 coord);  // 21 bits per axis, coordinates in [-2^20, 2^20)
glm::ivec3 unpackVoxelKey(std::uint64_t key);
// A point's w that carries a unit normal (octahedral, 10 bits per coordinate, as an integer-valued
// float >= 2); w = 1 (or anything below 2) carries none. Decoding gives the normal's direction,
// of length 1/sqrt(3)..1 (normalise it).
float encodeCentreNormal(glm::vec3 unitNormal);
std::optional<glm::vec3> decodeCentreNormal(float w);

// One voxel, as the GPU stores it: 80 bytes per slot in five structure-of-arrays buffers of 16-byte
// elements: what every point touches (key + times, geo), then what only the camera's visible
// points touch (colour, temp, extra); the 32-bit insertion path adds a 4-byte owner word.
struct VoxelRecord {
  std::uint64_t key = kEmptyVoxelKey;
  glm::uvec4 geo{};     // points, sums of the offsets in the voxel (x, y, z; 1/1024 of the edge)
  glm::uvec4 colour{};  // sum w*r, w*g, w*b, sum w (w in 1..63 from range and viewing angle)
  glm::uvec4 temp{};    // samples, sum (1/100 C, two's complement), sum of squares (lo, hi words)
  glm::uvec4 extra{};   // ~min, max (1/100 C, sign bit flipped), hot samples, camera observations
  glm::uvec2 time{0xffffffffu};  // first, ~last observation (ms since the map's epoch)

  glm::dvec3 centroid(double voxelSize) const;
  bool coloured() const { return colour.w != 0; }
  glm::u8vec3 rgb() const;  // weighted mean, rounded; 0 when not coloured
  bool hasTemperature() const { return temp.x != 0; }
  double temperatureMean() const;  // C; NaN without samples
  double temperatureStd() const;   // population standard deviation, C
  double temperatureMin() const, temperatureMax() const;
  double hotProbability() const;   // hot samples / temperature samples; 0 without samples
  std::uint32_t firstMs() const { return time.x; }
  std::uint32_t lastMs() const { return ~time.y; }
};
// A voxel stops taking points, RGB samples or temperature samples once its point count, colour
// weight or |temperature sum| (1/100 C) reaches these; such samples are counted in
// VoxelMapCounters::saturated. Every sum of the record then stays within its 32 bits, even with
// the samples of one dispatch that pass the test together and with the merge of two records at
// their limits: 2^20 points (a static scan's near voxel reaches that after minutes, not a walk's),
// a weight of 2^22 (66k samples at the full weight 63), a temperature sum of 2^29 (180k samples
// at 30 C, 5k at 1000 C).
inline constexpr std::uint32_t kVoxelPointLimit = 1u << 20, kVoxelColourWeightLimit = 1u << 22;
inline constexpr std::int32_t kVoxelTemperatureSumLimit = 1 << 29;
// As the GPU merge kernel, for the stores and download(). A part (geometry, colour,
// temperature with its extremes and hot count) whose merged sums would pass twice its limit keeps
// the record with more samples alone. Returns how many parts did (VoxelMapCounters::saturatedMerges).
int mergeVoxel(VoxelRecord& into, const VoxelRecord& from);
// The GPU adds counts and sums in pairs: (x | y << 32) and (z | w << 32) as two 64-bit sums
// (geo, colour, temp; extra's z, w). The same on the host.
void addPairs64(glm::uvec4& sums, const glm::uvec4& add);

struct VoxelMapConfig {
  float voxelSize = 0.05f;             // metres
  std::size_t initialCapacity = 1 << 16;  // slots, rounded up to a power of two
  double maxLoad = 0.75;               // grow before (voxels + possible new ones) / capacity passes this
  std::size_t maxCapacity = 0;         // slots the table may grow to (rounded down to a power of
                                       // two); 0: the largest table the device can bind
  bool forceTwoPass32 = false;         // use the 32-bit insertion path even with 64-bit atomics
  Nanoseconds epoch = 0;               // observation times are stored in ms since this time
};

struct VoxelMapCounters {
  std::uint64_t points = 0;    // points given to the map
  std::uint64_t inserted = 0;  // points that created a voxel
  std::uint64_t updated = 0;   // points added to an existing voxel
  std::uint64_t dropped = 0;   // points not stored: non-finite or outside the key range, or table full
  std::uint64_t evicted = 0;   // voxels streamed out to the store (during the run)
  std::uint64_t restored = 0;  // voxels streamed back in from the store
  std::uint64_t grows = 0;     // rehashes into a larger table
  std::uint64_t evictionsDeferred = 0;  // active-region updates that left the few voxels outside in place
  // Stored voxels within the active region left in the store because the table, at
  // maxCapacity, had no room for them below maxLoad (they come back at a later update with room).
  std::uint64_t restoresDeferred = 0;
  // Camera work (Colouriser): projected into the image, visible, occluded (depth test), out of
  // view (range or border margin), and samples taken.
  // Oblique: visible map centroids whose normal is too steep to the view (ColouriseSettings::maxIncidenceDeg).
  std::uint64_t projected = 0, visible = 0, occluded = 0, outOfView = 0, oblique = 0;
  std::uint64_t rgbSamples = 0, temperatureSamples = 0, hotSamples = 0;
  std::uint64_t saturated = 0;  // samples left out at a voxel's limits (kVoxelPointLimit and the others)
  std::uint64_t saturatedMerges = 0;  // parts of host-store merges that kept one side (mergeVoxel)
};

// The voxels a camera may see: centroids within halfAngleRad of the axis (unit) as seen from
// apex, at most maxRange away. The default holds everything.
struct ViewCone {
  Eigen::Vector3d apex = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
  double halfAngleRad = M_PI, maxRange = std::numeric_limits<double>::infinity();
};

class GpuVoxelMap {
 public:
  GpuVoxelMap(Context& context, VoxelMapConfig config = {});  // its store in RAM
  GpuVoxelMap(Context& context, VoxelMapConfig config, std::unique_ptr<VoxelStore> store);
  ~GpuVoxelMap();

  const VoxelMapConfig& config() const;
  bool int64Path() const;
  std::size_t capacity() const;
  std::size_t maxCapacity() const;  // the largest table the device can bind
  std::size_t size() const;         // voxels on the GPU, as of the last sync()
  double loadFactor() const { return double(size()) / double(capacity()); }
  std::size_t gpuBytes() const;     // GPU memory of the table (all its buffers)
  std::uint32_t timeMs(Nanoseconds stamp) const;  // stamp -> stored time
  // Moves the time base (VoxelMapConfig::epoch) of a map that holds nothing yet, so that a map
  // made ahead of its data takes the first message's time; std::logic_error once it holds points.
  void setEpoch(Nanoseconds epoch);

  // Records the accumulation of points[0, count) (geometry and time only).
  void recordInsert(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count, Nanoseconds stamp);
  // After the stream has completed: reads and resets the GPU counters, updates size(). Call it
  // once per submission (growth assumes every point recorded since the last sync() may be new).
  // One stream at a time may work on a map.
  void sync();
  VoxelMapCounters counters() const;  // totals up to the last sync()

  // Records the centroids of the GPU's voxels inside `cone` (default: all) into out[0, n) (w = 1;
  // any order), n = centreCount() once the stream has completed; voxels beyond out.size() are left
  // out and counted in centresLeftOut(). Colourise them with insertGeometry off to re-colour the
  // map from a new image. (Centroids are computed in float: exact voxel membership for
  // |coordinates| < 2^13 voxels.)
  // Unobserved: only the voxels that lack an RGB or a temperature sample (the gaps the scans left).
  // CentreNormals::Where: w carries each voxel's surface normal from its 26 neighbours where they
  // lie on a plane (encodeCentreNormal; else w = 1), for ColouriseSettings::maxIncidenceDeg;
  // Required: voxels without one (edges, corners, poles, lone voxels) are left out.
  // Deferred: every voxel in the cone, w = 0 (none computed); then Colouriser::recordVisible lists
  // those each camera sees and recordDeferredNormals gives just them their w (the normal, or 1):
  // the costly normals only where a camera can use them. Sample with ColouriseSettings::requireNormal.
  enum class CentreFilter { All, Unobserved };
  enum class CentreNormals { Off = 0, Where = 1, Required = 2, Deferred = 3 };  // voxel_centres.comp: withNormals
  void recordCentres(Stream& stream, Buffer<glm::vec4>& out, const ViewCone& cone = {},
                     CentreFilter filter = CentreFilter::All, CentreNormals normals = CentreNormals::Off);
  std::size_t centreCount() const;
  std::size_t centresLeftOut() const;
  // The last recordCentres' count where the GPU left it, for passes recorded after it in the same
  // stream (Colouriser::recordVisible over a GpuCount): the frame reads nothing back.
  GpuCount centreCountOnGpu() const;
  // After a Deferred pass into `out` whose centreCount() is count, and the cameras' recordVisible.
  void recordDeferredNormals(Stream& stream, Buffer<glm::vec4>& out, std::size_t count);

  // Synchronous: voxels whose centre is farther than radius from centre go to the store;
  // stored voxels within the radius come back to the GPU. With minOutsideShare > 0 the voxels
  // outside are counted first, and they go out only when they are at least that share of the
  // GPU's voxels (streaming out is a rehash of the whole table; counted in
  // VoxelMapCounters::evictionsDeferred otherwise). Returns whether they went out.
  // outsideCounted: the count of a recordOutsideCount whose stream has completed, taken instead
  // of counting again (the pipeline counts inside a frame's submission, so the frame never waits).
  bool updateActiveRegion(const Eigen::Vector3d& centre, double radius, double minOutsideShare = 0.0,
                          std::optional<std::size_t> outsideCounted = std::nullopt);
  void recordOutsideCount(Stream& stream, const Eigen::Vector3d& centre, double radius);
  std::size_t outsideCount() const;  // of the last recordOutsideCount, once its stream completed
  std::size_t hostStoreSize() const;  // voxels in the store
  VoxelStore& store();
  // Synchronous: the records (one a key, such as a checkpoint's resident voxels) are merged into
  // the GPU's table, growing it as needed.
  void loadRecords(const std::vector<VoxelRecord>& records);
  // Synchronous: every GPU voxel goes to the store (the table is left empty), which then
  // checkpoints: at the end of a run, so that the store holds the whole map.
  void flushToStore();

  // GPU voxels and the store, merged by key, sorted by key. Synchronous.
  std::vector<VoxelRecord> download() const;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::gpu
