#include "scene_mesh.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace thermomap::host {
namespace {

std::uint64_t cellKey(int x, int y, int z) {
  return (std::uint64_t(std::uint32_t(x) & 0x1fffff) << 42) | (std::uint64_t(std::uint32_t(y) & 0x1fffff) << 21) |
         (std::uint64_t(std::uint32_t(z) & 0x1fffff));
}

int typeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the scene mesh");
  const auto bad = [&](const std::string& why) { return InputError(path.string() + ": " + why); };
  std::string line;
  std::size_t vertices = 0, faces = 0;
  std::vector<std::pair<std::string, int>> props;  // vertex properties: name, size
  std::string element;
  bool binary = false, faceListOk = false;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (word == "format") {
      std::string f;
      s >> f;
      binary = f == "binary_little_endian";
    } else if (word == "element") {
      std::size_t n = 0;
      s >> element >> n;
      (element == "vertex" ? vertices : faces) = n;
    } else if (word == "property" && element == "vertex") {
      std::string type, name;
      s >> type >> name;
      props.emplace_back(name, typeSize(type));
    } else if (word == "property" && element == "face") {
      std::string list, count, index;
      s >> list >> count >> index;
      faceListOk = list == "list" && count == "uchar" && (index == "int" || index == "uint");
    } else if (word == "end_header") {
      break;
    }
  }
  if (!binary) throw bad("not a binary little-endian PLY");
  if (!faceListOk) throw bad("faces must be 'list uchar int vertex_indices'");
  std::size_t stride = 0;
  std::unordered_map<std::string, std::size_t> offset;
  for (const auto& [name, size] : props) {
    if (size == 0) throw bad("vertex property " + name + " has an unknown type");
    offset[name] = stride;
    stride += std::size_t(size);
  }
  for (const char* need : {"x", "y", "z", "apparent_temperature", "seen_red", "seen_green", "seen_blue"})
    if (!offset.count(need)) throw bad(std::string("vertex property ") + need + " missing (not a thermomap scene.ply?)");
  std::vector<char> raw(vertices * stride);
  in.read(raw.data(), std::streamsize(raw.size()));
  if (!in) throw bad("truncated vertex data");
  SceneMesh m;
  m.vertex.resize(vertices);
  m.apparent.resize(vertices);
  m.seen.resize(vertices);
  for (std::size_t i = 0; i < vertices; ++i) {
    const char* v = raw.data() + i * stride;
    float f[4];
    std::memcpy(&f[0], v + offset["x"], 4);
    std::memcpy(&f[1], v + offset["y"], 4);
    std::memcpy(&f[2], v + offset["z"], 4);
    std::memcpy(&f[3], v + offset["apparent_temperature"], 4);
    m.vertex[i] = Eigen::Vector3d(f[0], f[1], f[2]);
    m.apparent[i] = f[3];
    m.seen[i] = Eigen::Vector3d(std::uint8_t(v[offset["seen_red"]]), std::uint8_t(v[offset["seen_green"]]),
                                std::uint8_t(v[offset["seen_blue"]]));
  }
  m.triangles.resize(faces);
  for (std::size_t i = 0; i < faces; ++i) {
    unsigned char n = 0;
    in.read(reinterpret_cast<char*>(&n), 1);
    std::int32_t idx[3];
    if (n != 3) throw bad("face " + std::to_string(i) + " is not a triangle");
    in.read(reinterpret_cast<char*>(idx), 12);
    if (!in) throw bad("truncated face data");
    for (int c = 0; c < 3; ++c) {
      if (idx[c] < 0 || std::size_t(idx[c]) >= vertices) throw bad("face " + std::to_string(i) + " indexes past the vertices");
      m.triangles[i][std::size_t(c)] = idx[c];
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
