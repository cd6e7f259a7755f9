find_package(GTest REQUIRED)
include(GoogleTest)

# Tests run on Mesa's lavapipe (a CPU Vulkan driver), so they pass on machines without a GPU,
# with the validation layer on.
file(GLOB THERMOMAP_LAVAPIPE_ICD /usr/share/vulkan/icd.d/lvp_icd.*.json)
if(NOT THERMOMAP_LAVAPIPE_ICD)
  message(FATAL_ERROR "lavapipe ICD not found under /usr/share/vulkan/icd.d (install mesa-vulkan-drivers)")
endif()
list(GET THERMOMAP_LAVAPIPE_ICD 0 THERMOMAP_LAVAPIPE_ICD)
add_library(thermomap_test_main STATIC support/test_main.cpp)
target_link_libraries(thermomap_test_main PUBLIC GTest::gtest)
target_compile_definitions(thermomap_test_main PRIVATE THERMOMAP_LAVAPIPE_ICD="${THERMOMAP_LAVAPIPE_ICD}")
thermomap_target_defaults(thermomap_test_main)

function(thermomap_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} thermomap_test_main GTest::gtest)
  thermomap_target_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

thermomap_add_test(test_core SOURCES core/test_camera_model.cpp core/test_image.cpp LIBS thermomap_core thermomap_reference)
thermomap_add_test(test_gpu_runtime
  SOURCES gpu/test_context.cpp gpu/test_buffer.cpp gpu/test_stream.cpp
  LIBS thermomap_gpu thermomap_shaders Vulkan::Vulkan)
# One test reaches into the runtime's internals to provoke a validation error on purpose.
target_include_directories(test_gpu_runtime PRIVATE ${PROJECT_SOURCE_DIR}/gpu/src)
thermomap_add_test(test_gpu_kernels
  SOURCES gpu/test_depth_projector.cpp gpu/test_image_stats.cpp
  LIBS thermomap_gpu thermomap_reference)
thermomap_add_test(test_fusion SOURCES gpu/test_thermal_fusion.cpp LIBS thermomap_host thermomap_reference)
target_compile_definitions(test_fusion PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
thermomap_add_test(test_estimator SOURCES estimator/test_intrinsics.cpp LIBS thermomap_estimator ${OpenCV_LIBS})
target_include_directories(test_estimator SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_estimator PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
thermomap_add_test(test_cli SOURCES host/test_cli.cpp host/test_fuse_cli.cpp host/test_calibrate_cli.cpp
  LIBS thermomap_core ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(test_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                                            THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
add_dependencies(test_cli thermomap)

# The layer rules of docs/DESIGN: each wing includes only its own headers and those below it.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                               -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)

thermomap_add_test(test_voxel_map SOURCES gpu/test_voxel_map.cpp LIBS thermomap_gpu thermomap_reference)
thermomap_add_test(test_renderer SOURCES gpu/test_renderer.cpp LIBS thermomap_gpu thermomap_reference)

# The simulated rig (issue 3): rig YAML, noise-free geometry and camera truth, the recorded bag
# read back by Debian's python3-rosbag.
find_package(nlohmann_json 3 REQUIRED)
thermomap_add_test(test_drivers
  SOURCES drivers/test_rig_yaml.cpp drivers/test_sim_geometry.cpp drivers/test_sim_cameras.cpp
          drivers/test_sim_recording.cpp drivers/test_scene_yaml.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_drivers PRIVATE THERMOMAP_BAG_SUMMARY="${CMAKE_CURRENT_SOURCE_DIR}/drivers/bag_summary.py")
# PCL's own CMake config re-finds all of VTK (rendering, X11, GLEW) and breaks the configure, so
# its PCD reader is found by hand: headers and libpcl_io / libpcl_common only.
find_path(THERMOMAP_PCL_INCLUDE pcl/io/pcd_io.h PATH_SUFFIXES pcl-1.14 pcl-1.13 pcl-1.12 pcl-1.11)
find_library(THERMOMAP_PCL_IO pcl_io)
find_library(THERMOMAP_PCL_COMMON pcl_common)
if(THERMOMAP_PCL_INCLUDE AND THERMOMAP_PCL_IO AND THERMOMAP_PCL_COMMON)
  thermomap_add_test(test_export SOURCES host/test_export.cpp
                     LIBS thermomap_host ${THERMOMAP_PCL_IO} ${THERMOMAP_PCL_COMMON} ${VTK_LIBRARIES})
  target_include_directories(test_export SYSTEM PRIVATE ${THERMOMAP_PCL_INCLUDE})
  target_compile_definitions(test_export PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
else()
  message(WARNING "PCL not found (libpcl-dev): test_export is not built")
endif()
thermomap_add_test(test_colourise SOURCES host/test_colourise.cpp LIBS thermomap_host thermomap_reference)
target_compile_definitions(test_colourise PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}"
                                                  THERMOMAP_EXE="$<TARGET_FILE:thermomap>")
add_dependencies(test_colourise thermomap)
thermomap_add_test(test_snapshot SOURCES host/test_snapshot.cpp LIBS thermomap_host)
thermomap_add_test(test_simulate_cli SOURCES drivers/test_simulate_cli.cpp LIBS thermomap_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_simulate_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                          THERMOMAP_BAG_SUMMARY="${CMAKE_CURRENT_SOURCE_DIR}/drivers/bag_summary.py")
add_dependencies(test_simulate_cli thermomap)

# A shader error fails the build and names the file and line.
add_test(NAME shader_errors COMMAND ${CMAKE_COMMAND} -DGLSLANG=${GLSLANG_VALIDATOR}
                                    -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/shaders
                                    -DSHADER=${CMAKE_CURRENT_SOURCE_DIR}/data/broken_shader.comp
                                    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/broken_shader.spv
                                    -P ${PROJECT_SOURCE_DIR}/cmake/check_shader_error.cmake)
