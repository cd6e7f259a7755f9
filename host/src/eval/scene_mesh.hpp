#pragma once
// The simulator's scene.ply (binary little-endian): vertices with x y z, temperature (the surface's),
// apparent_temperature and seen_red/green/blue, triangles; and the nearest surface point of a query through a uniform grid.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <unordered_map>
#include <vector>

namespace thermomap::host {

struct SceneMesh {
  std::vector<Eigen::Vector3d> vertex;
  std::vector<float> surface;                // degrees C, the true surface temperature
  std::vector<float> apparent;               // degrees C, as a camera with emissivity 1 reads it
  std::vector<Eigen::Vector3d> seen;         // 8-bit levels
  std::vector<std::array<int, 3>> triangles;
};

SceneMesh readSceneMesh(const std::filesystem::path& path);  // InputError naming the file

struct SurfaceHit {
  double distance = 0;
  int triangle = -1;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
};

class MeshIndex {
 public:
  MeshIndex(const SceneMesh& mesh, double cell);
  // The nearest surface point within `maxDistance`; nullopt beyond.
  std::optional<SurfaceHit> nearest(const Eigen::Vector3d& p, double maxDistance) const;

 private:
  const SceneMesh& mesh_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> grid_;
};

}  // namespace thermomap::host
