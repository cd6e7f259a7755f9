cmake_minimum_required(VERSION 3.25)
project(thermomap VERSION 0.1.0 LANGUAGES CXX)

# Layered build: one library per wing, linked in the order of docs/architecture.md (core -> gpu |
# estimator | drivers -> host -> cli). Each library exposes only its own include/ folder, so an
# include that climbs the wrong way does not find its header and fails to build.

option(THERMOMAP_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(THERMOMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(THERMOMAP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(THERMOMAP_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ThermomapTargets)
include(ThermomapShaders)

find_package(Vulkan REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOPLY)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

add_subdirectory(core)
add_subdirectory(shaders)
add_subdirectory(gpu)
add_subdirectory(estimator)
add_subdirectory(drivers)
add_subdirectory(host)
add_subdirectory(examples)

# Real recorded data sets for the tests (../shared/data beside the checkout).
set(THERMOMAP_SHARED_DATA "" CACHE PATH "Folder of the real recorded data sets (shared/data)")
if(NOT THERMOMAP_SHARED_DATA)
  foreach(candidate ${PROJECT_SOURCE_DIR}/../shared/data /work/shared/data)
    if(EXISTS ${candidate}/README.md)
      get_filename_component(THERMOMAP_SHARED_DATA ${candidate} ABSOLUTE)
      break()
    endif()
  endforeach()
endif()
if(THERMOMAP_BUILD_TESTS AND NOT EXISTS "${THERMOMAP_SHARED_DATA}")
  message(WARNING "real data sets (shared/data) not found: the tests on real data will be skipped")
endif()

# CPU reference implementations: the tests compare against them, the benchmarks race them.
if(THERMOMAP_BUILD_TESTS OR THERMOMAP_BUILD_BENCHMARKS)
  add_subdirectory(tests/reference)
endif()

if(THERMOMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(THERMOMAP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# libFuzzer targets of the packet and PointCloud2 decoders (after enable_testing: they register tests).
add_subdirectory(fuzz)
