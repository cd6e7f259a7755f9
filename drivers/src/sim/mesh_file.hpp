#pragma once
// Triangle meshes read from a file for the scene YAML's `meshes`: PLY through the project's PLY
// reader (a vertex element with x y z, a face element with vertex_indices or vertex_index),
// OBJ through tinyobjloader. Polygons are split into triangle fans. Errors are InputErrors
// naming the file: it is missing, malformed, has no triangles, a face of fewer than three
// vertices, an index out of range or a coordinate that is not finite.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <vector>

namespace thermomap::drivers::sim {

struct MeshData {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// By extension, .ply or .obj (either case).
MeshData readMeshFile(const std::filesystem::path& path);

}  // namespace thermomap::drivers::sim
