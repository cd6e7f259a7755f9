#pragma once
// Every VkResult goes through check(): anything but VK_SUCCESS raises a VulkanError naming the
// call and the result.
#include <vulkan/vulkan.h>

#include <string>

#include "gpu/error.hpp"

namespace thermomap::gpu {

inline void check(VkResult result, const char* call, const std::string& detail = {}) {
  if (result != VK_SUCCESS) throw VulkanError(call, result, detail);
}

}  // namespace thermomap::gpu

#define TM_VK(call) ::thermomap::gpu::check((call), #call)
