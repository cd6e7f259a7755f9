#pragma once
// Compute shaders compiled to SPIR-V at build time and embedded in the binary, each with the
// interface spirv-cross reflects from its SPIR-V (cmake/ThermomapShaders.cmake). A shader library
// is one call of thermomap_add_shader_library; its function returns its table. The product's
// shaders (shaders/*.comp) are embedded(); tests add libraries of their own.
#include <cstdint>
#include <span>
#include <string_view>

namespace thermomap::shaders {

// The descriptor types gpu::Kernel binds; the build fails on a shader that declares another.
enum class Descriptor : std::uint8_t { StorageBuffer, UniformTexelBuffer };

// One binding of descriptor set 0 (the only set gpu::Kernel binds; the build fails on another).
// readOnly / writeOnly are the declaration's GLSL qualifiers (SPIR-V NonWritable / NonReadable),
// not what the code does; a uniform texel buffer is read-only by its type.
struct Binding {
  std::uint32_t binding;
  Descriptor descriptor;
  bool readOnly;
  bool writeOnly;
};

struct Shader {
  std::string_view name;                 // the file name without extension ("voxel_merge_32")
  std::span<const std::uint32_t> words;  // SPIR-V
  std::span<const Binding> bindings;     // ascending binding numbers
  // End of the push-constant block's last member, the bytes the shader may read (0: no block),
  // and the block's std430 alignment, up to which a host mirror of it may pad its size.
  std::uint32_t pushConstantBytes;
  std::uint32_t pushConstantAlignment;
  // local_size_x when the shader fixes it; 0 when it is specialization constant 0 (local_size_x_id
  // = 0), which gpu::Kernel sets. The build fails on another specialization constant.
  std::uint32_t localSize;
};

struct Library {
  std::span<const Shader* const> shaders;
};

inline const Shader* find(const Library& library, std::string_view name) {
  for (const Shader* s : library.shaders)
    if (s->name == name) return s;
  return nullptr;
}

// The product's shaders: every compute shader in shaders/.
const Library& embedded();

}  // namespace thermomap::shaders
