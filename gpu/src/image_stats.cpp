#include "gpu/image_stats.hpp"

#include <cmath>

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/stream.hpp"

namespace thermomap::gpu {

namespace {

constexpr std::uint32_t kGroupSize = 256;
constexpr std::uint32_t kPixelsPerThread = 16;  // below this, fewer groups

struct PartialPush {
  std::uint32_t width, height, rowStride;
};
struct MergePush {
  std::uint32_t count;
};

ImageStatsReducer::Path resolve(const Context& context, ImageStatsReducer::Path path) {
  const bool subgroups = context.device().features.subgroupShuffle;
  if (path == ImageStatsReducer::Path::Auto)
    return subgroups ? ImageStatsReducer::Path::Subgroup : ImageStatsReducer::Path::SharedMemory;
  if (path == ImageStatsReducer::Path::Subgroup && !subgroups)
    throw GpuError("ImageStatsReducer: subgroup path requested but '" + context.device().name +
                   "' has no subgroup shuffles in compute shaders (or they were disabled)");
  return path;
}

}  // namespace

ImageStatsReducer::ImageStatsReducer(Context& context, Path path)
    : path_(resolve(context, path)),
      partial_(context, {path_ == Path::Subgroup ? "image_stats_partial_subgroup" : "image_stats_partial_shared",
                         {Access::Read, Access::Write}, sizeof(PartialPush), kGroupSize, {}}),
      merge_(context, {"image_stats_merge", {Access::Read, Access::Write}, sizeof(MergePush), kGroupSize, {}}),
      partials_(context, kMaxPartials, "image stats partials"),
      result_(context, 1, "image stats") {}

void ImageStatsReducer::record(Stream& stream, const Buffer<float>& image, std::uint32_t width, std::uint32_t height,
                               std::uint32_t rowStride) {
  if (rowStride < width)
    throw GpuError("ImageStatsReducer: row stride " + std::to_string(rowStride) + " below width " +
                   std::to_string(width));
  const std::uint64_t needed = height == 0 ? 0 : std::uint64_t(height - 1) * rowStride + width;
  if (needed > image.size())
    throw GpuError("ImageStatsReducer: a " + std::to_string(width) + "x" + std::to_string(height) + " image (stride " +
                   std::to_string(rowStride) + ") needs " + std::to_string(needed) + " floats, buffer '" +
                   image.label() + "' has " + std::to_string(image.size()));
  const std::uint64_t pixels = std::uint64_t(width) * height;
  if (pixels > 0xffffffffull) throw GpuError("ImageStatsReducer: more than 2^32-1 pixels");
  const auto groups = static_cast<std::uint32_t>(std::clamp<std::uint64_t>(
      (pixels + kGroupSize * kPixelsPerThread - 1) / (kGroupSize * kPixelsPerThread), 1, kMaxPartials));
  stream.stage("image_stats");
  stream.dispatch(partial_, groups, {&image, &partials_}, PartialPush{width, height, rowStride});
  recordMerge(stream, groups);
}

void ImageStatsReducer::recordMerge(Stream& stream, std::uint32_t groups) {
  if (groups == 0 || groups > kMaxPartials)
    throw GpuError("ImageStatsReducer: " + std::to_string(groups) + " partials to merge, 1.." +
                   std::to_string(kMaxPartials) + " fit");
  stream.stage("image_stats");
  stream.dispatch(merge_, 1, {&partials_, &result_}, MergePush{groups});
}

ImageStats ImageStatsReducer::result() const {
  GpuMoments m{};
  result_.download(std::span<GpuMoments>(&m, 1));
  ImageStats s;
  s.count = m.n;
  if (m.n == 0) return s;
  const double n = m.n;
  s.mean = m.mean;
  s.sum = s.mean * n;
  const double m2 = std::max(0.0, static_cast<double>(m.m2));
  s.sumSquares = m2 + n * s.mean * s.mean;
  s.stddev = std::sqrt(m2 / n);
  s.min = m.min;
  s.max = m.max;
  return s;
}

}  // namespace thermomap::gpu
