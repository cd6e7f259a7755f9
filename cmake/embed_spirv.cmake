# Script mode: turns a SPIR-V binary (SPV) into a C++ source defining NAME_spv[] (OUT).
file(READ ${SPV} hex HEX)
string(LENGTH "${hex}" len)
math(EXPR rem "${len} % 8")
if(len EQUAL 0 OR NOT rem EQUAL 0)
  message(FATAL_ERROR "${SPV}: not a SPIR-V binary (${len} hex digits)")
endif()
# SPIR-V words are little-endian on disk: reverse each 4-byte group into a 0x... literal.
string(REGEX REPLACE "(..)(..)(..)(..)" "0x\\4\\3\\2\\1u," words "${hex}")
math(EXPR count "${len} / 8")
file(WRITE ${OUT}.tmp
"// Generated from ${SPV}; do not edit.\n#include <cstddef>\n#include <cstdint>\nnamespace thermomap::shaders {\n"
"extern const std::uint32_t ${NAME}_spv[];\nextern const std::size_t ${NAME}_spv_words;\n"
"const std::uint32_t ${NAME}_spv[] = {${words}};\nconst std::size_t ${NAME}_spv_words = ${count};\n}\n")
file(RENAME ${OUT}.tmp ${OUT})
