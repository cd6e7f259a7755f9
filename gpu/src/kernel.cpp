#include "gpu/kernel.hpp"

#include <algorithm>
#include <span>
#include <sstream>
#include <string_view>

#include "context_impl.hpp"
#include "shaders/embedded.hpp"
#include "vk_check.hpp"

namespace thermomap::gpu {

Kernel::Pipeline::~Pipeline() {
  if (pipeline) vkDestroyPipeline(device, pipeline, nullptr);
  if (layout) vkDestroyPipelineLayout(device, layout, nullptr);
  if (setLayout) vkDestroyDescriptorSetLayout(device, setLayout, nullptr);
  if (module) vkDestroyShaderModule(device, module, nullptr);
}

namespace {

constexpr std::uint32_t kCpuMaxGroups = 128;
constexpr std::uint64_t kCpuMinItemsPerGroup = 2048;

std::string cacheKey(const KernelDesc& d) {
  std::ostringstream key;
  key << d.shader << '|' << d.bindings.size() << '|' << d.pushConstantBytes << '|' << d.localSize << '|';
  for (Access a : d.bindings)
    key << (a == Access::ReadTexels ? 't' : a == Access::ReadTexels4 ? 'T' : a == Access::ReadTexelsRgb8 ? 'r' : 's');
  for (std::uint32_t s : d.specialization) key << '|' << s;
  return key.str();
}

const char* accessName(Access a) {
  switch (a) {
    case Access::Read: return "Read";
    case Access::Write: return "Write";
    case Access::ReadWrite: return "ReadWrite";
    case Access::ReadTexels: return "ReadTexels";
    case Access::ReadTexels4: return "ReadTexels4";
    case Access::ReadTexelsRgb8: return "ReadTexelsRgb8";
  }
  return "?";
}

shaders::Descriptor descriptorOf(Access a) {
  return isTexels(a) ? shaders::Descriptor::UniformTexelBuffer : shaders::Descriptor::StorageBuffer;
}

const char* descriptorName(shaders::Descriptor d) {
  return d == shaders::Descriptor::UniformTexelBuffer ? "a uniform texel buffer" : "a storage buffer";
}

const shaders::Binding* findBinding(const shaders::Shader& shader, std::uint32_t binding) {
  for (const shaders::Binding& b : shader.bindings)
    if (b.binding == binding) return &b;
  return nullptr;
}

// Binding i of the desc against binding i of the shader: present, of the descriptor type the
// access binds, and not declared against the access (the Stream orders dispatches by it).
void checkBinding(const KernelDesc& d, const shaders::Shader& shader, std::uint32_t i, const std::string& what) {
  const Access a = d.bindings[i];
  const std::string says = std::string(", the KernelDesc says ") + accessName(a);
  const std::string binding = what + ": binding " + std::to_string(i);
  const shaders::Binding* b = findBinding(shader, i);
  if (!b) {
    // The desc numbers its bindings 0..n-1, so it fills a number the shader skips below its last
    // binding (voxel_centres: 3..5, under voxel_table.glsl's 6..12); as a Read, the buffer there
    // only orders reads.
    if (a == Access::Read && i < shader.bindings.back().binding) return;
    throw GpuError(binding + " is not in the shader" + says);
  }
  if (b->descriptor != descriptorOf(a))
    throw GpuError(binding + " is " + descriptorName(b->descriptor) + " in the shader" + says);
  if (a == Access::Read && b->writeOnly) throw GpuError(binding + " is writeonly in the shader" + says);
  if (a == Access::Write && b->readOnly) throw GpuError(binding + " is readonly in the shader" + says);
}

void checkBindings(const KernelDesc& d, const shaders::Shader& shader, const std::string& what) {
  const auto n = static_cast<std::uint32_t>(d.bindings.size());
  if (shader.bindings.empty() && n > 0) throw GpuError(what + ": binding 0 is not in the shader, which has none");
  for (std::uint32_t i = 0; i < n; ++i) checkBinding(d, shader, i, what);
  for (const shaders::Binding& b : shader.bindings)
    if (b.binding >= n)
      throw GpuError(what + ": binding " + std::to_string(b.binding) + " is " + descriptorName(b.descriptor) +
                     " in the shader, the KernelDesc has " + std::to_string(n) + " bindings");
}

// The shader reads pushConstantBytes; a host mirror of its block is that size padded to the
// block's alignment at most. A larger desc means a host struct with fields the shader lacks.
void checkPushConstants(const KernelDesc& d, const shaders::Shader& shader, const std::string& what) {
  const std::uint32_t reads = shader.pushConstantBytes, align = shader.pushConstantAlignment;
  const std::uint32_t padded = (reads + align - 1) / align * align;
  const std::string says = ", the KernelDesc says " + std::to_string(d.pushConstantBytes);
  if (reads == 0 && d.pushConstantBytes != 0) throw GpuError(what + ": the shader has no push constants" + says);
  if (d.pushConstantBytes < reads || d.pushConstantBytes > padded)
    throw GpuError(what + ": the shader's push constants are " + std::to_string(reads) + " bytes" +
                   (padded != reads ? " (" + std::to_string(padded) + " padded)" : std::string()) + says);
}

void checkLocalSize(const KernelDesc& d, const shaders::Shader& shader, const std::string& what) {
  if (shader.localSize != 0 && shader.localSize != d.localSize)
    throw GpuError(what + ": the shader fixes its work-group size at " + std::to_string(shader.localSize) +
                   ", the KernelDesc says " + std::to_string(d.localSize));
}

const shaders::Shader* findRegistered(const Context::Impl& ctx, std::string_view name) {
  if (const shaders::Shader* s = shaders::find(shaders::embedded(), name)) return s;
  for (const shaders::Library* library : ctx.shaderLibraries)
    if (const shaders::Shader* s = shaders::find(*library, name)) return s;
  return nullptr;
}

const shaders::Shader& findShader(Context::Impl& ctx, const std::string& name) {
  std::lock_guard lock(ctx.shaderLibrariesMutex);
  const shaders::Shader* s = findRegistered(ctx, name);
  if (!s) throw GpuError("kernel: no shader named '" + name + "' among the product's and those of addShaderLibrary");
  return *s;
}

std::shared_ptr<const Kernel::Pipeline> build(Context::Impl& ctx, const KernelDesc& d,
                                               const shaders::Shader& shader) {
  const std::span<const std::uint32_t> words = shader.words;
  auto p = std::make_shared<Kernel::Pipeline>();
  p->device = ctx.device;
  p->pushConstantBytes = d.pushConstantBytes;
  const std::string what = "kernel '" + d.shader + "'";

  VkShaderModuleCreateInfo moduleInfo{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  moduleInfo.codeSize = words.size_bytes();
  moduleInfo.pCode = words.data();
  check(vkCreateShaderModule(ctx.device, &moduleInfo, nullptr, &p->module), "vkCreateShaderModule", what);

  std::vector<VkDescriptorSetLayoutBinding> bindings(d.bindings.size());
  for (std::uint32_t i = 0; i < bindings.size(); ++i)
    bindings[i] = {i, isTexels(d.bindings[i]) ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                   1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  setInfo.bindingCount = static_cast<std::uint32_t>(bindings.size());
  setInfo.pBindings = bindings.data();
  check(vkCreateDescriptorSetLayout(ctx.device, &setInfo, nullptr, &p->setLayout), "vkCreateDescriptorSetLayout", what);

  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, d.pushConstantBytes};
  VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layoutInfo.setLayoutCount = 1;
  layoutInfo.pSetLayouts = &p->setLayout;
  layoutInfo.pushConstantRangeCount = d.pushConstantBytes ? 1 : 0;
  layoutInfo.pPushConstantRanges = &range;
  check(vkCreatePipelineLayout(ctx.device, &layoutInfo, nullptr, &p->layout), "vkCreatePipelineLayout", what);

  std::vector<std::uint32_t> values{d.localSize};
  values.insert(values.end(), d.specialization.begin(), d.specialization.end());
  std::vector<VkSpecializationMapEntry> entries(values.size());
  for (std::uint32_t i = 0; i < entries.size(); ++i) entries[i] = {i, i * 4u, 4u};
  VkSpecializationInfo spec{static_cast<std::uint32_t>(entries.size()), entries.data(), values.size() * 4u,
                            values.data()};

  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = p->module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = &spec;
  info.layout = p->layout;
  check(vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &info, nullptr, &p->pipeline),
        "vkCreateComputePipelines", what);
  ctx.name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<std::uint64_t>(p->pipeline), d.shader);
  return p;
}

}  // namespace

