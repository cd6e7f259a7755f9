# Script mode (ctest "shader_errors"): the shader compiler as the build invokes it must fail on a
# broken shader and name the file and line, so a shader error fails the build with a useful line.
execute_process(
  COMMAND ${GLSLANG} --target-env vulkan1.2 -I${INCLUDE_DIR} -o ${OUT} ${SHADER}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "glslangValidator accepted ${SHADER}")
endif()
get_filename_component(name ${SHADER} NAME)
if(NOT "${out}${err}" MATCHES "${name}:6:")
  message(FATAL_ERROR "the error does not name ${name}:6:\n${out}${err}")
endif()
message(STATUS "shader errors name file and line: ${out}")
