# Script mode: turns a SPIR-V binary (SPV) and its `spirv-cross --reflect` JSON (JSON) into a C++
# source (OUT) defining the shaders::Shader NAME_shader: the words and the interface gpu::Kernel
# checks its KernelDesc against. SOURCE (the .comp file) names the shader in errors.
cmake_minimum_required(VERSION 3.25)  # script mode: the project's policies (IN_LIST, string(JSON))
include(${CMAKE_CURRENT_LIST_DIR}/spirv_reflection.cmake)

file(READ ${SPV} hex HEX)
string(LENGTH "${hex}" len)
math(EXPR rem "${len} % 8")
if(len EQUAL 0 OR NOT rem EQUAL 0)
  message(FATAL_ERROR "${SPV}: not a SPIR-V binary (${len} hex digits)")
endif()
# SPIR-V words are little-endian on disk: reverse each 4-byte group into a 0x... literal.
string(REGEX REPLACE "(..)(..)(..)(..)" "0x\\4\\3\\2\\1u," words "${hex}")

file(READ ${JSON} reflection)
spv_bindings("${reflection}" bindings)
spv_push_constants("${reflection}" push_bytes push_align)
spv_local_size("${reflection}" local_size)
if(bindings STREQUAL "")
  set(binding_table "")
  set(binding_span "{}")
else()
  set(binding_table "const Binding kBindings[] = {\n${bindings}};\n")
  set(binding_span "kBindings")
endif()

file(WRITE ${OUT}.tmp
"// Generated from ${SPV} and its spirv-cross reflection; do not edit.\n"
"#include \"shaders/embedded.hpp\"\n\nnamespace thermomap::shaders {\nnamespace {\n"
"const std::uint32_t kWords[] = {${words}};\n${binding_table}}  // namespace\n\n"
"extern const Shader ${NAME}_shader;\n"
"constinit const Shader ${NAME}_shader{\"${NAME}\", kWords, ${binding_span},\n"
"    ${push_bytes}, ${push_align}, ${local_size}};\n"
"}  // namespace thermomap::shaders\n")
file(RENAME ${OUT}.tmp ${OUT})
