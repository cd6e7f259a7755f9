#include "ply_vertices.hpp"

#include <algorithm>
#include <utility>

#include "cloud_readers.hpp"
#include "core/ply.hpp"

namespace thermomap::host {

PlyVertices readPlyVertices(const std::filesystem::path& path) {
  const ply::Reader reader(path);
  const ply::Header& h = reader.header();
  if (h.elements.empty() || h.elements[0].name != "vertex") throw reader.error("the first element must be 'vertex'");
  const ply::Element& v = h.elements[0];
  if (std::any_of(v.properties.begin(), v.properties.end(), [](const ply::Property& p) { return p.isList(); }))
    throw reader.error("list properties in 'vertex' are not supported");
  if (!v.find("x") || !v.find("y") || !v.find("z")) throw reader.error("vertex has no x y z");
  ply::Table table = reader.read(1);
  PlyVertices out;
  out.count = v.count;
  for (std::size_t p = 0; p < v.properties.size(); ++p)
    out.columns[v.properties[p].name] = std::move(table.columns[0][p].values);
  return out;
}

std::vector<glm::vec4> readPlyCloud(const std::filesystem::path& path) {
  const PlyVertices v = readPlyVertices(path);
  std::vector<glm::vec4> out(v.count);
  const auto* x = v.find("x");
  const auto* y = v.find("y");
  const auto* z = v.find("z");
  const auto* in = v.find("intensity");
  for (std::size_t i = 0; i < v.count; ++i)
    out[i] = {float((*x)[i]), float((*y)[i]), float((*z)[i]), in ? float((*in)[i]) : 0.0f};
  return out;
}

}  // namespace thermomap::host
