#include "host/device_report.hpp"

#include <iomanip>

namespace thermomap::host {

namespace {

const char* yesNo(bool b) { return b ? "yes" : "no"; }

}  // namespace

void printDevices(std::ostream& out, const std::vector<gpu::DeviceInfo>& devices, std::size_t selected) {
  if (devices.empty()) out << "no Vulkan devices found\n";
  for (const gpu::DeviceInfo& d : devices) {
    const gpu::DeviceLimits& l = d.limits;
    const gpu::DeviceFeatures& f = d.features;
    out << (d.index == selected ? "* " : "  ") << d.index << ": " << d.name << " (" << gpu::toString(d.type)
        << ")" << (d.index == selected ? "  [selected]" : "") << "\n";
    out << "      driver            " << d.driverName << " " << d.driverInfo << "\n"
        << "      Vulkan            " << d.apiVersionString() << "\n";
    if (!d.usable) {
      out << "      unusable          " << d.whyNot << "\n";
      continue;
    }
    out << "      subgroup size     " << d.subgroupSize << "\n"
        << "      maxStorageBufferRange " << l.maxStorageBufferRange << " bytes ("
        << l.maxStorageBufferRange / (1024 * 1024) << " MiB)\n"
        << "      maxPushConstantsSize  " << l.maxPushConstantsSize << " bytes\n"
        << "      work groups       count " << l.maxComputeWorkGroupCount[0] << " x " << l.maxComputeWorkGroupCount[1]
        << " x " << l.maxComputeWorkGroupCount[2] << ", size " << l.maxComputeWorkGroupSize[0] << " x "
        << l.maxComputeWorkGroupSize[1] << " x " << l.maxComputeWorkGroupSize[2] << ", invocations "
        << l.maxComputeWorkGroupInvocations << ", shared memory " << l.maxComputeSharedMemorySize << " bytes\n"
        << "      timestamps        " << yesNo(f.timestamps) << " (period " << l.timestampPeriodNs << " ns)\n"
        << "      features          shaderInt64 " << yesNo(f.shaderInt64) << ", shaderBufferInt64Atomics "
        << yesNo(f.bufferInt64Atomics) << ", float32 atomic add " << yesNo(f.bufferFloat32AtomicAdd)
        << ", float32 atomic min/max " << yesNo(f.bufferFloat32AtomicMinMax) << "\n"
        << "                        8-bit storage " << yesNo(f.storageBuffer8Bit) << ", 16-bit storage "
        << yesNo(f.storageBuffer16Bit) << ", float16 " << yesNo(f.shaderFloat16) << ", subgroup shuffle "
        << yesNo(f.subgroupShuffle) << ", subgroup arithmetic " << yesNo(f.subgroupArithmetic)
        << ", rgb8 texel buffers " << yesNo(f.rgb8TexelBuffers) << ", private shared rows "
        << yesNo(f.privateSharedRows) << "\n";
  }
}

}  // namespace thermomap::host
