#pragma once
// A compute pipeline built from an embedded shader (shaders/<name>.comp, or one of a library
// added with addShaderLibrary). Binding i is buffer i of set 0; the work-group size is
// specialization constant 0 (layout(local_size_x_id = 0)). Pipelines are cached in the Context:
// constructing the same kernel twice is cheap.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace thermomap::shaders {
struct Library;
}

namespace thermomap::gpu {

class Context;

// How a kernel uses each binding; the Stream places barriers from this. ReadTexels binds the
// buffer as a uniform texel buffer of 32-bit words (GLSL `uniform usamplerBuffer`, texelFetch):
// for scattered reads, which CPU drivers turn into vector gathers, where a storage-buffer read
// at a per-lane address is a loop over the lanes.
// ReadTexels4 binds it as texels of four 32-bit words (`uniform usamplerBuffer` over RGBA32UI):
// one fetch reads a 16-byte record, which CPU drivers load per lane and transpose instead of
// gathering each word.
// ReadTexelsRgb8 binds it as texels of three bytes (R8G8B8_UINT): an rgb8 or bgr8 frame read
// where it is sampled, with no pass that unpacks it first (DeviceFeatures::rgb8TexelBuffers).
enum class Access { Read, Write, ReadWrite, ReadTexels, ReadTexels4, ReadTexelsRgb8 };
inline bool isTexels(Access a) {
  return a == Access::ReadTexels || a == Access::ReadTexels4 || a == Access::ReadTexelsRgb8;
}

struct KernelDesc {
  std::string shader;
  std::vector<Access> bindings;
  std::uint32_t pushConstantBytes = 0;
  std::uint32_t localSize = 256;
  std::vector<std::uint32_t> specialization;  // constant_id 1, 2, ...
};

class Kernel {
 public:
  // Throws GpuError when the shader is unknown, the push constants exceed the device's
  // maxPushConstantsSize, the work-group size exceeds the device limits, or the desc disagrees
  // with the shader's interface as reflected from its SPIR-V at build time:
  // - bindings: the desc's 0..n-1 are exactly the shader's, Read/Write/ReadWrite on storage
  //   buffers and the ReadTexels kinds on uniform texel buffers; a Read binding the shader
  //   declares writeonly, or a Write binding it declares readonly, is wrong too (the Stream's
  //   barriers follow the desc); a number the shader skips below its last binding is a Read
  //   (the desc cannot skip one);
  // - push constants: at least the bytes the shader's block reads, at most its size padded to the
  //   block's std430 alignment (a host mirror's size; more means the two structs differ), and 0
  //   when the shader declares none;
  // - a work-group size the shader fixes (local_size_x = N) is the desc's localSize.
  // The specialization constants are not checked: a desc shared by variants may set one that
  // only some of them declare, and Vulkan ignores the others.
  Kernel(Context& context, KernelDesc desc);

  const KernelDesc& desc() const { return desc_; }
  // Work groups for `items` threads, clamped to the device limit (shaders loop over their items
  // with common.glsl: itemRange); on a CPU device at most 128, each for at least 2048 items.
  std::uint32_t groupsFor(std::uint64_t items) const;
  // groupsFor(n) = min(ceil(n / itemsPerGroup()), maxGroups()): the rule, for group counts that
  // the GPU computes (gpu::IndirectCount).
  std::uint64_t itemsPerGroup() const;
  std::uint32_t maxGroups() const { return maxGroups_; }

  struct Pipeline;
  const Pipeline& pipeline() const { return *pipeline_; }

 private:
  KernelDesc desc_;
  std::uint32_t maxGroups_ = 0;
  std::uint64_t minItemsPerGroup_ = 1;
  std::shared_ptr<const Pipeline> pipeline_;
};

// Makes the shaders of another library (thermomap_add_shader_library, e.g. a test's) known to
// the kernels of `context`, beside the product's own, which always are. Registering a library
// twice changes nothing; a shader name that is already known throws GpuError.
void addShaderLibrary(Context& context, const shaders::Library& library);

}  // namespace thermomap::gpu