Kernel::Kernel(Context& context, KernelDesc desc) : desc_(std::move(desc)) {
  Context::Impl& ctx = context.impl();
  const DeviceLimits& limits = ctx.info.limits;
  const std::string what = "kernel '" + desc_.shader + "'";
  if (desc_.pushConstantBytes > limits.maxPushConstantsSize)
    throw GpuError(what + ": " + std::to_string(desc_.pushConstantBytes) +
                   " bytes of push constants exceed this device's maxPushConstantsSize of " +
                   std::to_string(limits.maxPushConstantsSize));
  if (desc_.pushConstantBytes % 4 != 0)
    throw GpuError(what + ": push constant size must be a multiple of 4 bytes");
  if (desc_.localSize == 0 || desc_.localSize > limits.maxComputeWorkGroupSize[0] ||
      desc_.localSize > limits.maxComputeWorkGroupInvocations)
    throw GpuError(what + ": work-group size " + std::to_string(desc_.localSize) + " outside this device's limits (" +
                   std::to_string(std::min(limits.maxComputeWorkGroupSize[0], limits.maxComputeWorkGroupInvocations)) + ")");
  maxGroups_ = limits.maxComputeWorkGroupCount[0];
  // A CPU driver (lavapipe) pays per work group, and a few hundred groups keep its threads busy;
  // shaders (common.glsl: itemRange) then loop over more items per invocation (measured: fusion
  // chain 245 -> 150 ms of CPU per frame pair on 2 cores).
  // Small dispatches pay per group too (a group's shared-memory set-up, barriers and epilogue):
  // at least 2048 items a group took a scan's colouriser call (24k points) from 9.6 to 8.0 ms and
  // the bench from 30.4 to 33.6 frames/s (measured A/B); large dispatches keep their 128 groups.
  if (ctx.info.type == DeviceType::Cpu) {
    maxGroups_ = std::min<std::uint32_t>(maxGroups_, kCpuMaxGroups);
    minItemsPerGroup_ = kCpuMinItemsPerGroup;
  }

  const shaders::Shader& shader = findShader(ctx, desc_.shader);
  checkBindings(desc_, shader, what);
  checkPushConstants(desc_, shader, what);
  checkLocalSize(desc_, shader, what);

  const std::string key = cacheKey(desc_);
  std::lock_guard lock(ctx.pipelinesMutex);
  auto& slot = ctx.pipelines[key];
  if (!slot) slot = build(ctx, desc_, shader);
  pipeline_ = slot;
}

std::uint64_t Kernel::itemsPerGroup() const { return std::max<std::uint64_t>(desc_.localSize, minItemsPerGroup_); }

std::uint32_t Kernel::groupsFor(std::uint64_t items) const {
  const std::uint64_t perGroup = itemsPerGroup();
  const std::uint64_t groups = (items + perGroup - 1) / perGroup;
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(groups, maxGroups_));
}

void addShaderLibrary(Context& context, const shaders::Library& library) {
  Context::Impl& ctx = context.impl();
  std::lock_guard lock(ctx.shaderLibrariesMutex);
  if (&library == &shaders::embedded() || std::ranges::find(ctx.shaderLibraries, &library) != ctx.shaderLibraries.end())
    return;
  // Pipelines are cached by shader name: one name, one shader.
  for (const shaders::Shader* s : library.shaders)
    if (findRegistered(ctx, s->name))
      throw GpuError("shader library: a shader named '" + std::string(s->name) + "' is already known");
  ctx.shaderLibraries.push_back(&library);
}

}  // namespace thermomap::gpu
