#pragma once
// What a Vulkan device is and can do, as thermomap needs to know it. Filled by
// Context::enumerateDevices() and Context::device(); printed by `thermomap devices`.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace thermomap::gpu {

enum class DeviceType { Discrete, Integrated, Virtual, Cpu, Other };
const char* toString(DeviceType type);

struct DeviceLimits {
  std::uint64_t maxStorageBufferRange = 0;
  std::uint32_t maxTexelBufferElements = 0;
  std::uint32_t maxPushConstantsSize = 0;
  std::array<std::uint32_t, 3> maxComputeWorkGroupCount{};
  std::array<std::uint32_t, 3> maxComputeWorkGroupSize{};
  std::uint32_t maxComputeWorkGroupInvocations = 0;
  std::uint32_t maxComputeSharedMemorySize = 0;
  float timestampPeriodNs = 0;
};

// Optional features. A Context reports what it enabled (ContextOptions can switch features off
// to exercise the fallback paths).
struct DeviceFeatures {
  bool shaderInt64 = false;
  bool bufferInt64Atomics = false;  // shaderBufferInt64Atomics
  bool bufferFloat32AtomicAdd = false;
  bool bufferFloat32AtomicMinMax = false;
  bool storageBuffer8Bit = false;
  bool storageBuffer16Bit = false;
  bool shaderFloat16 = false;
  bool subgroupShuffle = false;     // basic + shuffle in compute shaders
  bool subgroupArithmetic = false;  // basic + arithmetic in compute shaders
  bool timestamps = false;          // on the compute queue
  bool rgb8TexelBuffers = false;    // uniform texel buffers of R8G8B8_UINT (Access::ReadTexelsRgb8)
  // CPU devices with 32 KiB of shared memory: counts go into a shared row per invocation, with
  // plain increments (fusion_histogram.comp). A shared atomic there is a locked instruction per lane.
  bool privateSharedRows = false;
};

struct DeviceInfo {
  std::uint32_t index = 0;  // position in vkEnumeratePhysicalDevices
  std::string name;
  DeviceType type = DeviceType::Other;
  std::uint32_t vendorId = 0, deviceId = 0;
  std::string driverName, driverInfo;
  std::uint32_t apiVersion = 0;
  std::uint32_t subgroupSize = 0;
  DeviceLimits limits;
  DeviceFeatures features;
  // thermomap needs Vulkan 1.2 and a compute queue; otherwise `usable` is false and `whyNot` says.
  bool usable = false;
  std::string whyNot;

  std::string apiVersionString() const;  // "1.3.230"
};

// The device to use: `request` is an index or a case-insensitive substring of the name; empty
// picks the best usable device (discrete > integrated > virtual > CPU). Throws InputError that
// lists the devices when nothing matches or the match is unusable.
std::size_t selectDevice(const std::vector<DeviceInfo>& devices, const std::string& request);

}  // namespace thermomap::gpu
