#pragma once
// RawBuffer internals shared by the gpu/ sources.
#include <vulkan/vulkan.h>

#include <memory>
#include <string>

#include "context_impl.hpp"
#include "gpu/buffer.hpp"
#include "gpu/kernel.hpp"

namespace thermomap::gpu {

struct RawBuffer::Impl {
  Context::Impl* context = nullptr;
  std::string label;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  // Over the whole buffer, made on first use: R32_UINT, and RGBA32_UINT (whole 16-byte texels).
  mutable VkBufferView view = VK_NULL_HANDLE, view4 = VK_NULL_HANDLE, viewRgb8 = VK_NULL_HANDLE;

  ~Impl() {
    if (!context) return;
    if (view) vkDestroyBufferView(context->device, view, nullptr);
    if (view4) vkDestroyBufferView(context->device, view4, nullptr);
    if (viewRgb8) vkDestroyBufferView(context->device, viewRgb8, nullptr);
    if (buffer) vkDestroyBuffer(context->device, buffer, nullptr);
    if (memory) vkFreeMemory(context->device, memory, nullptr);
  }

  // A temporary host-visible buffer for staging copies.
  static std::unique_ptr<Impl> staging(Context::Impl& ctx, std::size_t bytes, const std::string& label);
  void allocate(Context::Impl& ctx, std::size_t bytes, VkBufferUsageFlags usage, bool preferMapped);
  // The view a texel access binds (Access::ReadTexels, ReadTexels4, ReadTexelsRgb8). Throws
  // GpuError beyond maxTexelBufferElements texels, or for 3-byte texels the device lacks.
  VkBufferView texelView(std::size_t bytes, Access access) const;
};

}  // namespace thermomap::gpu
