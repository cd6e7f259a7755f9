#pragma once
// Internal: the cloud readers behind readCloud (host/cloud_io.hpp), one file per format.
#include <cstdint>
#include <filesystem>
#include <glm/vec4.hpp>
#include <vector>

namespace thermomap::host {

// The whole file; InputError("cannot open '<path>'").
std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path);

std::vector<glm::vec4> readPcd(const std::filesystem::path& path);        // pcd_io.cpp
std::vector<glm::vec4> readKittiBin(const std::filesystem::path& path);   // kitti_bin.cpp
std::vector<glm::vec4> readPlyCloud(const std::filesystem::path& path);   // ply_vertices.cpp

}  // namespace thermomap::host
