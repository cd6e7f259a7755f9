#pragma once
// Records copies, fills and dispatches into one command buffer, inserting a barrier only where a
// command touches a buffer that an earlier command of the stream wrote (or writes one it read),
// submits once and waits on a fence. An indirect dispatch reads its group count from a buffer, so
// a count computed on the GPU sizes a later dispatch without the CPU reading it back. stage() names the commands that follow; timestamp queries
// around each stage give GPU milliseconds per stage. Reuse a stream for every frame (begin()
// resets it without allocating); two streams double-buffer.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace thermomap::gpu {

class Context;
class Kernel;
class RawBuffer;

struct StageTime {
  std::string name;
  double gpuMs = 0;  // NaN where the queue has no timestamps
};

class Stream {
 public:
  explicit Stream(Context& context, std::uint32_t maxStages = 32);
  ~Stream();
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;

  void begin();  // waits for the previous submission if any, then starts recording
  void stage(std::string_view name);

  void fill(RawBuffer& buffer, std::uint32_t word);
  void update(RawBuffer& buffer, const void* data, std::size_t bytes, std::size_t offset = 0);
  void copy(const RawBuffer& src, RawBuffer& dst, std::size_t bytes, std::size_t srcOffset = 0,
            std::size_t dstOffset = 0);
  void dispatch(const Kernel& kernel, std::uint32_t groups,
                std::initializer_list<const RawBuffer*> buffers, const void* push,
                std::size_t pushBytes);
  template <class Push>
  void dispatch(const Kernel& kernel, std::uint32_t groups,
                std::initializer_list<const RawBuffer*> buffers, const Push& push) {
    static_assert(std::is_trivially_copyable_v<Push>);
    dispatch(kernel, groups, buffers, &push, sizeof(Push));
  }
  // The group counts are the three uints at argsOffset in `args` (VkDispatchIndirectCommand), as
  // the GPU holds them when the dispatch starts; each at most the device's
  // maxComputeWorkGroupCount (IndirectCount writes them so). argsOffset: a multiple of 4.
  void dispatchIndirect(const Kernel& kernel, const RawBuffer& args, std::size_t argsOffset,
                        std::initializer_list<const RawBuffer*> buffers, const void* push,
                        std::size_t pushBytes);
  template <class Push>
  void dispatchIndirect(const Kernel& kernel, const RawBuffer& args, std::size_t argsOffset,
                        std::initializer_list<const RawBuffer*> buffers, const Push& push) {
    static_assert(std::is_trivially_copyable_v<Push>);
    dispatchIndirect(kernel, args, argsOffset, buffers, &push, sizeof(Push));
  }

  void submit();
  void wait();  // throws VulkanError (e.g. VK_ERROR_DEVICE_LOST)
  void run() {
    submit();
    wait();
  }

  const std::vector<StageTime>& stageTimes() const;  // of the last completed submission
  std::size_t barrierCount() const;           // barriers recorded since begin()

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::gpu
