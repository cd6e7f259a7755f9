#include "gpu/device_info.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "core/error.hpp"

namespace thermomap::gpu {

const char* toString(DeviceType type) {
  switch (type) {
    case DeviceType::Discrete: return "discrete";
    case DeviceType::Integrated: return "integrated";
    case DeviceType::Virtual: return "virtual";
    case DeviceType::Cpu: return "cpu";
    case DeviceType::Other: break;
  }
  return "other";
}

std::string DeviceInfo::apiVersionString() const {
  // VK_API_VERSION_MAJOR/MINOR/PATCH without including vulkan.h in this file.
  return std::to_string((apiVersion >> 22) & 0x7f) + "." + std::to_string((apiVersion >> 12) & 0x3ff) +
         "." + std::to_string(apiVersion & 0xfff);
}

namespace {

int rank(DeviceType type) {
  switch (type) {
    case DeviceType::Discrete: return 0;
    case DeviceType::Integrated: return 1;
    case DeviceType::Virtual: return 2;
    case DeviceType::Cpu: return 3;
    case DeviceType::Other: break;
  }
  return 4;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string listing(const std::vector<DeviceInfo>& devices) {
  std::ostringstream out;
  if (devices.empty()) out << " (this machine has no Vulkan device; is mesa-vulkan-drivers installed?)";
  for (const DeviceInfo& d : devices) {
    out << "\n  " << d.index << ": " << d.name << " (" << toString(d.type) << ")";
    if (!d.usable) out << " unusable: " << d.whyNot;
  }
  return out.str();
}

}  // namespace

std::size_t selectDevice(const std::vector<DeviceInfo>& devices, const std::string& request) {
  if (request.empty()) {
    std::size_t best = devices.size();
    for (std::size_t i = 0; i < devices.size(); ++i)
      if (devices[i].usable && (best == devices.size() || rank(devices[i].type) < rank(devices[best].type)))
        best = i;
    if (best == devices.size()) throw InputError("no usable Vulkan device; devices:" + listing(devices));
    return best;
  }
  std::size_t match = devices.size();
  const bool isIndex = std::all_of(request.begin(), request.end(), [](unsigned char c) { return std::isdigit(c); });
  for (std::size_t i = 0; i < devices.size() && match == devices.size(); ++i) {
    if (isIndex ? std::to_string(devices[i].index) == request
                : lower(devices[i].name).find(lower(request)) != std::string::npos)
      match = i;
  }
  if (match == devices.size())
    throw InputError("no Vulkan device matches '" + request + "' (THERMOMAP_DEVICE or --device); devices:" +
                     listing(devices));
  if (!devices[match].usable)
    throw InputError("Vulkan device '" + devices[match].name + "' cannot run thermomap: " + devices[match].whyNot);
  return match;
}

}  // namespace thermomap::gpu
