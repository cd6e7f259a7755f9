# Script mode (ctest "layering"): the floors of docs/architecture.md, checked two ways.
#
# 1. Includes: every #include "wing/..." in a wing's files names that wing or a floor below it.
#    The build already fails on most violations because each library exposes only its own
#    include/; this also catches relative paths and header-only reaches.
# 2. Sources: no CMakeLists.txt compiles another wing's files (a path into another wing's src/
#    in a source list), and no wing reaches into another's private src/ folder. The libFuzzer
#    targets are the one exception: clang compiles their own instrumented copy of the decoders.
#
# A wing is a folder with its own library; host/cli (the command-line program) sits on host.
cmake_policy(SET CMP0057 NEW)
set(wings core shaders gpu estimator drivers host cli)
set(folder_core core)
set(folder_shaders shaders)
set(folder_gpu gpu)
set(folder_estimator estimator)
set(folder_drivers drivers)
set(folder_host host)
set(folder_cli host/cli)
set(allowed_core core)
set(allowed_shaders shaders)
set(allowed_gpu gpu core shaders)
set(allowed_estimator estimator core)
set(allowed_drivers drivers core)
set(allowed_host host gpu estimator drivers core)
set(allowed_cli cli host gpu estimator drivers core)
set(failures "")

# The files of a wing: its folder less the folders of the wings nested in it (host/cli in host).
function(wing_files wing out)
  file(GLOB_RECURSE files ${ROOT}/${folder_${wing}}/*.hpp ${ROOT}/${folder_${wing}}/*.cpp
       ${ROOT}/${folder_${wing}}/*.h ${ROOT}/${folder_${wing}}/CMakeLists.txt)
  foreach(other ${wings})
    if(NOT other STREQUAL wing AND folder_${other} MATCHES "^${folder_${wing}}/")
      list(FILTER files EXCLUDE REGEX "^${ROOT}/${folder_${other}}/")
    endif()
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()

foreach(wing ${wings})
  wing_files(${wing} files)
  foreach(f ${files})
    if(f MATCHES "CMakeLists.txt$")
      continue()
    endif()
    file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
    foreach(line ${lines})
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*" "\\1" inc "${line}")
      if(inc MATCHES "\\.\\./")
        string(APPEND failures "\n  ${f}: relative include \"${inc}\"")
        continue()
      endif()
      string(REGEX MATCH "^[a-z]+/" top "${inc}")
      string(REPLACE "/" "" top "${top}")
      if(top STREQUAL "" OR NOT top IN_LIST wings)
        continue()  # a file of the same folder ("context_impl.hpp") or a third-party header
      endif()
      if(NOT top IN_LIST allowed_${wing})
        string(APPEND failures "\n  ${f}: ${wing}/ may not include \"${inc}\"")
      endif()
    endforeach()
  endforeach()
endforeach()

# Sources: a CMakeLists.txt names files of its own folder only; a path into another wing's folder
# (written from the project root) is another library's file compiled twice.
file(GLOB_RECURSE cmake_lists ${ROOT}/CMakeLists.txt ${ROOT}/*/CMakeLists.txt)
list(FILTER cmake_lists EXCLUDE REGEX "^${ROOT}/(build[^/]*|fuzz)/")
foreach(f ${cmake_lists})
  # Tests and benchmarks stand above every wing and may include a wing's internals to test them;
  # a wing may not reach into another's.
  set(in_wing FALSE)
  foreach(wing ${wings})
    if(f MATCHES "^${ROOT}/${folder_${wing}}/")
      set(in_wing TRUE)
    endif()
  endforeach()
  file(STRINGS ${f} lines)
  foreach(line ${lines})
    string(REGEX REPLACE "#.*" "" line "${line}")
    foreach(wing ${wings})
      set(dir ${folder_${wing}})
      if(f MATCHES "^${ROOT}/${dir}/" AND NOT wing STREQUAL "host")
        continue()  # the wing's own CMakeLists.txt
      endif()
      if(f MATCHES "^${ROOT}/host/CMakeLists.txt$" AND wing STREQUAL "host")
        continue()
      endif()
      if(line MATCHES "PROJECT_SOURCE_DIR}/${dir}/src/[^ )]*\\.(cpp|c)")
        string(APPEND failures "\n  ${f}: compiles a file of ${dir}/src/ (${line})")
      elseif(in_wing AND line MATCHES "PROJECT_SOURCE_DIR}/${dir}/src[ )/]")
        string(APPEND failures "\n  ${f}: reaches into ${dir}/src/ (${line})")
      endif()
    endforeach()
  endforeach()
endforeach()

if(failures)
  message(FATAL_ERROR "layering violations:${failures}")
endif()
message(STATUS "layering: every include and every source list respects the floors")
