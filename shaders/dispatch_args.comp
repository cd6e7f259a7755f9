#version 460
// The group counts of a dispatch over an item count that an earlier kernel left on the GPU
// (gpu::IndirectCount), by the rule of Kernel::groupsFor, so that no frame waits on the CPU to
// read the count back. One invocation: it reads one word and writes four.
layout(local_size_x = 1) in;
layout(std430, binding = 0) readonly buffer Counts { uint counts[]; };
// {groups, 1, 1} as VkDispatchIndirectCommand, then the clamped count, which the consumer reads.
layout(std430, binding = 1) writeonly buffer Args { uint args[]; };
layout(push_constant) uniform Push {
  uint countIndex;
  uint maxItems;       // capacity of the items' buffer: an overflowed count never reads past it
  uint itemsPerGroup;  // max(localSize, the device's least items per group)
  uint maxGroups;      // the device's group limit (fewer on a CPU device)
} pc;
void main() {
  uint n = min(counts[pc.countIndex], pc.maxItems);
  // Rounded up without forming n + itemsPerGroup - 1, which could wrap for n near 2^32.
  uint groups = n / pc.itemsPerGroup + (n % pc.itemsPerGroup != 0u ? 1u : 0u);
  args[0] = min(groups, pc.maxGroups);
  args[1] = 1u;
  args[2] = 1u;
  args[3] = n;
}
