# Compiles GLSL compute shaders to SPIR-V (Vulkan 1.2) at build time and embeds the words into a
# static library, each beside the interface spirv-cross reflects from them (binding -> descriptor
# type and qualifiers, push-constant block size, work-group size; cmake/spirv_reflection.cmake).
# A shader error fails the build; glslangValidator prints the file and line. Dependencies on
# #included .glsl files come from glslang's depfile.
#
#   thermomap_add_shader_library(<target> FUNCTION <name> INCLUDE_DIR <dir> SHADERS <file.comp>...)
#
# defines `const shaders::Library& shaders::<name>()` (declare it beside shaders/embedded.hpp's
# types): the library's table, which gpu::Kernel searches once the library is registered with the
# Context (the product's own, embedded(), always is). A plain function, not a static registrar,
# so that a static library's object file is linked because it is called, never dropped.
find_program(SPIRV_CROSS spirv-cross)
if(NOT SPIRV_CROSS)
  message(FATAL_ERROR "spirv-cross not found (Debian package spirv-cross; scripts/setup.sh installs it)")
endif()

function(thermomap_add_shader_library target)
  cmake_parse_arguments(ARG "" "FUNCTION;INCLUDE_DIR" "SHADERS" ${ARGN})
  if(NOT ARG_FUNCTION)
    message(FATAL_ERROR "thermomap_add_shader_library(${target}): FUNCTION <name> is required")
  endif()
  set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/${target})
  file(MAKE_DIRECTORY ${gen_dir})
  set(reflection_scripts ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
                         ${PROJECT_SOURCE_DIR}/cmake/spirv_reflection.cmake)
  set(sources)
  set(names)
  foreach(shader ${ARG_SHADERS})
    get_filename_component(name ${shader} NAME_WE)
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/${shader})
    set(spv ${gen_dir}/${name}.spv)
    set(json ${gen_dir}/${name}.json)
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
      OUTPUT ${json}
      COMMAND ${SPIRV_CROSS} ${spv} --reflect --output ${json}
      DEPENDS ${spv}
      COMMENT "spirv-cross --reflect ${name}.spv"
      VERBATIM)
    add_custom_command(
      OUTPUT ${cpp}
      COMMAND ${CMAKE_COMMAND} -DSPV=${spv} -DJSON=${json} -DOUT=${cpp} -DNAME=${name} -DSOURCE=${src}
              -P ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
      DEPENDS ${spv} ${json} ${reflection_scripts}
      COMMENT "embed ${name}.spv"
      VERBATIM)
    list(APPEND sources ${cpp})
    list(APPEND names ${name})
  endforeach()

  set(registry ${gen_dir}/shader_registry.cpp)
  set(function ${ARG_FUNCTION})
  set(decls "")
  set(entries "")
  foreach(name ${names})
    string(APPEND decls "extern const Shader ${name}_shader;\n")
    string(APPEND entries "    &${name}_shader,\n")
  endforeach()
  configure_file(${PROJECT_SOURCE_DIR}/cmake/shader_registry.cpp.in ${registry} @ONLY)

  add_library(${target} STATIC ${sources} ${registry})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/shaders/include)
  thermomap_target_defaults(${target})
endfunction()
