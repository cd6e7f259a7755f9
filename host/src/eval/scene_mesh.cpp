#include "scene_mesh.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/ply.hpp"

namespace thermomap::host {
namespace {

std::uint64_t cellKey(int x, int y, int z) {
  return (std::uint64_t(std::uint32_t(x) & 0x1fffff) << 42) | (std::uint64_t(std::uint32_t(y) & 0x1fffff) << 21) |
         (std::uint64_t(std::uint32_t(z) & 0x1fffff));
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5), as
// barycentric weights.
Eigen::Vector3d closestBarycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

}  // namespace

SceneMesh readSceneMesh(const std::filesystem::path& path) {
  const ply::Reader reader(path);
  const ply::Header& h = reader.header();
  if (h.format != ply::Format::BinaryLittleEndian) throw reader.error("not a binary little-endian PLY");
  const ply::Element* face = h.find("face");
  const ply::Property* list = nullptr;
  for (std::size_t p = 0; face && !list && p < face->properties.size(); ++p)
    if (face->properties[p].isList()) list = &face->properties[p];
  if (!list || list->listLength != ply::Type::UInt8 ||
      (list->type != ply::Type::Int32 && list->type != ply::Type::UInt32))
    throw reader.error("faces must be 'list uchar int vertex_indices'");
  const ply::Element* vertex = h.find("vertex");
  for (const char* need : {"x", "y", "z", "temperature", "apparent_temperature", "seen_red", "seen_green", "seen_blue"})
    if (!vertex || !vertex->find(need))
      throw reader.error(std::string("vertex property ") + need + " missing (not a thermomap scene.ply?)");
  const ply::Table t = reader.read();
  const auto column = [&](const char* name) -> const std::vector<double>& { return t.find("vertex", name)->values; };
  const auto &x = column("x"), &y = column("y"), &z = column("z"), &apparent = column("apparent_temperature");
  const auto& surface = column("temperature");
  const auto &red = column("seen_red"), &green = column("seen_green"), &blue = column("seen_blue");
  SceneMesh m;
  m.vertex.resize(vertex->count);
  m.surface.resize(vertex->count);
  m.apparent.resize(vertex->count);
  m.seen.resize(vertex->count);
  for (std::size_t i = 0; i < vertex->count; ++i) {
    m.vertex[i] = Eigen::Vector3d(x[i], y[i], z[i]);
    m.surface[i] = static_cast<float>(surface[i]);
    m.apparent[i] = static_cast<float>(apparent[i]);
    m.seen[i] = Eigen::Vector3d(red[i], green[i], blue[i]);
  }
  const ply::Column& indices = *t.find("face", list->name);
  m.triangles.resize(face->count);
  for (std::size_t i = 0; i < face->count; ++i) {
    const auto tri = indices.list(i);
    if (tri.size() != 3) throw reader.error("face " + std::to_string(i) + " is not a triangle");
    for (std::size_t c = 0; c < 3; ++c) {
      if (tri[c] < 0 || tri[c] >= double(vertex->count))
        throw reader.error("face " + std::to_string(i) + " indexes past the vertices");
      m.triangles[i][c] = static_cast<int>(tri[c]);
    }
  }
  return m;
}

MeshIndex::MeshIndex(const SceneMesh& mesh, double cell) : mesh_(mesh), cell_(cell) {
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    Eigen::Vector3d lo = mesh.vertex[std::size_t(mesh.triangles[t][0])], hi = lo;
    for (int c = 1; c < 3; ++c) {
      lo = lo.cwiseMin(mesh.vertex[std::size_t(mesh.triangles[t][std::size_t(c)])]);
      hi = hi.cwiseMax(mesh.vertex[std::size_t(mesh.triangles[t][std::size_t(c)])]);
    }
    for (int z = int(std::floor(lo.z() / cell)); z <= int(std::floor(hi.z() / cell)); ++z)
      for (int y = int(std::floor(lo.y() / cell)); y <= int(std::floor(hi.y() / cell)); ++y)
        for (int x = int(std::floor(lo.x() / cell)); x <= int(std::floor(hi.x() / cell)); ++x)
          grid_[cellKey(x, y, z)].push_back(int(t));
  }
}

std::optional<SurfaceHit> MeshIndex::nearest(const Eigen::Vector3d& p, double maxDistance) const {
  const int r = int(std::ceil(maxDistance / cell_));
  const int cx = int(std::floor(p.x() / cell_)), cy = int(std::floor(p.y() / cell_)), cz = int(std::floor(p.z() / cell_));
  SurfaceHit best;
  best.distance = maxDistance;
  for (int z = cz - r; z <= cz + r; ++z)
    for (int y = cy - r; y <= cy + r; ++y)
      for (int x = cx - r; x <= cx + r; ++x) {
        const auto it = grid_.find(cellKey(x, y, z));
        if (it == grid_.end()) continue;
        for (int t : it->second) {
          const auto& tri = mesh_.triangles[std::size_t(t)];
          const Eigen::Vector3d& a = mesh_.vertex[std::size_t(tri[0])];
          const Eigen::Vector3d& b = mesh_.vertex[std::size_t(tri[1])];
          const Eigen::Vector3d& c = mesh_.vertex[std::size_t(tri[2])];
          const Eigen::Vector3d w = closestBarycentric(p, a, b, c);
          const double d = (w.x() * a + w.y() * b + w.z() * c - p).norm();
          if (d < best.distance || (best.triangle < 0 && d <= maxDistance)) {
            best.distance = d;
            best.triangle = t;
            best.barycentric = w;
          }
        }
      }
  if (best.triangle < 0) return std::nullopt;
  return best;
}

}  // namespace thermomap::host
