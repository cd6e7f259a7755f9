#include <cstring>
#include <string>

#include "cloud_readers.hpp"
#include "core/error.hpp"

namespace thermomap::host {

// KITTI velodyne: float32 x y z intensity per point, no header.
std::vector<glm::vec4> readKittiBin(const std::filesystem::path& path) {
  const auto bytes = readFileBytes(path);
  if (bytes.size() % 16 != 0)
    throw InputError("KITTI cloud '" + path.string() + "': " + std::to_string(bytes.size()) +
                     " bytes is not a multiple of 16 (float32 x y z intensity)");
  std::vector<glm::vec4> out(bytes.size() / 16);
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

}  // namespace thermomap::host
