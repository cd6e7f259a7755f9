#pragma once
// Internal: the vertex element of a PLY file as named columns, for the cloud and map readers
// (core/ply.hpp reads it). The first element must be `vertex`, with scalar properties only and
// x y z among them; later elements are ignored. InputError naming the file and the problem.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace thermomap::host {

struct PlyVertices {
  std::size_t count = 0;
  std::map<std::string, std::vector<double>> columns;
  const std::vector<double>* find(const std::string& name) const {
    auto it = columns.find(name);
    return it == columns.end() ? nullptr : &it->second;
  }
};

PlyVertices readPlyVertices(const std::filesystem::path& path);

}  // namespace thermomap::host
