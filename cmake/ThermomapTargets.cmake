# Compiler settings every thermomap target shares: warnings, optional -Werror, sanitizers.
set(THERMOMAP_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wdouble-promotion)

function(thermomap_target_defaults target)
  target_compile_options(${target} PRIVATE ${THERMOMAP_WARNINGS})
  if(THERMOMAP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(THERMOMAP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# A wing's library: sources in <wing>/src, public headers in <wing>/include/<wing>/.
function(thermomap_add_library target)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${target} STATIC ${ARG_SOURCES})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  thermomap_target_defaults(${target})
endfunction()
