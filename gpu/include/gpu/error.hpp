#pragma once
// Failures of the GPU runtime. VulkanError names the Vulkan call and its result
// ("vkAllocateMemory failed: VK_ERROR_OUT_OF_DEVICE_MEMORY (buffer 'points', 64.0 MiB)").
#include <cstdint>
#include <stdexcept>
#include <string>

namespace thermomap::gpu {

class GpuError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class VulkanError : public GpuError {
 public:
  VulkanError(std::string call, std::int32_t result, const std::string& detail = {});
  const std::string& call() const { return call_; }
  std::int32_t result() const { return result_; }

 private:
  std::string call_;
  std::int32_t result_;
};

// "VK_ERROR_DEVICE_LOST" for VK_ERROR_DEVICE_LOST, "VkResult(-1234)" for unknown codes.
std::string resultName(std::int32_t result);

}  // namespace thermomap::gpu
