#include "gpu/error.hpp"

#include <vulkan/vulkan.h>

namespace thermomap::gpu {

std::string resultName(std::int32_t result) {
  switch (static_cast<VkResult>(result)) {
#define TM_CASE(r) \
  case r:          \
    return #r;
    TM_CASE(VK_SUCCESS)
    TM_CASE(VK_NOT_READY)
    TM_CASE(VK_TIMEOUT)
    TM_CASE(VK_EVENT_SET)
    TM_CASE(VK_EVENT_RESET)
    TM_CASE(VK_INCOMPLETE)
    TM_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    TM_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    TM_CASE(VK_ERROR_INITIALIZATION_FAILED)
    TM_CASE(VK_ERROR_DEVICE_LOST)
    TM_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    TM_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    TM_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    TM_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    TM_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    TM_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    TM_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    TM_CASE(VK_ERROR_FRAGMENTED_POOL)
    TM_CASE(VK_ERROR_UNKNOWN)
    TM_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    TM_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    TM_CASE(VK_ERROR_FRAGMENTATION)
    TM_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    TM_CASE(VK_PIPELINE_COMPILE_REQUIRED)
    TM_CASE(VK_ERROR_VALIDATION_FAILED_EXT)
    TM_CASE(VK_ERROR_INVALID_SHADER_NV)
    TM_CASE(VK_ERROR_NOT_PERMITTED_KHR)
#undef TM_CASE
    default:
      return "VkResult(" + std::to_string(result) + ")";
  }
}

VulkanError::VulkanError(std::string call, std::int32_t result, const std::string& detail)
    : GpuError(call + " failed: " + resultName(result) + (detail.empty() ? "" : " (" + detail + ")")),
      call_(std::move(call)),
      result_(result) {}

}  // namespace thermomap::gpu
