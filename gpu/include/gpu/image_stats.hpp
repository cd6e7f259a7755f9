#pragma once
// Count, sum, sum of squares, mean, standard deviation, min and max of the valid (finite) pixels
// of a float image, reduced on the GPU in two passes (per-group partials, then one merge).
// Subgroup shuffles combine the threads of a group where the device has them, a shared-memory
// tree otherwise. Used by the thermal threshold (mu + k sigma).
#include <cstdint>
#include <vector>

#include "gpu/buffer.hpp"
#include "gpu/gpu_types.hpp"
#include "gpu/kernel.hpp"

namespace thermomap::gpu {

class Stream;

struct ImageStats {
  std::uint64_t count = 0;  // valid pixels; with none, every other field is 0
  double sum = 0, sumSquares = 0;
  double mean = 0, stddev = 0;  // population standard deviation, as cv::meanStdDev
  float min = 0, max = 0;
};

class ImageStatsReducer {
 public:
  enum class Path { Auto, Subgroup, SharedMemory };

  ImageStatsReducer(Context& context, Path path = Path::Auto);
  Path path() const { return path_; }

  // Records the reduction of a width x height image with rows rowStride floats apart.
  void record(Stream& stream, const Buffer<float>& image, std::uint32_t width, std::uint32_t height,
              std::uint32_t rowStride);
  // For a kernel that reduces the image it writes (shaders/moments_group.glsl), dispatched with
  // at most kMaxPartials groups: the shader variant to use (subgroup shuffles or a shared-memory
  // tree), the buffer its groups write their partials to, and the merge of the first `groups`.
  static constexpr std::uint32_t kMaxPartials = 1024;
  bool subgroups() const { return path_ == Path::Subgroup; }
  const Buffer<GpuMoments>& partials() const { return partials_; }
  void recordMerge(Stream& stream, std::uint32_t groups);
  // The result of the last completed submission; stays on the GPU for later kernels too.
  ImageStats result() const;
  const Buffer<GpuMoments>& resultGpu() const { return result_; }

 private:
  Path path_;
  Kernel partial_;
  Kernel merge_;
  Buffer<GpuMoments> partials_;
  Buffer<GpuMoments> result_;
};

}  // namespace thermomap::gpu
