#pragma once
// SPIR-V of every compute shader in shaders/, compiled at build time and embedded here.
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace thermomap::shaders {

// SPIR-V words of the shader named like its file without extension ("project_depth_int64").
std::optional<std::span<const std::uint32_t>> find(std::string_view name);
std::vector<std::string_view> names();

}  // namespace thermomap::shaders
