#include <gtest/gtest.h>

#include <numeric>

#include "gpu/buffer.hpp"
#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/stream.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

using test::GpuTest;

std::vector<float> iota(std::size_t n) {
  std::vector<float> v(n);
  std::iota(v.begin(), v.end(), 0.5f);
  return v;
}

class BufferTest : public GpuTest {};

TEST_F(BufferTest, MappedWhereHostVisibleAndRoundTrips) {
  Buffer<float> b(context(), 1000, "values");
  EXPECT_TRUE(b.mapped()) << "lavapipe memory is host-visible";
  EXPECT_EQ(b.span().size(), 1000u);
  const auto v = iota(1000);
  b.upload(v);
  EXPECT_EQ(b.download(), v);
  EXPECT_EQ(b.span()[10], 10.5f);
  // Partial transfers at an offset.
  const std::vector<float> part = {-1, -2, -3};
  b.upload(part, 500);
  std::vector<float> back(3);
  b.download(back, 500);
  EXPECT_EQ(back, part);
}

TEST_F(BufferTest, RangesOutsideTheBufferAreRefused) {
  Buffer<float> b(context(), 10, "small");
  const auto v = iota(11);
  try {
    b.upload(v);
    FAIL() << "an upload past the end was accepted";
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("'small'"), std::string::npos) << e.what();
  }
  std::vector<float> out(5);
  EXPECT_THROW(b.download(out, 6), GpuError);
}

TEST_F(BufferTest, EmptyBuffersAreAllowed) {
  Buffer<float> b(context(), 0, "empty");
  EXPECT_EQ(b.size(), 0u);
  EXPECT_TRUE(b.download().empty());
}

TEST(BufferStaging, DeviceLocalMemoryGoesThroughStagingCopies) {
  ContextOptions o = test::validatedOptions();
  o.forceStaging = true;
  Context context(o);
  Buffer<float> b(context, 100000, "device-local");
  EXPECT_FALSE(b.mapped());
  EXPECT_TRUE(b.span().empty());
  const auto v = iota(100000);
  b.upload(v);
  EXPECT_EQ(b.download(), v);
  const std::vector<float> part = {7, 8};
  b.upload(part, 99998);
  std::vector<float> back(2);
  b.download(back, 99998);
  EXPECT_EQ(back, part);
  test::expectNoValidationMessages(context);
}

// Context::queueCounters sees every submission and every CPU wait: a staging copy is one of each,
// a stream's submit one submission and its wait one wait; mapped memory is neither.
TEST(BufferStaging, QueueCountersCountStagingCopiesAndStreamWaits) {
  ContextOptions o = test::validatedOptions();
  o.forceStaging = true;
  Context staged(o);
  Buffer<float> b(staged, 1000, "device-local");
  const QueueCounters before = staged.queueCounters();
  b.upload(iota(1000));
  (void)b.download();
  const QueueCounters after = staged.queueCounters();
  EXPECT_EQ(after.submissions - before.submissions, 2u);
  EXPECT_EQ(after.hostWaits - before.hostWaits, 2u);
  Stream s(staged);
  s.begin();
  s.fill(b, 0u);
  s.submit();
  EXPECT_EQ(staged.queueCounters().submissions, after.submissions + 1);
  EXPECT_EQ(staged.queueCounters().hostWaits, after.hostWaits);
  s.wait();
  s.wait();  // nothing in flight: no second wait
  EXPECT_EQ(staged.queueCounters().hostWaits, after.hostWaits + 1);

  Context mapped(test::validatedOptions());
  Buffer<float> m(mapped, 1000, "mapped");
  if (!m.mapped()) GTEST_SKIP() << "this device's storage memory is not host-visible";
  const QueueCounters start = mapped.queueCounters();
  m.upload(iota(1000));
  (void)m.download();
  EXPECT_EQ(mapped.queueCounters().submissions, start.submissions);
  EXPECT_EQ(mapped.queueCounters().hostWaits, start.hostWaits);
}

TEST(BufferLimits, AboveMaxStorageBufferRangeIsRefusedOrChunked) {
  ContextOptions o = test::validatedOptions();
  o.maxStorageBufferRange = 1 << 20;  // 1 MiB: 262144 floats
  Context context(o);
  try {
    Buffer<float> tooBig(context, (1 << 18) + 1, "too big");
    FAIL() << "a buffer above maxStorageBufferRange was created";
  } catch (const GpuError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'too big'"), std::string::npos) << what;
    EXPECT_NE(what.find("maxStorageBufferRange"), std::string::npos) << what;
  }
  Buffer<float> exact(context, 1 << 18, "exactly the limit");
  EXPECT_EQ(exact.bytes(), 1u << 20);

  const std::size_t n = 600000;
  ChunkedBuffer<float> chunked(context, n, "chunked");
  EXPECT_EQ(chunked.chunkSize(), std::size_t(1) << 18);
  ASSERT_EQ(chunked.chunkCount(), 3u);
  EXPECT_EQ(chunked.chunk(2).size(), n - 2 * (std::size_t(1) << 18));
  const auto v = iota(n);
  chunked.upload(v);
  EXPECT_EQ(chunked.download(), v);
  EXPECT_EQ(chunked.chunk(1).download()[0], v[1 << 18]);

  ChunkedBuffer<float> small(context, 10, "caller-sized", 4);
  EXPECT_EQ(small.chunkCount(), 3u);
  test::expectNoValidationMessages(context);
}

}  // namespace
}  // namespace thermomap::gpu
