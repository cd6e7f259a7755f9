#include "gpu/stream.hpp"

#include <algorithm>
#include <array>
#include <span>
#include <cmath>
#include <limits>

#include "buffer_impl.hpp"
#include "context_impl.hpp"
#include "gpu/buffer.hpp"
#include "gpu/kernel.hpp"
#include "vk_check.hpp"

namespace thermomap::gpu {

namespace {

constexpr std::uint32_t kSetsPerPool = 64;
constexpr std::uint32_t kDescriptorsPerPool = 64 * 8;
constexpr std::size_t kMaxBindings = 16;

constexpr VkPipelineStageFlags kWorkStages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kWrites = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkAccessFlags kAll = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                               VK_ACCESS_TRANSFER_WRITE_BIT;
// An indirect dispatch reads its group counts before its shaders run, in a stage of its own.
constexpr VkPipelineStageFlags kIndirectStage = VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT;
constexpr VkAccessFlags kIndirectRead = VK_ACCESS_INDIRECT_COMMAND_READ_BIT;

bool contains(const std::vector<VkBuffer>& set, VkBuffer b) { return std::find(set.begin(), set.end(), b) != set.end(); }

void addUnique(std::vector<VkBuffer>& set, std::span<const VkBuffer> add) {
  for (VkBuffer b : add)
    if (!contains(set, b)) set.push_back(b);
}

}  // namespace

struct Stream::Impl {
  Context::Impl* ctx = nullptr;
  std::uint32_t maxStages = 0;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cb = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkQueryPool queries = VK_NULL_HANDLE;
  std::vector<VkDescriptorPool> descriptorPools;
  std::size_t currentPool = 0;

  bool recording = false;
  bool inFlight = false;
  // Names and times are assigned into kept strings, so a warm stream allocates nothing per frame.
  std::vector<std::string> stageNames;  // of the recording: the first stageCount
  std::size_t stageCount = 0;
  std::vector<std::string> submittedStages;  // of the submission in flight: the first submittedCount
  std::size_t submittedCount = 0;
  std::vector<StageTime> times;
  std::vector<std::uint64_t> ticks;  // timestamp query results
  bool stageOpen = false;
  std::size_t barriers = 0;

  // Buffers read and written since the last barrier.
  std::vector<VkBuffer> reads, writes;
  // Buffers written before a barrier that made them visible to shaders and transfers but not to
  // indirect reads: most barriers leave the indirect stage out, so that direct dispatches never
  // wait on it, and an indirect read of one of these still needs a barrier of its own.
  std::vector<VkBuffer> hiddenFromIndirect;

  ~Impl() {
    if (!ctx) return;
    VkDevice d = ctx->device;
    if (inFlight) vkWaitForFences(d, 1, &fence, VK_TRUE, UINT64_MAX);
    for (VkDescriptorPool p : descriptorPools) vkDestroyDescriptorPool(d, p, nullptr);
    if (queries) vkDestroyQueryPool(d, queries, nullptr);
    if (fence) vkDestroyFence(d, fence, nullptr);
    if (pool) vkDestroyCommandPool(d, pool, nullptr);
  }

  void requireRecording(const char* what) const {
    if (!recording) throw GpuError(std::string("Stream::") + what + " outside begin()/submit()");
  }

  // The source stages need not name the indirect stage: it is logically earlier than the compute
  // stage, so a first scope of compute work includes it (a write after an indirect read waits).
  void barrier(bool indirect) {
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = kWrites;
    b.dstAccessMask = kAll | (indirect ? kIndirectRead : 0);
    vkCmdPipelineBarrier(cb, kWorkStages, kWorkStages | (indirect ? kIndirectStage : 0), 0, 1, &b, 0, nullptr, 0,
                         nullptr);
    if (indirect) hiddenFromIndirect.clear();
    else addUnique(hiddenFromIndirect, writes);
    reads.clear();
    writes.clear();
    ++barriers;
  }

  // Places a barrier if this command's accesses conflict with those since the last barrier
  // (read after write, write after write, write after read), or if it reads indirect arguments
  // (`args`, VK_NULL_HANDLE for none) that no barrier has yet made visible to indirect reads.
  void access(std::span<const VkBuffer> readSet, std::span<const VkBuffer> writeSet, VkBuffer args = VK_NULL_HANDLE) {
    bool hazard = false;
    for (VkBuffer r : readSet) hazard = hazard || contains(writes, r);
    for (VkBuffer w : writeSet) hazard = hazard || contains(writes, w) || contains(reads, w);
    const bool indirect = args && (contains(writes, args) || contains(hiddenFromIndirect, args));
    if (hazard || indirect) barrier(indirect);
    reads.insert(reads.end(), readSet.begin(), readSet.end());
    if (args) reads.push_back(args);
    writes.insert(writes.end(), writeSet.begin(), writeSet.end());
  }

