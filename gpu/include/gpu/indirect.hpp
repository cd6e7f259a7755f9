#pragma once
// Dispatches sized by an item count that lives on the GPU. A kernel that appends items leaves
// their count in a buffer; record() turns it into the consumer's group count on the GPU, by the
// rule of Kernel::groupsFor, and dispatch() runs the consumer indirectly, so a frame's later
// stages never wait on the CPU to read a count back: the frame stays one submission.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <type_traits>

#include "gpu/buffer.hpp"
#include "gpu/kernel.hpp"

namespace thermomap::gpu {

class Context;
class Stream;

// A count that an earlier kernel of the stream left on the GPU: uint word `word` of `buffer`, at
// most `bound` (the capacity of the buffer its items live in). The bound sizes what the host must
// decide before the GPU has run (buffers, a pass's variant); the passes read the count itself.
struct GpuCount {
  const RawBuffer* buffer = nullptr;
  std::uint32_t word = 0;
  std::size_t bound = 0;
};

class IndirectCount {
 public:
  // Words of buffer(): the consumer's group counts {x, 1, 1}, then the item count it loops over.
  static constexpr std::uint32_t kCountWord = 3;

  explicit IndirectCount(Context& context, std::string label = "indirect count");

  // Records: count = min(countBuffer's uint word countIndex, maxItems), and the group counts that
  // consumer.groupsFor(count) gives. maxItems is the capacity of the buffer the items live in, so
  // a count past it (an append that overflowed) sends no invocation past its end.
  void record(Stream& stream, const RawBuffer& countBuffer, std::uint32_t countIndex, std::uint32_t maxItems,
              const Kernel& consumer);

  // Dispatches consumer over the groups of the last record() (no group at all for a count of 0).
  // The consumer reads its count at word kCountWord of buffer(), bound among `buffers` as
  // Access::Read, and loops over it with common.glsl's itemRange.
  void dispatch(Stream& stream, const Kernel& consumer, std::initializer_list<const RawBuffer*> buffers,
                const void* push, std::size_t pushBytes) const;
  template <class Push>
  void dispatch(Stream& stream, const Kernel& consumer, std::initializer_list<const RawBuffer*> buffers,
                const Push& push) const {
    static_assert(std::is_trivially_copyable_v<Push>);
    dispatch(stream, consumer, buffers, &push, sizeof(Push));
  }

  const RawBuffer& buffer() const { return args_; }

 private:
  Kernel kernel_;  // shaders/dispatch_args.comp
  Buffer<std::uint32_t> args_;
};

}  // namespace thermomap::gpu
