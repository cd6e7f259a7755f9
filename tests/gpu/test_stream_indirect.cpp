// Indirect dispatches: a count an earlier dispatch left on the GPU sizes a later dispatch in the
// same stream (gpu/indirect.hpp, Stream::dispatchIndirect), with no read-back in between.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "gpu/buffer.hpp"
#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/indirect.hpp"
#include "gpu/kernel.hpp"
#include "gpu/shaders/test_shaders.hpp"
#include "gpu/stream.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

struct CountPush {
  std::uint32_t count, threshold, countIndex;
};
struct IndirectFillPush {
  std::uint32_t countWord, offset;
};
using test_kernels::FillPush;
using test_kernels::ScalePush;

constexpr std::uint32_t kUntouched = 0xdeadbeefu;

KernelDesc countDesc() { return {"test_count_below", {Access::Read, Access::ReadWrite}, sizeof(CountPush), 64, {}}; }
KernelDesc indirectFillDesc(std::uint32_t localSize = 64) {
  return {"test_indirect_fill", {Access::Read, Access::Write}, sizeof(IndirectFillPush), localSize, {}};
}

// values[i] = i * 7919 mod 1000: a spread of values whose count below a threshold the CPU knows.
std::vector<std::uint32_t> spreadValues(std::uint32_t n) {
  std::vector<std::uint32_t> v(n);
  for (std::uint32_t i = 0; i < n; ++i) v[i] = static_cast<std::uint32_t>((std::uint64_t(i) * 7919u) % 1000u);
  return v;
}
std::uint32_t countBelow(const std::vector<std::uint32_t>& values, std::uint32_t threshold) {
  return static_cast<std::uint32_t>(std::count_if(values.begin(), values.end(), [&](std::uint32_t v) { return v < threshold; }));
}

class IndirectTest : public test::GpuTest {
 protected:
  void SetUp() override { addShaderLibrary(context(), shaders::testShaders()); }

  // The GPU's {groups, 1, 1, clamped count} for a count the host wrote at word 2 of a buffer.
  std::vector<std::uint32_t> argsFor(std::uint32_t n, std::uint32_t maxItems, const Kernel& consumer) {
    Buffer<std::uint32_t> counts(context(), 4, "counts");
    const std::uint32_t words[4] = {7, 7, n, 7};
    counts.upload(words);
    IndirectCount indirect(context());
    Stream s(context());
    s.begin();
    indirect.record(s, counts, 2, maxItems, consumer);
    s.run();
    std::vector<std::uint32_t> out(4);
    indirect.buffer().download(out.data(), out.size() * 4);
    return out;
  }

  // Fills `out` with kUntouched, counts the values below `threshold` on the GPU, then writes
  // out[i] = i + 1000 for i below that count (at most maxItems) by an indirect dispatch.
  std::uint32_t fillBelow(std::uint32_t threshold, std::uint32_t maxItems, Buffer<std::uint32_t>& out,
                          std::vector<std::uint32_t>& args) {
    const std::vector<std::uint32_t> values = spreadValues(100000);
    Buffer<std::uint32_t> valueBuffer(context(), values.size(), "values"), counts(context(), 2, "counts");
    valueBuffer.upload(values);
    out.upload(std::vector<std::uint32_t>(out.size(), kUntouched));
    Kernel count(context(), countDesc()), fill(context(), indirectFillDesc());
    IndirectCount indirect(context());
    Stream s(context());
    s.begin();
    const std::size_t initial = s.barrierCount();
    s.fill(counts, 0);
    const auto n = static_cast<std::uint32_t>(values.size());
    s.dispatch(count, count.groupsFor(n), {&valueBuffer, &counts}, CountPush{n, threshold, 1});
    indirect.record(s, counts, 1, maxItems, fill);
    indirect.dispatch(s, fill, {&indirect.buffer(), &out}, IndirectFillPush{IndirectCount::kCountWord, 1000});
    // fill -> count, count -> record, record's compute write -> the indirect read.
    EXPECT_EQ(s.barrierCount(), initial + 3);
    s.run();
    args.resize(4);
    indirect.buffer().download(args.data(), args.size() * 4);
    return countBelow(values, threshold);
  }
};

TEST_F(IndirectTest, GpuGroupCountsFollowGroupsFor) {
  constexpr std::uint32_t maxItems = 5'000'000;
  const std::uint32_t ns[] = {0, 1, 7, 255, 256, 2047, 2048, 2049, 100000, 1u << 22, maxItems + 5};
  const std::uint32_t limit = context().device().limits.maxComputeWorkGroupSize[0];
  for (std::uint32_t localSize : {32u, 256u, std::min(1024u, limit)}) {
    Kernel consumer(context(), indirectFillDesc(localSize));
    for (std::uint32_t n : ns) {
      const std::uint32_t clamped = std::min(n, maxItems);
      const std::vector<std::uint32_t> args = argsFor(n, maxItems, consumer);
      EXPECT_EQ(args[0], consumer.groupsFor(clamped)) << "n " << n << ", local size " << localSize;
      EXPECT_EQ(args[1], 1u);
      EXPECT_EQ(args[2], 1u);
      EXPECT_EQ(args[IndirectCount::kCountWord], clamped) << "n " << n;
    }
    // The largest count: rounded up without wrapping, clamped to the device's group limit.
    constexpr std::uint32_t most = std::numeric_limits<std::uint32_t>::max();
    const std::vector<std::uint32_t> args = argsFor(most, most, consumer);
    EXPECT_EQ(args[0], consumer.groupsFor(most)) << "local size " << localSize;
    EXPECT_EQ(args[IndirectCount::kCountWord], most);
  }
}

