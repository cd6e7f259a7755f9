#include <gtest/gtest.h>

#include "context_impl.hpp"  // gpu/src: to provoke a validation error on purpose
#include "core/error.hpp"
#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

DeviceInfo fake(std::uint32_t index, const char* name, DeviceType type, bool usable = true) {
  DeviceInfo d;
  d.index = index;
  d.name = name;
  d.type = type;
  d.usable = usable;
  if (!usable) d.whyNot = "Vulkan 1.1.0 < 1.2";
  return d;
}

TEST(SelectDevice, PrefersDiscreteThenIntegratedThenVirtualThenCpu) {
  std::vector<DeviceInfo> devices = {fake(0, "llvmpipe", DeviceType::Cpu), fake(1, "Virgl", DeviceType::Virtual),
                                     fake(2, "Intel Iris", DeviceType::Integrated),
                                     fake(3, "NVIDIA RTX", DeviceType::Discrete)};
  EXPECT_EQ(selectDevice(devices, ""), 3u);
  devices.pop_back();
  EXPECT_EQ(selectDevice(devices, ""), 2u);
  devices.pop_back();
  EXPECT_EQ(selectDevice(devices, ""), 1u);
  devices.pop_back();
  EXPECT_EQ(selectDevice(devices, ""), 0u);
}

TEST(SelectDevice, SkipsUnusableDevicesAndHonoursRequests) {
  const std::vector<DeviceInfo> devices = {fake(0, "llvmpipe (LLVM 15)", DeviceType::Cpu),
                                           fake(1, "Old Discrete", DeviceType::Discrete, false)};
  EXPECT_EQ(selectDevice(devices, ""), 0u);
  EXPECT_EQ(selectDevice(devices, "0"), 0u);
  EXPECT_EQ(selectDevice(devices, "LLVMPIPE"), 0u);  // case-insensitive substring
  try {
    selectDevice(devices, "1");
    FAIL() << "an unusable device was selected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1.1.0 < 1.2"), std::string::npos) << e.what();
  }
  try {
    selectDevice(devices, "radeon");
    FAIL() << "a missing device was selected";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'radeon'"), std::string::npos) << what;
    EXPECT_NE(what.find("0: llvmpipe"), std::string::npos) << "should list the devices: " << what;
  }
  EXPECT_THROW(selectDevice({}, ""), InputError);
}

TEST(Context, EnumeratesLavapipeWithItsLimitsAndFeatures) {
  const auto devices = Context::enumerateDevices();
  ASSERT_FALSE(devices.empty());
  const auto it = std::find_if(devices.begin(), devices.end(),
                               [](const DeviceInfo& d) { return d.name.find("llvmpipe") != std::string::npos; });
  ASSERT_NE(it, devices.end()) << "tests run on Mesa's lavapipe (VK_DRIVER_FILES)";
  EXPECT_TRUE(it->usable);
  EXPECT_EQ(it->type, DeviceType::Cpu);
  EXPECT_EQ(it->driverName, "llvmpipe");
  EXPECT_GE(it->apiVersion, (1u << 22) | (2u << 12));
  EXPECT_GT(it->subgroupSize, 0u);
  EXPECT_GE(it->limits.maxStorageBufferRange, 128ull << 20);
  EXPECT_GE(it->limits.maxPushConstantsSize, 128u);
  EXPECT_GE(it->limits.maxComputeWorkGroupInvocations, 256u);
  EXPECT_GE(it->limits.maxComputeWorkGroupCount[0], 65535u);
  EXPECT_TRUE(it->features.bufferInt64Atomics);  // lavapipe has them; the fallbacks are forced below
  EXPECT_TRUE(it->features.subgroupShuffle);
  EXPECT_TRUE(it->features.timestamps);
  EXPECT_TRUE(it->features.privateSharedRows);  // a CPU device with 32 KiB of shared memory
}

TEST(Context, OptionsSwitchFeaturesOffAndLowerLimits) {
  ContextOptions o = test::validatedOptions();
  o.disableInt64Atomics = true;
  o.disableSubgroups = true;
  o.disableRgb8Texels = true;
  o.disablePrivateSharedRows = true;
  o.maxStorageBufferRange = 1 << 20;
  Context context(o);
  EXPECT_FALSE(context.device().features.rgb8TexelBuffers);
  EXPECT_FALSE(context.device().features.privateSharedRows);
  EXPECT_FALSE(context.device().features.bufferInt64Atomics);
  EXPECT_FALSE(context.device().features.subgroupShuffle);
  EXPECT_FALSE(context.device().features.subgroupArithmetic);
  EXPECT_EQ(context.device().limits.maxStorageBufferRange, 1u << 20);
  test::expectNoValidationMessages(context);
}

TEST(Context, EnvironmentSetsDeviceValidationAndDisabledFeatures) {
  setenv("THERMOMAP_DISABLE", "int64-atomics,host-visible,rgb8-texels,private-rows", 1);
  ContextOptions o = ContextOptions::fromEnvironment();
  EXPECT_TRUE(o.disableInt64Atomics);
  EXPECT_TRUE(o.disableRgb8Texels);
  EXPECT_TRUE(o.disablePrivateSharedRows);
  EXPECT_TRUE(o.forceStaging);
  EXPECT_FALSE(o.disableSubgroups);
  EXPECT_TRUE(o.validation);  // THERMOMAP_VALIDATION=1 in the test environment
  setenv("THERMOMAP_DISABLE", "int64-atomics,teleport", 1);
  EXPECT_THROW(ContextOptions::fromEnvironment(), InputError);
  unsetenv("THERMOMAP_DISABLE");
}

TEST(Context, UnknownDeviceIsAClearError) {
  ContextOptions o = test::validatedOptions();
  o.device = "no-such-device";
  EXPECT_THROW(Context{o}, InputError);
}

TEST(Context, ValidationMessagesAreRecorded) {
  Context context(test::validatedOptions());
  // A zero-sized buffer violates VUID-VkBufferCreateInfo-size-00912: the messenger must see it.
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = 0;
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  const VkResult r = vkCreateBuffer(context.impl().device, &info, nullptr, &buffer);
  if (r == VK_SUCCESS && buffer) vkDestroyBuffer(context.impl().device, buffer, nullptr);
  const auto messages = context.validationMessages();
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages.front().find("00912"), std::string::npos) << messages.front();
  context.clearValidationMessages();
  EXPECT_TRUE(context.validationMessages().empty());
}

TEST(VulkanError, NamesTheCallAndTheResult) {
  const VulkanError e("vkAllocateMemory", VK_ERROR_OUT_OF_DEVICE_MEMORY, "buffer 'points'");
  EXPECT_STREQ(e.what(), "vkAllocateMemory failed: VK_ERROR_OUT_OF_DEVICE_MEMORY (buffer 'points')");
  EXPECT_EQ(resultName(VK_ERROR_DEVICE_LOST), "VK_ERROR_DEVICE_LOST");
  EXPECT_EQ(resultName(-123456), "VkResult(-123456)");
}

}  // namespace
}  // namespace thermomap::gpu