  VkDescriptorSet allocateSet(VkDescriptorSetLayout layout) {
    while (true) {
      if (currentPool == descriptorPools.size()) {
        const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kDescriptorsPerPool},
                                              {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kDescriptorsPerPool / 2}};
        VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        info.maxSets = kSetsPerPool;
        info.poolSizeCount = 2;
        info.pPoolSizes = sizes;
        VkDescriptorPool p = VK_NULL_HANDLE;
        TM_VK(vkCreateDescriptorPool(ctx->device, &info, nullptr, &p));
        descriptorPools.push_back(p);
      }
      VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
      alloc.descriptorPool = descriptorPools[currentPool];
      alloc.descriptorSetCount = 1;
      alloc.pSetLayouts = &layout;
      VkDescriptorSet set = VK_NULL_HANDLE;
      const VkResult r = vkAllocateDescriptorSets(ctx->device, &alloc, &set);
      if (r == VK_SUCCESS) return set;
      if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL) check(r, "vkAllocateDescriptorSets");
      ++currentPool;  // this pool is full: the next one (created on first use, reused afterwards)
    }
  }

  void checkDispatch(const Kernel& kernel, std::initializer_list<const RawBuffer*> buffers, std::size_t pushBytes,
                     const std::string& what) const {
    const KernelDesc& d = kernel.desc();
    if (buffers.size() != d.bindings.size())
      throw GpuError(what + ": " + std::to_string(buffers.size()) + " buffers for " + std::to_string(d.bindings.size()) +
                     " bindings");
    if (pushBytes != d.pushConstantBytes)
      throw GpuError(what + ": " + std::to_string(pushBytes) + " bytes of push constants, kernel declares " +
                     std::to_string(d.pushConstantBytes));
    if (buffers.size() > kMaxBindings)
      throw GpuError(what + ": more than " + std::to_string(kMaxBindings) + " bindings");
    for (std::size_t i = 0; i < buffers.size(); ++i)
      if (!buffers.begin()[i]) throw GpuError(what + ": binding " + std::to_string(i) + " is null");
  }

  // Binds the kernel, its buffers and push constants for the dispatch that follows, after the
  // barrier its accesses need (args: the buffer of its group counts, VK_NULL_HANDLE for none).
  void bind(const Kernel& kernel, std::initializer_list<const RawBuffer*> buffers, const void* push,
            std::size_t pushBytes, VkBuffer args) {
    const KernelDesc& d = kernel.desc();
    const Kernel::Pipeline& p = kernel.pipeline();
    VkDescriptorSet set = allocateSet(p.setLayout);
    // Fixed-size arrays: recording a dispatch allocates nothing once the stream is warm.
    std::array<VkDescriptorBufferInfo, kMaxBindings> infos{};
    std::array<VkBufferView, kMaxBindings> views{};
    std::array<VkWriteDescriptorSet, kMaxBindings> descriptorWrites{};
    std::array<VkBuffer, kMaxBindings> readSet{}, writeSet{};
    std::size_t i = 0, nRead = 0, nWrite = 0;
    for (const RawBuffer* b : buffers) {
      const VkBuffer vb = b->impl().buffer;
      infos[i] = {vb, 0, VK_WHOLE_SIZE};
      VkWriteDescriptorSet& w = descriptorWrites[i];
      w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      w.dstSet = set;
      w.dstBinding = static_cast<std::uint32_t>(i);
      w.descriptorCount = 1;
      if (isTexels(d.bindings[i])) {
        views[i] = b->impl().texelView(b->bytes(), d.bindings[i]);
        w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
        w.pTexelBufferView = &views[i];
      } else {
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w.pBufferInfo = &infos[i];
      }
      if (d.bindings[i] != Access::Write) readSet[nRead++] = vb;
      if (d.bindings[i] != Access::Read) writeSet[nWrite++] = vb;
      ++i;
    }
    access({readSet.data(), nRead}, {writeSet.data(), nWrite}, args);
    vkUpdateDescriptorSets(ctx->device, static_cast<std::uint32_t>(buffers.size()), descriptorWrites.data(), 0, nullptr);
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, 1, &set, 0, nullptr);
    if (pushBytes)
      vkCmdPushConstants(cb, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, static_cast<std::uint32_t>(pushBytes), push);
  }

  void closeStage() {
    if (!stageOpen) return;
    if (queries)
      vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries,
                          static_cast<std::uint32_t>(2 * (stageCount - 1) + 1));
    stageOpen = false;
  }
};

