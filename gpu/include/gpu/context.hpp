#pragma once
// The Vulkan instance, the selected device and its compute queue. Headless: no window system.
// Everything else in gpu/ (buffers, kernels, streams) is created from a Context, which must
// outlive them.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gpu/device_info.hpp"

namespace thermomap::gpu {

struct ContextOptions {
  std::string device;                 // index or name substring; empty: automatic
  bool validation = false;            // VK_LAYER_KHRONOS_validation + synchronisation validation
  bool disableInt64Atomics = false;   // exercise the 32-bit fallbacks on any device
  bool disableSubgroups = false;      // exercise the shared-memory fallbacks
  bool disableRgb8Texels = false;     // exercise the decode passes of 3-byte frames
  bool disablePrivateSharedRows = false;  // exercise the shared atomics that CPU devices avoid
  bool forceStaging = false;          // device-local memory and staging copies everywhere
  std::uint64_t maxStorageBufferRange = 0;  // non-zero: lower the device limit (tests of chunking)

  // THERMOMAP_DEVICE (device), THERMOMAP_VALIDATION=1 (validation) and
  // THERMOMAP_DISABLE=int64-atomics,subgroups,host-visible,rgb8-texels,private-rows (the switches
  // above).
  static ContextOptions fromEnvironment();
};

// Work handed to the queue and CPU waits on it, since the context was made: the measure of "one
// submission per frame, no waits inside the frame loop" (staging copies count as both).
struct QueueCounters {
  std::uint64_t submissions = 0;
  std::uint64_t hostWaits = 0;
};

class Context {
 public:
  explicit Context(ContextOptions options = ContextOptions::fromEnvironment());
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // The selected device with the limits and features in effect for this context.
  const DeviceInfo& device() const;
  const ContextOptions& options() const;

  // Validation warnings and errors seen since creation (or the last clear). Empty when
  // validation is off.
  std::vector<std::string> validationMessages() const;
  void clearValidationMessages();

  QueueCounters queueCounters() const;

  // Every Vulkan device of this machine, without creating a logical device.
  static std::vector<DeviceInfo> enumerateDevices();

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::gpu
