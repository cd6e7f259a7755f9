#pragma once
// Human-readable description of Vulkan devices, as `thermomap devices` prints it.
#include <ostream>
#include <vector>

#include "gpu/device_info.hpp"

namespace thermomap::host {

// One block per device; the selected one is marked with '*'.
void printDevices(std::ostream& out, const std::vector<gpu::DeviceInfo>& devices, std::size_t selected);

}  // namespace thermomap::host
