#pragma once
// Context internals shared by the gpu/ sources (never included by users).
#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gpu/context.hpp"
#include "gpu/kernel.hpp"

namespace thermomap::gpu {

struct Kernel::Pipeline {
  VkDevice device = VK_NULL_HANDLE;
  VkShaderModule module = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  std::uint32_t pushConstantBytes = 0;
  ~Pipeline();
};

struct Context::Impl {
  ContextOptions options;
  DeviceInfo info;
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t queueFamily = 0;
  std::uint32_t timestampValidBits = 0;
  VkCommandPool transferPool = VK_NULL_HANDLE;  // one-off staging copies
  VkPhysicalDeviceMemoryProperties memory{};
  PFN_vkSetDebugUtilsObjectNameEXT setObjectName = nullptr;

  mutable std::mutex messagesMutex;
  std::vector<std::string> messages;

  std::mutex queueMutex;  // vkQueueSubmit needs external synchronisation
  std::atomic<std::uint64_t> submissions{0}, hostWaits{0};  // Context::queueCounters

  std::mutex pipelinesMutex;
  std::map<std::string, std::shared_ptr<const Kernel::Pipeline>> pipelines;

  // Shader libraries registered beside the product's (addShaderLibrary): kernel.cpp searches
  // the product's first, then these.
  std::mutex shaderLibrariesMutex;
  std::vector<const shaders::Library*> shaderLibraries;

  ~Impl();

  // Index of a memory type with all `required` flags among `typeBits`, or -1.
  int findMemoryType(std::uint32_t typeBits, VkMemoryPropertyFlags required) const;
  // Records with `record` into a one-off command buffer, submits it and waits.
  void submitNow(const std::function<void(VkCommandBuffer)>& record);
  void submit(const VkSubmitInfo& info, VkFence fence);
  void name(VkObjectType type, std::uint64_t handle, const std::string& label) const;
};

}  // namespace thermomap::gpu