Stream::Stream(Context& context, std::uint32_t maxStages) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.ctx = &context.impl();
  s.maxStages = maxStages;
  VkDevice d = s.ctx->device;
  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = s.ctx->queueFamily;
  TM_VK(vkCreateCommandPool(d, &poolInfo, nullptr, &s.pool));
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = s.pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  TM_VK(vkAllocateCommandBuffers(d, &alloc, &s.cb));
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  TM_VK(vkCreateFence(d, &fenceInfo, nullptr, &s.fence));
  if (s.ctx->info.features.timestamps && maxStages > 0) {
    VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    q.queryType = VK_QUERY_TYPE_TIMESTAMP;
    q.queryCount = 2 * maxStages;
    TM_VK(vkCreateQueryPool(d, &q, nullptr, &s.queries));
  }
}

Stream::~Stream() = default;

void Stream::begin() {
  Impl& s = *impl_;
  if (s.inFlight) wait();
  if (s.recording) throw GpuError("Stream::begin: already recording");
  TM_VK(vkResetCommandBuffer(s.cb, 0));
  for (VkDescriptorPool p : s.descriptorPools) TM_VK(vkResetDescriptorPool(s.ctx->device, p, 0));
  s.currentPool = 0;
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  TM_VK(vkBeginCommandBuffer(s.cb, &begin));
  if (s.queries) vkCmdResetQueryPool(s.cb, s.queries, 0, 2 * s.maxStages);
  s.recording = true;
  s.stageCount = 0;
  s.stageOpen = false;
  s.barriers = 0;
  // Work of earlier submissions (other streams, staging copies) is ordered before this one, for
  // indirect reads too.
  s.barrier(true);
}

void Stream::stage(std::string_view name) {
  Impl& s = *impl_;
  s.requireRecording("stage");
  s.closeStage();
  if (s.stageCount == s.maxStages)
    throw GpuError("Stream: more than " + std::to_string(s.maxStages) + " stages (raise maxStages)");
  if (s.stageCount < s.stageNames.size()) s.stageNames[s.stageCount].assign(name);
  else s.stageNames.emplace_back(name);
  ++s.stageCount;
  if (s.queries)
    vkCmdWriteTimestamp(s.cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, s.queries,
                        static_cast<std::uint32_t>(2 * (s.stageCount - 1)));
  s.stageOpen = true;
}

void Stream::fill(RawBuffer& buffer, std::uint32_t word) {
  Impl& s = *impl_;
  s.requireRecording("fill");
  if (buffer.bytes() == 0) return;
  const VkBuffer b = buffer.impl().buffer;
  s.access({}, {&b, 1});
  vkCmdFillBuffer(s.cb, b, 0, VK_WHOLE_SIZE, word);
}

void Stream::update(RawBuffer& buffer, const void* data, std::size_t bytes, std::size_t offset) {
  Impl& s = *impl_;
  s.requireRecording("update");
  if (bytes % 4 || offset % 4 || bytes > 65536 || offset + bytes > buffer.bytes())
    throw GpuError("Stream::update of '" + buffer.label() + "': " + std::to_string(bytes) + " bytes at " +
                   std::to_string(offset) + " (needs multiples of 4, at most 65536 bytes, inside the buffer)");
  if (bytes == 0) return;
  const VkBuffer b = buffer.impl().buffer;
  s.access({}, {&b, 1});
  vkCmdUpdateBuffer(s.cb, b, offset, bytes, data);
}

void Stream::copy(const RawBuffer& src, RawBuffer& dst, std::size_t bytes, std::size_t srcOffset, std::size_t dstOffset) {
  Impl& s = *impl_;
  s.requireRecording("copy");
  if (srcOffset + bytes > src.bytes() || dstOffset + bytes > dst.bytes())
    throw GpuError("Stream::copy '" + src.label() + "' -> '" + dst.label() + "': range outside the buffers");
  if (bytes == 0) return;
  const VkBuffer a = src.impl().buffer, b = dst.impl().buffer;
  s.access({&a, 1}, {&b, 1});
  VkBufferCopy region{srcOffset, dstOffset, bytes};
  vkCmdCopyBuffer(s.cb, a, b, 1, &region);
}

