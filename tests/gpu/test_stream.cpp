#include <gtest/gtest.h>

#include <cmath>

#include "gpu/buffer.hpp"
#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/kernel.hpp"
#include "gpu/shaders/test_shaders.hpp"
#include "gpu/stream.hpp"
#include "shaders/embedded.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

using test_kernels::FillPush;
using test_kernels::fillDesc;
using test_kernels::ScalePush;
using test_kernels::scaleDesc;

// The kernels above are the test library's (tests/gpu/shaders), not the product's.
class StreamTest : public test::GpuTest {
 protected:
  void SetUp() override { addShaderLibrary(context(), shaders::testShaders()); }
};

TEST(Shaders, AreEmbeddedAtBuildTime) {
  const shaders::Shader* s = shaders::find(shaders::embedded(), "project_depth_int64");
  ASSERT_NE(s, nullptr);
  ASSERT_GT(s->words.size(), 5u);
  EXPECT_EQ(s->words[0], 0x07230203u);  // SPIR-V magic number
  EXPECT_EQ(shaders::find(shaders::embedded(), "no_such_shader"), nullptr);
  EXPECT_GE(shaders::embedded().shaders.size(), 6u);
}

TEST_F(StreamTest, DependentDispatchesGetABarrierIndependentOnesDoNot) {
  const std::uint32_t n = 100000;
  Buffer<float> a(context(), n, "a"), b(context(), n, "b"), c(context(), n, "c");
  Kernel fill(context(), fillDesc()), scale(context(), scaleDesc());
  Stream s(context());
  s.begin();
  const std::size_t initial = s.barrierCount();  // begin() orders after earlier submissions
  s.dispatch(fill, fill.groupsFor(n), {&a}, FillPush{n, 1.0f, 0.0f});
  s.dispatch(fill, fill.groupsFor(n), {&c}, FillPush{n, 2.0f, 1.0f});  // independent of a
  EXPECT_EQ(s.barrierCount(), initial);
  s.dispatch(scale, scale.groupsFor(n), {&a, &b}, ScalePush{n, 3.0f});  // reads a: barrier
  EXPECT_EQ(s.barrierCount(), initial + 1);
  s.dispatch(scale, scale.groupsFor(n), {&b, &a}, ScalePush{n, 0.5f});  // reads b, overwrites a
  EXPECT_EQ(s.barrierCount(), initial + 2);
  s.run();
  const auto av = a.download(), bv = b.download(), cv = c.download();
  for (std::uint32_t i = 0; i < n; i += 997) {
    EXPECT_EQ(bv[i], float(i) * 3.0f);
    EXPECT_EQ(av[i], float(i) * 3.0f * 0.5f);
    EXPECT_EQ(cv[i], float(i) * 2.0f + 1.0f);
  }
}

TEST_F(StreamTest, CopiesFillsAndUpdatesAreOrdered) {
  Buffer<std::uint32_t> a(context(), 64, "a"), b(context(), 64, "b");
  Stream s(context());
  s.begin();
  s.fill(a, 0xdeadbeefu);
  const std::uint32_t words[4] = {1, 2, 3, 4};
  s.update(a, words, sizeof(words), 8);
  s.copy(a, b, 64 * 4);
  s.run();
  const auto out = b.download();
  EXPECT_EQ(out[0], 0xdeadbeefu);
  EXPECT_EQ(out[2], 1u);
  EXPECT_EQ(out[5], 4u);
  EXPECT_EQ(out[6], 0xdeadbeefu);
  EXPECT_THROW(s.update(a, words, 3), GpuError);  // outside begin()/submit()
  s.begin();
  EXPECT_THROW(s.update(a, words, 3), GpuError);  // not a multiple of 4
  EXPECT_THROW(s.copy(a, b, 65 * 4), GpuError);   // past the end
  s.run();
}

TEST_F(StreamTest, StagesAreTimedOnTheDevice) {
  const std::uint32_t n = 1 << 20;
  Buffer<float> a(context(), n, "a"), b(context(), n, "b");
  Kernel fill(context(), fillDesc(256)), scale(context(), scaleDesc());
  Stream s(context());
  s.begin();
  s.stage("fill");
  s.dispatch(fill, fill.groupsFor(n), {&a}, FillPush{n, 1.0f, 0.0f});
  s.stage("scale");
  s.dispatch(scale, scale.groupsFor(n), {&a, &b}, ScalePush{n, 2.0f});
  s.run();
  const auto times = s.stageTimes();
  ASSERT_EQ(times.size(), 2u);
  EXPECT_EQ(times[0].name, "fill");
  EXPECT_EQ(times[1].name, "scale");
  for (const auto& t : times) {
    EXPECT_TRUE(std::isfinite(t.gpuMs));
    EXPECT_GT(t.gpuMs, 0.0) << t.name;
    EXPECT_LT(t.gpuMs, 60000.0) << t.name;
  }
}