TEST_F(IndirectTest, ProcessesExactlyTheCountAnEarlierDispatchWrote) {
  Buffer<std::uint32_t> out(context(), 100000, "out");
  std::vector<std::uint32_t> args;
  const std::uint32_t expected = fillBelow(300, static_cast<std::uint32_t>(out.size()), out, args);
  ASSERT_GT(expected, 2048u * 4);  // several groups on every device
  EXPECT_EQ(args[IndirectCount::kCountWord], expected);
  const std::vector<std::uint32_t> got = out.download();
  for (std::uint32_t i = 0; i < got.size(); ++i)
    ASSERT_EQ(got[i], i < expected ? i + 1000 : kUntouched) << "item " << i << " of a count of " << expected;
}

TEST_F(IndirectTest, ACountPastTheCapacityIsClampedToIt) {
  Buffer<std::uint32_t> out(context(), 6000, "out");
  std::vector<std::uint32_t> args;
  const std::uint32_t capacity = 5000;  // items live in out[0, 5000); the rest must stay
  const std::uint32_t count = fillBelow(300, capacity, out, args);
  ASSERT_GT(count, capacity);
  EXPECT_EQ(args[IndirectCount::kCountWord], capacity);
  const std::vector<std::uint32_t> got = out.download();
  for (std::uint32_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], i < capacity ? i + 1000 : kUntouched) << i;
}

TEST_F(IndirectTest, ACountOfZeroDispatchesNoGroupAndTouchesNothing) {
  Buffer<std::uint32_t> out(context(), 4096, "out");
  std::vector<std::uint32_t> args;
  EXPECT_EQ(fillBelow(0, static_cast<std::uint32_t>(out.size()), out, args), 0u);
  EXPECT_EQ(args, (std::vector<std::uint32_t>{0, 1, 1, 0}));
  const std::vector<std::uint32_t> got = out.download();
  EXPECT_EQ(std::count(got.begin(), got.end(), kUntouched), static_cast<std::ptrdiff_t>(got.size()));
}

// Barriers for other buffers make the group counts visible to shaders but not to the indirect
// read: that read still gets a barrier of its own, and only one.
TEST_F(IndirectTest, AnIndirectReadGetsItsBarrierAfterAnUnrelatedOne) {
  const std::uint32_t n = 50000;
  Buffer<std::uint32_t> counts(context(), 1, "counts"), first(context(), n, "first"), second(context(), n, "second");
  Buffer<float> a(context(), n, "a"), b(context(), n, "b");
  counts.upload(std::vector<std::uint32_t>{n});
  Kernel fill(context(), test_kernels::fillDesc());
  Kernel scale(context(), test_kernels::scaleDesc());
  Kernel indirectFill(context(), indirectFillDesc(128));
  IndirectCount indirect(context());
  Stream s(context());
  s.begin();
  const std::size_t initial = s.barrierCount();
  indirect.record(s, counts, 0, n, indirectFill);  // writes the group counts
  s.dispatch(fill, fill.groupsFor(n), {&a}, FillPush{n, 1.0f, 0.0f});
  EXPECT_EQ(s.barrierCount(), initial);
  s.dispatch(scale, scale.groupsFor(n), {&a, &b}, ScalePush{n, 2.0f});  // reads a: a barrier
  EXPECT_EQ(s.barrierCount(), initial + 1);
  indirect.dispatch(s, indirectFill, {&indirect.buffer(), &first}, IndirectFillPush{IndirectCount::kCountWord, 0});
  EXPECT_EQ(s.barrierCount(), initial + 2);
  indirect.dispatch(s, indirectFill, {&indirect.buffer(), &second}, IndirectFillPush{IndirectCount::kCountWord, 5});
  EXPECT_EQ(s.barrierCount(), initial + 2);  // the same counts, already visible
  indirect.record(s, counts, 0, n / 2, indirectFill);  // overwrites what the dispatches read
  EXPECT_EQ(s.barrierCount(), initial + 3);
  s.run();
  const std::vector<std::uint32_t> f = first.download(), g = second.download();
  const std::vector<float> bv = b.download();
  for (std::uint32_t i = 0; i < n; i += 499) {
    ASSERT_EQ(f[i], i);
    ASSERT_EQ(g[i], i + 5);
    ASSERT_EQ(bv[i], float(i) * 2.0f);
  }
  std::vector<std::uint32_t> args(4);
  indirect.buffer().download(args.data(), 16);
  EXPECT_EQ(args[IndirectCount::kCountWord], n / 2);
}

TEST_F(IndirectTest, MisuseIsAClearError) {
  Buffer<std::uint32_t> counts(context(), 2, "counts"), out(context(), 16, "out"), small(context(), 2, "small");
  Kernel consumer(context(), indirectFillDesc());
  IndirectCount indirect(context());
  Stream s(context());
  s.begin();
  EXPECT_THROW(indirect.record(s, counts, 2, 16, consumer), GpuError);  // past the count buffer
  const IndirectFillPush push{IndirectCount::kCountWord, 0};
  EXPECT_THROW(s.dispatchIndirect(consumer, indirect.buffer(), 2, {&indirect.buffer(), &out}, push), GpuError);
  EXPECT_THROW(s.dispatchIndirect(consumer, indirect.buffer(), 8, {&indirect.buffer(), &out}, push), GpuError);
  EXPECT_THROW(s.dispatchIndirect(consumer, small, 0, {&indirect.buffer(), &out}, push), GpuError);
  EXPECT_THROW(s.dispatchIndirect(consumer, indirect.buffer(), 0, {&out}, push), GpuError);  // one buffer, two bindings
  s.run();
}

}  // namespace
}  // namespace thermomap::gpu
