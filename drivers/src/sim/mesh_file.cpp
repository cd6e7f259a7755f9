#include "sim/mesh_file.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/ply.hpp"

namespace thermomap::drivers::sim {
namespace {

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Splits one polygon (vertex indices as the file gives them) into a triangle fan, checking
// every index against the vertex count. `where` names the face in errors, which give indices as
// the file counts them (from `base`).
void addPolygon(MeshData& mesh, const std::vector<double>& polygon, const std::string& where, int base,
                const std::function<InputError(const std::string&)>& bad) {
  if (polygon.size() < 3) throw bad(where + " has " + std::to_string(polygon.size()) + " vertices (at least 3 needed)");
  const std::size_t indexable = std::min<std::size_t>(mesh.vertices.size(), std::numeric_limits<int>::max());
  const double count = static_cast<double>(indexable);
  std::vector<int> ix;
  for (double v : polygon) {
    if (!(v >= 0 && v < count) || v != std::floor(v)) {
      std::ostringstream index;
      index << v + base;
      throw bad(where + " has vertex index " + index.str() + " out of range (" + std::to_string(mesh.vertices.size()) +
                " vertices)");
    }
    ix.push_back(static_cast<int>(v));
  }
  for (std::size_t k = 1; k + 1 < ix.size(); ++k) mesh.triangles.push_back({ix[0], ix[k], ix[k + 1]});
}

MeshData readPly(const std::filesystem::path& path) {
  const ply::Reader reader(path);
  const auto bad = [&](const std::string& why) { return reader.error(why); };
  const ply::Element* vertex = reader.header().find("vertex");
  const ply::Element* face = reader.header().find("face");
  if (!vertex || !face) throw bad("needs a vertex and a face element");
  for (const char* name : {"x", "y", "z"}) {
    const auto p = vertex->find(name);
    if (!p || vertex->properties[*p].isList()) throw bad(std::string("vertex needs a scalar property ") + name);
  }
  std::string indices = "vertex_indices";
  if (!face->find(indices)) indices = "vertex_index";
  const auto p = face->find(indices);
  if (!p || !face->properties[*p].isList()) throw bad("face needs a list property vertex_indices");
  const ply::Table table = reader.read();
  const ply::Column &x = *table.find("vertex", "x"), &y = *table.find("vertex", "y"), &z = *table.find("vertex", "z");
  MeshData mesh;
  mesh.vertices.reserve(vertex->count);
  for (std::size_t i = 0; i < vertex->count; ++i) {
    const Eigen::Vector3d v(x.values[i], y.values[i], z.values[i]);
    if (!v.allFinite()) throw bad("vertex " + std::to_string(i) + " is not finite");
    mesh.vertices.push_back(v);
  }
  const ply::Column& list = *table.find("face", indices);
  for (std::size_t f = 0; f < face->count; ++f) {
    const auto items = list.list(f);
    addPolygon(mesh, std::vector<double>(items.begin(), items.end()), "face " + std::to_string(f), 0, bad);
  }
  return mesh;
}

MeshData readObj(const std::filesystem::path& path) {
  const auto bad = [&](const std::string& why) { return InputError("OBJ '" + path.string() + "': " + why); };
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // fans below, as for PLY, with every index checked
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path.string(), config)) {
    std::string why = reader.Error();
    while (!why.empty() && std::isspace(static_cast<unsigned char>(why.back()))) why.pop_back();
    throw bad(why.empty() ? "cannot be read" : why);
  }
  const auto& v = reader.GetAttrib().vertices;
  MeshData mesh;
  mesh.vertices.reserve(v.size() / 3);
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) {
    const Eigen::Vector3d p(v[i], v[i + 1], v[i + 2]);
    if (!p.allFinite()) throw bad("vertex " + std::to_string(i / 3 + 1) + " is not finite");
    mesh.vertices.push_back(p);
  }
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    std::size_t offset = 0;
    for (std::size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const std::size_t n = shape.mesh.num_face_vertices[f];
      std::vector<double> polygon;
      for (std::size_t k = 0; k < n; ++k) polygon.push_back(shape.mesh.indices[offset + k].vertex_index);
      offset += n;
      addPolygon(mesh, polygon, "shape '" + shape.name + "' face " + std::to_string(f + 1), 1, bad);
    }
  }
  return mesh;
}

}  // namespace

MeshData readMeshFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError("'" + path.string() + "': cannot open mesh file");
  const std::string ext = lowerExtension(path);
  MeshData mesh;
  if (ext == ".ply") mesh = readPly(path);
  else if (ext == ".obj") mesh = readObj(path);
  else throw InputError("'" + path.string() + "': unknown mesh format '" + ext + "' (expected .ply or .obj)");
  if (mesh.triangles.empty()) throw InputError("'" + path.string() + "': mesh has no triangles");
  return mesh;
}

}  // namespace thermomap::drivers::sim