void Stream::dispatch(const Kernel& kernel, std::uint32_t groups, std::initializer_list<const RawBuffer*> buffers,
                      const void* push, std::size_t pushBytes) {
  Impl& s = *impl_;
  s.requireRecording("dispatch");
  const std::string what = "dispatch of '" + kernel.desc().shader + "'";
  s.checkDispatch(kernel, buffers, pushBytes, what);
  if (groups > s.ctx->info.limits.maxComputeWorkGroupCount[0])
    throw GpuError(what + ": " + std::to_string(groups) + " work groups exceed the device limit (use groupsFor)");
  if (groups == 0) return;
  s.bind(kernel, buffers, push, pushBytes, VK_NULL_HANDLE);
  vkCmdDispatch(s.cb, groups, 1, 1);
}

void Stream::dispatchIndirect(const Kernel& kernel, const RawBuffer& args, std::size_t argsOffset,
                              std::initializer_list<const RawBuffer*> buffers, const void* push, std::size_t pushBytes) {
  Impl& s = *impl_;
  s.requireRecording("dispatchIndirect");
  const std::string what = "indirect dispatch of '" + kernel.desc().shader + "'";
  s.checkDispatch(kernel, buffers, pushBytes, what);
  constexpr std::size_t argsBytes = sizeof(VkDispatchIndirectCommand);
  if (argsOffset % 4 || argsOffset > args.bytes() || args.bytes() - argsOffset < argsBytes)
    throw GpuError(what + ": group counts at byte " + std::to_string(argsOffset) + " of '" + args.label() + "' (" +
                   std::to_string(args.bytes()) + " bytes; needs a multiple of 4 with " + std::to_string(argsBytes) +
                   " bytes inside the buffer)");
  const VkBuffer a = args.impl().buffer;
  s.bind(kernel, buffers, push, pushBytes, a);
  vkCmdDispatchIndirect(s.cb, a, argsOffset);
}

void Stream::submit() {
  Impl& s = *impl_;
  s.requireRecording("submit");
  s.closeStage();
  VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  toHost.srcAccessMask = kWrites;
  toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(s.cb, kWorkStages, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0, nullptr);
  TM_VK(vkEndCommandBuffer(s.cb));
  s.recording = false;
  TM_VK(vkResetFences(s.ctx->device, 1, &s.fence));
  VkSubmitInfo info{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  info.commandBufferCount = 1;
  info.pCommandBuffers = &s.cb;
  s.ctx->submit(info, s.fence);
  s.inFlight = true;
  std::swap(s.submittedStages, s.stageNames);
  s.submittedCount = s.stageCount;
}

void Stream::wait() {
  Impl& s = *impl_;
  if (!s.inFlight) return;
  s.inFlight = false;
  ++s.ctx->hostWaits;
  TM_VK(vkWaitForFences(s.ctx->device, 1, &s.fence, VK_TRUE, UINT64_MAX));
  const std::size_t n = s.submittedCount;
  s.times.resize(n);
  std::vector<std::uint64_t>& ticks = s.ticks;
  ticks.resize(2 * n);
  if (s.queries && n)
    TM_VK(vkGetQueryPoolResults(s.ctx->device, s.queries, 0, static_cast<std::uint32_t>(2 * n),
                                ticks.size() * sizeof(std::uint64_t), ticks.data(), sizeof(std::uint64_t),
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const std::uint32_t bits = s.ctx->timestampValidBits;
  const std::uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  for (std::size_t i = 0; i < n; ++i) {
    double ms = std::numeric_limits<double>::quiet_NaN();
    if (s.queries) {
      const std::uint64_t elapsed = ((ticks[2 * i + 1] & mask) - (ticks[2 * i] & mask)) & mask;
      ms = static_cast<double>(elapsed) * static_cast<double>(s.ctx->info.limits.timestampPeriodNs) * 1e-6;
    }
    s.times[i].name.assign(s.submittedStages[i]);
    s.times[i].gpuMs = ms;
  }
}

const std::vector<StageTime>& Stream::stageTimes() const { return impl_->times; }
std::size_t Stream::barrierCount() const { return impl_->barriers; }

}  // namespace thermomap::gpu
