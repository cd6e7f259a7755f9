#include "gpu/buffer.hpp"

#include <cstring>
#include <sstream>

#include "buffer_impl.hpp"
#include "context_impl.hpp"
#include "vk_check.hpp"

namespace thermomap::gpu {

namespace {

std::string mib(std::uint64_t bytes) {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << static_cast<double>(bytes) / (1024.0 * 1024.0) << " MiB";
  return out.str();
}

}  // namespace

void RawBuffer::Impl::allocate(Context::Impl& ctx, std::size_t bytes, VkBufferUsageFlags usage, bool preferMapped) {
  context = &ctx;
  VkBufferCreateInfo create{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  create.size = std::max<std::size_t>(bytes, 16);  // Vulkan forbids empty buffers
  create.usage = usage;
  create.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vkCreateBuffer(ctx.device, &create, nullptr, &buffer), "vkCreateBuffer", "buffer '" + label + "'");
  ctx.name(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<std::uint64_t>(buffer), label);
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(ctx.device, buffer, &req);

  const VkMemoryPropertyFlags mappedFlags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  std::vector<std::pair<VkMemoryPropertyFlags, bool>> choices;  // (flags, mapped) in order of preference
  if (preferMapped) choices.push_back({mappedFlags | VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, true});
  if (usage == (VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT))
    choices.push_back({mappedFlags, true});  // staging: any host-visible memory
  else
    choices.push_back({VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, false});

  VkResult last = VK_ERROR_OUT_OF_DEVICE_MEMORY;
  for (const auto& [flags, map] : choices) {
    const int type = ctx.findMemoryType(req.memoryTypeBits, flags);
    if (type < 0) continue;
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = static_cast<std::uint32_t>(type);
    last = vkAllocateMemory(ctx.device, &alloc, nullptr, &memory);
    if (last != VK_SUCCESS) continue;  // e.g. a small host-visible heap is full: try the next kind
    check(vkBindBufferMemory(ctx.device, buffer, memory, 0), "vkBindBufferMemory", "buffer '" + label + "'");
    if (map) check(vkMapMemory(ctx.device, memory, 0, VK_WHOLE_SIZE, 0, &mapped), "vkMapMemory", "buffer '" + label + "'");
    return;
  }
  throw VulkanError("vkAllocateMemory", last, "buffer '" + label + "', " + mib(bytes));
}

VkBufferView RawBuffer::Impl::texelView(std::size_t bytes, Access access) const {
  const bool fourWords = access == Access::ReadTexels4, rgb8 = access == Access::ReadTexelsRgb8;
  VkBufferView& v = fourWords ? view4 : rgb8 ? viewRgb8 : view;
  if (v) return v;
  if (rgb8 && !context->info.features.rgb8TexelBuffers)
    throw GpuError("buffer '" + label + "': this device (or context) has no R8G8B8_UINT texel buffers");
  const std::uint64_t texelBytes = fourWords ? 16 : rgb8 ? 3 : 4;
  const std::uint64_t texels = std::max<std::size_t>(bytes, 16) / texelBytes;
  const std::uint64_t limit = context->info.limits.maxTexelBufferElements;
  if (texels > limit)
    throw GpuError("buffer '" + label + "': " + std::to_string(texels) + (fourWords ? " 16-byte" : rgb8 ? " 3-byte" : "") +
                   " texels, above this device's maxTexelBufferElements of " + std::to_string(limit) +
                   " for a texel-buffer binding");
  VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  info.buffer = buffer;
  info.format = fourWords ? VK_FORMAT_R32G32B32A32_UINT : rgb8 ? VK_FORMAT_R8G8B8_UINT : VK_FORMAT_R32_UINT;
  info.offset = 0;
  info.range = texels * texelBytes;
  check(vkCreateBufferView(context->device, &info, nullptr, &v), "vkCreateBufferView", "buffer '" + label + "'");
  return v;
}

std::unique_ptr<RawBuffer::Impl> RawBuffer::Impl::staging(Context::Impl& ctx, std::size_t bytes, const std::string& label) {
  auto impl = std::make_unique<Impl>();
  impl->label = label + " (staging)";
  impl->allocate(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  return impl;
}

RawBuffer::RawBuffer(Context& context, std::size_t bytes, std::string label)
    : impl_(std::make_unique<Impl>()), bytes_(bytes) {
  Context::Impl& ctx = context.impl();
  impl_->label = std::move(label);
  const std::uint64_t limit = ctx.info.limits.maxStorageBufferRange;
  if (bytes > limit)
    throw GpuError("buffer '" + impl_->label + "': " + mib(bytes) + " requested, above this device's maxStorageBufferRange of " +
                   mib(limit) + "; use a ChunkedBuffer or smaller batches");
  // Indirect usage on every buffer: any of them may hold the group counts a kernel wrote for a
  // later Stream::dispatchIndirect.
  impl_->allocate(ctx, bytes,
                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                      VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                      VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT,
                  !ctx.options.forceStaging);
}

RawBuffer::~RawBuffer() = default;
RawBuffer::RawBuffer(RawBuffer&&) noexcept = default;
RawBuffer& RawBuffer::operator=(RawBuffer&&) noexcept = default;

const std::string& RawBuffer::label() const { return impl_->label; }
bool RawBuffer::mapped() const { return impl_->mapped != nullptr; }
void* RawBuffer::mappedData() const { return impl_->mapped; }

static void checkRange(const RawBuffer& b, std::size_t bytes, std::size_t offset, const char* what) {
  if (offset > b.bytes() || bytes > b.bytes() - offset)
    throw GpuError(std::string(what) + " of buffer '" + b.label() + "': " + std::to_string(bytes) + " bytes at offset " +
                   std::to_string(offset) + " exceed its " + std::to_string(b.bytes()) + " bytes");
}

void RawBuffer::upload(const void* data, std::size_t bytes, std::size_t offset) {
  checkRange(*this, bytes, offset, "upload");
  if (bytes == 0) return;
  if (impl_->mapped) {
    std::memcpy(static_cast<char*>(impl_->mapped) + offset, data, bytes);
    return;
  }
  Context::Impl& ctx = *impl_->context;
  auto staging = Impl::staging(ctx, bytes, impl_->label);
  std::memcpy(staging->mapped, data, bytes);
  ctx.submitNow([&](VkCommandBuffer cb) {
    VkBufferCopy region{0, offset, bytes};
    vkCmdCopyBuffer(cb, staging->buffer, impl_->buffer, 1, &region);
  });
}

void RawBuffer::download(void* data, std::size_t bytes, std::size_t offset) const {
  checkRange(*this, bytes, offset, "download");
  if (bytes == 0) return;
  if (impl_->mapped) {
    std::memcpy(data, static_cast<const char*>(impl_->mapped) + offset, bytes);
    return;
  }
  Context::Impl& ctx = *impl_->context;
  auto staging = Impl::staging(ctx, bytes, impl_->label);
  ctx.submitNow([&](VkCommandBuffer cb) {
    VkBufferCopy region{offset, 0, bytes};
    vkCmdCopyBuffer(cb, impl_->buffer, staging->buffer, 1, &region);
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    toHost.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0,
                         nullptr);
  });
  std::memcpy(data, staging->mapped, bytes);
}

std::size_t maxBindableElements(const Context& context, std::size_t elementBytes) {
  return static_cast<std::size_t>(context.device().limits.maxStorageBufferRange / elementBytes);
}

}  // namespace thermomap::gpu