TEST_F(StreamTest, IsReusedFrameAfterFrame) {
  const std::uint32_t n = 4096;
  Buffer<float> a(context(), n, "a");
  Kernel fill(context(), fillDesc());
  Stream s(context());
  for (int frame = 0; frame < 100; ++frame) {  // more dispatches than one descriptor pool holds
    s.begin();
    s.stage("frame");
    s.dispatch(fill, fill.groupsFor(n), {&a}, FillPush{n, 0.0f, float(frame)});
    s.run();
    ASSERT_EQ(a.span()[n - 1], float(frame));
  }
  s.begin();
  for (int i = 0; i < 200; ++i) s.dispatch(fill, fill.groupsFor(n), {&a}, FillPush{n, 1.0f, float(i)});
  s.run();
  EXPECT_EQ(a.span()[1], 200.0f);
}

TEST_F(StreamTest, TwoStreamsDoubleBufferFrames) {
  const std::uint32_t n = 1 << 16;
  Buffer<float> a(context(), n, "frame A"), b(context(), n, "frame B");
  Kernel fill(context(), fillDesc());
  Stream first(context()), second(context());
  for (int frame = 0; frame < 6; frame += 2) {
    first.begin();
    first.dispatch(fill, fill.groupsFor(n), {&a}, FillPush{n, 1.0f, float(frame)});
    first.submit();  // in flight while the next frame is recorded
    second.begin();
    second.dispatch(fill, fill.groupsFor(n), {&b}, FillPush{n, 1.0f, float(frame + 1)});
    second.submit();
    first.wait();
    EXPECT_EQ(a.span()[n - 1], float(n - 1 + frame));
    second.wait();
    EXPECT_EQ(b.span()[n - 1], float(n + frame));
  }
}

TEST_F(StreamTest, GroupCountsAreClampedForGridStrideKernels) {
  Kernel fill(context(), fillDesc(32));
  const std::uint32_t limit = context().device().limits.maxComputeWorkGroupCount[0];
  const bool cpu = context().device().type == DeviceType::Cpu;
  EXPECT_EQ(fill.groupsFor(0), 0u);
  if (cpu) {  // CPU drivers pay per group: at least 2048 items each
    EXPECT_EQ(fill.groupsFor(33), 1u);
    EXPECT_EQ(fill.groupsFor(2048), 1u);
    EXPECT_EQ(fill.groupsFor(2049), 2u);
    EXPECT_EQ(fill.groupsFor(24000), 12u);
  } else {
    EXPECT_EQ(fill.groupsFor(33), 2u);
  }
  const std::uint32_t clamped = fill.groupsFor(std::uint64_t(limit) * 32 * 4);
  EXPECT_LE(clamped, limit);
  if (cpu) EXPECT_EQ(clamped, 128u);  // CPU drivers: few, long groups
  else EXPECT_EQ(clamped, limit);
  // A clamped dispatch still covers every element.
  const std::uint32_t n = 10000;
  Buffer<float> a(context(), n, "a");
  Stream s(context());
  s.begin();
  s.dispatch(fill, 3, {&a}, FillPush{n, 1.0f, 0.0f});
  s.run();
  EXPECT_EQ(a.download()[n - 1], float(n - 1));
}

TEST_F(StreamTest, KernelAndDispatchMisuseAreClearErrors) {
  KernelDesc big = fillDesc();
  big.pushConstantBytes = context().device().limits.maxPushConstantsSize + 4;
  try {
    Kernel k(context(), big);
    FAIL() << "oversized push constants accepted";
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("maxPushConstantsSize"), std::string::npos) << e.what();
  }
  KernelDesc unknown = fillDesc();
  unknown.shader = "no_such_shader";
  EXPECT_THROW(Kernel(context(), unknown), GpuError);
  KernelDesc huge = fillDesc(context().device().limits.maxComputeWorkGroupInvocations * 2);
  EXPECT_THROW(Kernel(context(), huge), GpuError);

  Kernel fill(context(), fillDesc());
  Buffer<float> a(context(), 16, "a"), b(context(), 16, "b");
  Stream s(context());
  s.begin();
  EXPECT_THROW(s.dispatch(fill, 1, {&a, &b}, FillPush{16, 1, 0}), GpuError);  // two buffers, one binding
  EXPECT_THROW(s.dispatch(fill, 1, {&a}, ScalePush{16, 1}), GpuError);        // wrong push size
  EXPECT_THROW(s.dispatch(fill, context().device().limits.maxComputeWorkGroupCount[0] + 1u, {&a}, FillPush{16, 1, 0}),
               GpuError);
  s.run();
}

TEST_F(StreamTest, PipelinesAreCachedPerKernelDescription) {
  Kernel a(context(), fillDesc(64)), b(context(), fillDesc(64)), c(context(), fillDesc(128));
  EXPECT_EQ(&a.pipeline(), &b.pipeline());
  EXPECT_NE(&a.pipeline(), &c.pipeline());
}

}  // namespace
}  // namespace thermomap::gpu
