#include "gpu/kernel.hpp"

#include <sstream>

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

std::shared_ptr<const Kernel::Pipeline> build(Context::Impl& ctx, const KernelDesc& d) {
  const auto words = shaders::find(d.shader);
  if (!words) throw GpuError("kernel: no embedded shader named '" + d.shader + "'");
  auto p = std::make_shared<Kernel::Pipeline>();
  p->device = ctx.device;
  p->pushConstantBytes = d.pushConstantBytes;
  const std::string what = "kernel '" + d.shader + "'";

  VkShaderModuleCreateInfo moduleInfo{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  moduleInfo.codeSize = words->size_bytes();
  moduleInfo.pCode = words->data();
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

  const std::string key = cacheKey(desc_);
  std::lock_guard lock(ctx.pipelinesMutex);
  auto& slot = ctx.pipelines[key];
  if (!slot) slot = build(ctx, desc_);
  pipeline_ = slot;
}

std::uint32_t Kernel::groupsFor(std::uint64_t items) const {
  const std::uint64_t perGroup = std::max<std::uint64_t>(desc_.localSize, minItemsPerGroup_);
  const std::uint64_t groups = (items + perGroup - 1) / perGroup;
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(groups, maxGroups_));
}

}  // namespace thermomap::gpu
