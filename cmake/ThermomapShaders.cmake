# Compiles GLSL compute shaders to SPIR-V (Vulkan 1.2) at build time and embeds the words into a
# static library with a name -> SPIR-V registry. A shader error fails the build; glslangValidator
# prints the file and line. Dependencies on #included .glsl files come from glslang's depfile.
function(thermomap_add_shader_library target)
  cmake_parse_arguments(ARG "" "INCLUDE_DIR" "SHADERS" ${ARGN})
  set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
  file(MAKE_DIRECTORY ${gen_dir})
  set(sources)
  set(names)
  foreach(shader ${ARG_SHADERS})
    get_filename_component(name ${shader} NAME_WE)
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/${shader})
    set(spv ${gen_dir}/${name}.spv)
    set(cpp ${gen_dir}/${name}.spv.cpp)
    add_custom_command(
      OUTPUT ${spv}
      COMMAND ${GLSLANG_VALIDATOR} --target-env vulkan1.2 -I${ARG_INCLUDE_DIR}
              --depfile ${spv}.d -o ${spv} ${src}
      DEPENDS ${src}
      DEPFILE ${spv}.d
      COMMENT "glslang ${shader}"
      VERBATIM)
    add_custom_command(
      OUTPUT ${cpp}
      COMMAND ${CMAKE_COMMAND} -DSPV=${spv} -DOUT=${cpp} -DNAME=${name}
              -P ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
      DEPENDS ${spv} ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
      COMMENT "embed ${name}.spv"
      VERBATIM)
    list(APPEND sources ${cpp})
    list(APPEND names ${name})
  endforeach()

  set(registry ${gen_dir}/shader_registry.cpp)
  set(decls "")
  set(entries "")
  foreach(name ${names})
    string(APPEND decls "extern const std::uint32_t ${name}_spv[];\nextern const std::size_t ${name}_spv_words;\n")
    string(APPEND entries "    {\"${name}\", {${name}_spv, ${name}_spv_words}},\n")
  endforeach()
  configure_file(${PROJECT_SOURCE_DIR}/cmake/shader_registry.cpp.in ${registry} @ONLY)

  add_library(${target} STATIC ${sources} ${registry})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  thermomap_target_defaults(${target})
endfunction()
