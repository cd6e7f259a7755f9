#pragma once
// The scene YAML's shared field readers and its primitive lists (scene_yaml.cpp reads the rest).
// Every reader fails with an InputError naming the source and the field.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "drivers/sim/scenes.hpp"

namespace thermomap {
class Section;
}

namespace thermomap::drivers::sim {

using SceneMaterials = std::map<std::string, int>;  // scene material index by name

// `material`: required, a name in `materials`.
int readMaterial(Section& s, const SceneMaterials& materials);
// [x, y, z] of finite numbers; required where no fallback is given.
Eigen::Vector3d readPoint(Section& s, const std::string& key, const std::optional<Eigen::Vector3d>& fallback = std::nullopt);
// A required direction of unit length (within 1e-6), returned normalised.
Eigen::Vector3d readUnitVector(Section& s, const std::string& key);
// A finite number; required where no fallback is given.
double readNumber(Section& s, const std::string& key, const std::optional<double>& fallback = std::nullopt);
// A number > 0; required where no fallback is given.
double readPositive(Section& s, const std::string& key, const std::optional<double>& fallback = std::nullopt);

// boxes, cylinders, planes, prisms and meshes (mesh files relative to `folder`), in that order.
void readPrimitives(Section& top, const SceneMaterials& materials, SceneSetup& setup, const std::filesystem::path& folder);

}  // namespace thermomap::drivers::sim
