#include "sim/scene_yaml_fields.hpp"

#include <cmath>
#include <sstream>

#include "core/yaml_section.hpp"

namespace thermomap::drivers::sim {
namespace {

void require(Section& s, const std::string& key) {
  if (!s.has(key)) s.fail(s.field(key), "is required");
}

}  // namespace

int readMaterial(Section& s, const SceneMaterials& materials) {
  require(s, "material");
  std::string name;
  s.read("material", name);
  const auto it = materials.find(name);
  if (it == materials.end()) s.fail(s.field("material"), "unknown material '" + name + "'");
  return it->second;
}

Eigen::Vector3d readPoint(Section& s, const std::string& key, const std::optional<Eigen::Vector3d>& fallback) {
  if (!fallback) require(s, key);
  const Eigen::Vector3d v = s.readVector3(key, fallback.value_or(Eigen::Vector3d::Zero()));
  if (!v.allFinite()) s.fail(s.field(key), "must be finite");
  return v;
}

Eigen::Vector3d readUnitVector(Section& s, const std::string& key) {
  const Eigen::Vector3d v = readPoint(s, key);
  if (std::abs(v.norm() - 1) > 1e-6) {
    std::ostringstream length;
    length << v.norm();
    s.fail(s.field(key), "must be a unit vector (its length is " + length.str() + ")");
  }
  return v.normalized();
}

double readNumber(Section& s, const std::string& key, const std::optional<double>& fallback) {
  if (!fallback) require(s, key);
  double value = fallback.value_or(0.0);
  s.read(key, value);
  if (!std::isfinite(value)) s.fail(s.field(key), "must be finite");
  return value;
}

double readPositive(Section& s, const std::string& key, const std::optional<double>& fallback) {
  const double value = readNumber(s, key, fallback);
  if (!(value > 0)) s.fail(s.field(key), "must be positive");
  return value;
}

}  // namespace thermomap::drivers::sim
