#include "gpu/indirect.hpp"

#include <algorithm>

#include "gpu/error.hpp"
#include "gpu/stream.hpp"

namespace thermomap::gpu {

namespace {

struct DispatchArgsPush {
  std::uint32_t countIndex, maxItems, itemsPerGroup, maxGroups;
};
static_assert(sizeof(DispatchArgsPush) == 16);

// The consumer's rule of Kernel::groupsFor, for the GPU to apply.
DispatchArgsPush ruleOf(const Kernel& k) {
  DispatchArgsPush rule{};
  rule.maxGroups = k.maxGroups();
  rule.itemsPerGroup = static_cast<std::uint32_t>(std::min<std::uint64_t>(k.itemsPerGroup(), 0xffffffffu));
  return rule;
}

}  // namespace

IndirectCount::IndirectCount(Context& context, std::string label)
    : kernel_(context, {"dispatch_args", {Access::Read, Access::Write}, sizeof(DispatchArgsPush), 1, {}}),
      args_(context, kCountWord + 1, std::move(label)) {}

void IndirectCount::record(Stream& stream, const RawBuffer& countBuffer, std::uint32_t countIndex,
                           std::uint32_t maxItems, const Kernel& consumer) {
  if ((std::uint64_t(countIndex) + 1) * 4 > countBuffer.bytes())
    throw GpuError("IndirectCount::record for '" + consumer.desc().shader + "': count word " +
                   std::to_string(countIndex) + " outside '" + countBuffer.label() + "' (" +
                   std::to_string(countBuffer.bytes()) + " bytes)");
  DispatchArgsPush push = ruleOf(consumer);
  push.countIndex = countIndex;
  push.maxItems = maxItems;
  stream.dispatch(kernel_, 1, {&countBuffer, &args_}, push);
}

void IndirectCount::dispatch(Stream& stream, const Kernel& consumer, std::initializer_list<const RawBuffer*> buffers,
                             const void* push, std::size_t pushBytes) const {
  stream.dispatchIndirect(consumer, args_, 0, buffers, push, pushBytes);
}

}  // namespace thermomap::gpu
