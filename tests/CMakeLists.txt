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
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} thermomap_test_main GTest::gtest)
  thermomap_target_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${ARG_PROPERTIES})
endfunction()

thermomap_add_test(test_core SOURCES core/test_camera_model.cpp core/test_image.cpp core/test_colormap.cpp core/test_atomic_file.cpp core/test_ply.cpp
  core/test_radiometry.cpp LIBS thermomap_core thermomap_reference)
# Kernels only the runtime's tests dispatch: a shader library of their own, not in the product.
thermomap_add_shader_library(thermomap_test_shaders FUNCTION testShaders INCLUDE_DIR ${PROJECT_SOURCE_DIR}/shaders
  SHADERS gpu/shaders/test_fill_index.comp gpu/shaders/test_scale.comp gpu/shaders/test_count_below.comp
          gpu/shaders/test_indirect_fill.comp)
thermomap_add_test(test_gpu_runtime
  SOURCES gpu/test_context.cpp gpu/test_buffer.cpp gpu/test_stream.cpp gpu/test_kernel_reflection.cpp gpu/test_stream_indirect.cpp
  LIBS thermomap_gpu thermomap_shaders thermomap_test_shaders Vulkan::Vulkan)
# One test reaches into the runtime's internals to provoke a validation error on purpose.
target_include_directories(test_gpu_runtime PRIVATE ${PROJECT_SOURCE_DIR}/gpu/src)
thermomap_add_test(test_gpu_kernels
  SOURCES gpu/test_depth_projector.cpp gpu/test_image_stats.cpp gpu/test_thermal_deblur.cpp
  LIBS thermomap_gpu thermomap_reference)
thermomap_add_test(test_fusion SOURCES gpu/test_thermal_fusion.cpp LIBS thermomap_host thermomap_reference)
target_compile_definitions(test_fusion PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
thermomap_add_test(test_estimator SOURCES estimator/test_intrinsics.cpp LIBS thermomap_estimator ${OpenCV_LIBS})
target_include_directories(test_estimator SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_estimator PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
# LiDAR-inertial odometry: the pieces, then whole simulated walks with noise on (the trajectory
# evaluation is core's: these tests need none of the GPU side).
thermomap_add_test(test_lio
  SOURCES estimator/test_lio_pieces.cpp estimator/test_lio_sim.cpp estimator/test_lio_input.cpp estimator/test_lio_gravity.cpp
  LIBS thermomap_lio thermomap_drivers)
thermomap_add_test(test_lio_cli SOURCES estimator/test_lio_cli.cpp
  LIBS thermomap_drivers nlohmann_json::nlohmann_json)
target_compile_definitions(test_lio_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>")
add_dependencies(test_lio_cli thermomap)
thermomap_add_test(test_cli SOURCES host/test_cli.cpp host/test_fuse_cli.cpp host/test_calibrate_cli.cpp
  LIBS thermomap_core ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(test_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                                            THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
add_dependencies(test_cli thermomap)

# The floors of docs/architecture.md: each wing includes only its own headers and those below
# it, and no source list compiles another wing's files.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                               -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)

thermomap_add_test(test_voxel_map SOURCES gpu/test_voxel_map.cpp LIBS thermomap_gpu thermomap_reference)
thermomap_add_test(test_renderer SOURCES gpu/test_renderer.cpp LIBS thermomap_gpu thermomap_reference)

# The simulated rig: rig YAML, noise-free geometry and camera truth, the recorded bag
# read back by Debian's python3-rosbag.
find_package(nlohmann_json 3 REQUIRED)
thermomap_add_test(test_drivers
  SOURCES drivers/test_rig_yaml.cpp drivers/test_sim_geometry.cpp drivers/test_sim_cameras.cpp
          drivers/test_sim_recording.cpp drivers/test_scene_yaml.cpp drivers/test_sim_motion.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_drivers PRIVATE THERMOMAP_BAG_SUMMARY="${CMAKE_CURRENT_SOURCE_DIR}/drivers/bag_summary.py")
# The simulated LiDAR's returns (the model is internal to the simulator): dropout, mixed pixels.
thermomap_add_test(test_lidar_returns SOURCES drivers/test_lidar_returns.cpp LIBS thermomap_drivers thermomap_core)
target_include_directories(test_lidar_returns PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
# The scene's ray caster against closed forms, its surface fields, and the scene YAML's primitives.
thermomap_add_test(test_scene_primitives
  SOURCES drivers/test_scene_primitives.cpp drivers/test_scene_yaml_primitives.cpp
  LIBS thermomap_drivers thermomap_core)
# PCL's own CMake config re-finds all of VTK (rendering, X11, GLEW) and breaks the configure, so
# its PCD and PLY readers are found by hand: headers and libpcl_io / libpcl_io_ply (the PLY
# parser under pcl::PLYReader) / libpcl_common only.
find_path(THERMOMAP_PCL_INCLUDE pcl/io/pcd_io.h PATH_SUFFIXES pcl-1.14 pcl-1.13 pcl-1.12 pcl-1.11)
find_library(THERMOMAP_PCL_IO pcl_io)
find_library(THERMOMAP_PCL_IO_PLY pcl_io_ply)
find_library(THERMOMAP_PCL_COMMON pcl_common)
if(THERMOMAP_PCL_INCLUDE AND THERMOMAP_PCL_IO AND THERMOMAP_PCL_IO_PLY AND THERMOMAP_PCL_COMMON)
  thermomap_add_test(test_export SOURCES host/test_export.cpp
                     LIBS thermomap_host ${THERMOMAP_PCL_IO} ${THERMOMAP_PCL_IO_PLY} ${THERMOMAP_PCL_COMMON}
                          ${VTK_LIBRARIES})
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
thermomap_add_test(test_report SOURCES host/test_report.cpp LIBS thermomap_host)
target_include_directories(test_report PRIVATE ${PROJECT_SOURCE_DIR}/host/src/report)
# The report as a user runs it, checked by tests/report/check_report.py (Python's html.parser,
# headless Chromium, poppler's pdftotext).
thermomap_add_test(test_report_cli SOURCES host/test_report_cli.cpp LIBS nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_compile_definitions(test_report_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                           THERMOMAP_CHECK_REPORT="${CMAKE_CURRENT_SOURCE_DIR}/report/check_report.py")
target_include_directories(test_report_cli PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(test_report_cli thermomap)
# The live viewer's server, checked by @foxglove/ws-protocol (tests/node), Python and Chromium.
thermomap_add_test(test_live_view SOURCES host/test_live_view.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_live_view PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                           THERMOMAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node"
                           THERMOMAP_PNG_READER="${CMAKE_CURRENT_SOURCE_DIR}/report")
add_dependencies(test_live_view thermomap)
thermomap_add_test(test_camera_evidence SOURCES host/test_camera_evidence.cpp LIBS thermomap_host ${OpenCV_LIBS})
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

# Recorded data: ROS1 bags of every common convention, Ouster packets, pcap.
find_package(ZLIB REQUIRED)
thermomap_add_test(test_bag_reader SOURCES drivers/test_bag_reader.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(test_bag_reader PRIVATE THERMOMAP_BAG_DUMP="${CMAKE_CURRENT_SOURCE_DIR}/drivers/bag_dump.py"
                                                   THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
# rosbag2's SQLite3 storage and bag directories: rosbag2's own recordings, the writer and
# salvage, checked against the sqlite3 and zstd tools.
find_package(SQLite3 REQUIRED)
# The tile store: its SQLite rows checked (and damaged) through libsqlite3 directly.
thermomap_add_test(test_tile_store SOURCES host/test_tile_store.cpp LIBS thermomap_host SQLite::SQLite3)
thermomap_add_test(test_store_cli SOURCES host/test_store_cli.cpp LIBS thermomap_host nlohmann_json::nlohmann_json)
target_compile_definitions(test_store_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>")
add_dependencies(test_store_cli thermomap)
thermomap_add_test(test_rosbag2_sqlite
  SOURCES drivers/test_rosbag2_data.cpp drivers/test_rosbag2_errors.cpp drivers/test_sqlite_writer.cpp
          drivers/test_sqlite_salvage.cpp
  LIBS thermomap_drivers thermomap_core yaml-cpp SQLite::SQLite3)
target_include_directories(test_rosbag2_sqlite PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
target_compile_definitions(test_rosbag2_sqlite PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
# ROS1 bags cut short or never closed; the bz2 and lz4 bags are written by python3-rosbag.
thermomap_add_test(test_bag_salvage SOURCES drivers/test_bag_salvage.cpp LIBS thermomap_drivers thermomap_core)
target_compile_definitions(test_bag_salvage PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}"
  THERMOMAP_RECOMPRESS_BAG="${CMAKE_CURRENT_SOURCE_DIR}/drivers/recompress_bag.py")
thermomap_add_test(test_ouster SOURCES drivers/test_ouster.cpp LIBS thermomap_drivers thermomap_core)
target_compile_definitions(test_ouster PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
thermomap_add_test(test_ouster_convert SOURCES drivers/test_ouster_convert.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_ouster_convert PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}"
  THERMOMAP_EXE="$<TARGET_FILE:thermomap>" THERMOMAP_BAG_SUMMARY="${CMAKE_CURRENT_SOURCE_DIR}/drivers/bag_summary.py")
add_dependencies(test_ouster_convert thermomap)
thermomap_add_test(test_thermal_radiometry SOURCES drivers/test_thermal_radiometry.cpp LIBS thermomap_drivers thermomap_core)
# The generated scenes (plant, random:SEED) and the emissivity zones written beside the truth.
thermomap_add_test(test_sim_scenes SOURCES drivers/test_sim_scenes.cpp LIBS thermomap_drivers thermomap_core)
target_include_directories(test_sim_scenes PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
# The simulated thermal camera's flat-field corrections, drift and vignetting (the model is
# internal to the simulator), and the FFC status recorded beside its images.
thermomap_add_test(test_thermal_camera SOURCES drivers/test_thermal_effects.cpp drivers/test_thermal_status.cpp
  LIBS thermomap_drivers thermomap_core)
target_include_directories(test_thermal_camera PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
thermomap_add_test(test_bag_reader_conventions SOURCES drivers/test_bag_reader_conventions.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(test_bag_reader_conventions SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_bag_reader_conventions PRIVATE
  THERMOMAP_MAKE_TEST_BAGS="${CMAKE_CURRENT_SOURCE_DIR}/drivers/make_test_bags.py"
  THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")

# MCAP: the MCAP project's conformance cases, thermomap's writer read back, cut files, bad input.
thermomap_add_test(test_mcap
  SOURCES drivers/test_mcap_conformance.cpp drivers/test_mcap_writer.cpp drivers/test_mcap_salvage.cpp
          drivers/test_mcap_errors.cpp drivers/test_mcap_cut_chunk.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_include_directories(test_mcap PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
target_compile_definitions(test_mcap PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")

# CDR messages: serialized and decoded back, hand-built big-endian bytes, every truncation, the
# ros2msg definitions, the ROS 2 writer over a recording container and through MCAP and SQLite3.
thermomap_add_test(test_cdr SOURCES drivers/test_cdr.cpp drivers/test_cdr_roundtrip.cpp
  LIBS thermomap_drivers thermomap_core ${OpenCV_LIBS})
target_include_directories(test_cdr PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
target_include_directories(test_cdr SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Live cameras: Aravis' fake GigE Vision camera on 127.0.0.1 has a fixed GVCP port, so
# every test that starts one holds the same lock.
thermomap_add_test(test_aravis SOURCES drivers/test_aravis_camera.cpp LIBS thermomap_drivers thermomap_core
                   PROPERTIES RESOURCE_LOCK aravis_fake_camera)
# Thermal cameras in their temperature modes: the fake serving the project's GenICam XMLs
# (tests/data/fake_thermal_*.xml); the driver test reads the fake's registers through Aravis.
find_package(PkgConfig REQUIRED)
pkg_check_modules(THERMOMAP_TEST_ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
thermomap_add_test(test_aravis_radiometric SOURCES drivers/test_aravis_radiometric.cpp
  LIBS thermomap_drivers thermomap_core PkgConfig::THERMOMAP_TEST_ARAVIS PROPERTIES RESOURCE_LOCK aravis_fake_camera)
target_compile_definitions(test_aravis_radiometric PRIVATE THERMOMAP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
thermomap_add_test(test_record_radiometric SOURCES host/test_record_radiometric.cpp
  LIBS thermomap_drivers thermomap_core PROPERTIES RESOURCE_LOCK aravis_fake_camera)
target_compile_definitions(test_record_radiometric PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
  THERMOMAP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_record_radiometric thermomap)
thermomap_add_test(test_record_cli SOURCES host/test_record_cli.cpp LIBS nlohmann_json::nlohmann_json
                   PROPERTIES RESOURCE_LOCK aravis_fake_camera)
target_compile_definitions(test_record_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                           THERMOMAP_BAG_SUMMARY="${CMAKE_CURRENT_SOURCE_DIR}/drivers/bag_summary.py")
add_dependencies(test_record_cli thermomap)
thermomap_add_test(test_record_rig SOURCES host/test_record_rig.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json PROPERTIES RESOURCE_LOCK aravis_fake_camera)
target_compile_definitions(test_record_rig PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
  THERMOMAP_RECORD_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/host/record_bag_check.py"
  THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
add_dependencies(test_record_rig thermomap)
# thermomap map --live: the replayed Ouster and the fake camera mapped as they arrive.
thermomap_add_test(test_map_live SOURCES host/test_map_live.cpp host/test_interrupt_guard.cpp
  LIBS thermomap_cli nlohmann_json::nlohmann_json PROPERTIES RESOURCE_LOCK aravis_fake_camera)
target_compile_definitions(test_map_live PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
  THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")
add_dependencies(test_map_live thermomap)
thermomap_add_test(test_sensor_sync SOURCES drivers/test_sensor_sync.cpp drivers/test_sensor_sync_clock.cpp LIBS thermomap_drivers thermomap_core)

# LiDAR-camera and thermal-visible calibration: the simulator's true rig, the real
# LiDAR/photo pair, and the calibrate CLI's bad-input errors.
thermomap_add_test(test_lidar_camera SOURCES estimator/test_lidar_camera_sim.cpp estimator/test_thermal_visible.cpp
  estimator/test_lidar_camera_target.cpp estimator/test_lidar_camera_real.cpp estimator/test_lidar_camera_rings.cpp
  LIBS thermomap_estimator thermomap_drivers thermomap_host ${OpenCV_LIBS})
target_include_directories(test_lidar_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_lidar_camera PRIVATE THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}")

# The mapping pipeline: simulated walks through the whole GPU path, the semantic layer.
thermomap_add_test(test_mapping SOURCES host/test_mapping_pipeline.cpp host/test_anomalies.cpp host/test_pipeline_config.cpp
          host/test_surface.cpp host/test_mapping_frozen_frames.cpp host/test_surface_temperature.cpp
  LIBS thermomap_host)
thermomap_add_test(test_frame_pairer SOURCES host/test_frame_pairer.cpp host/test_frozen_frames.cpp LIBS thermomap_host)
thermomap_add_test(test_gravity_error SOURCES host/test_gravity_error.cpp LIBS thermomap_host)
thermomap_add_test(test_georef SOURCES host/test_georef.cpp LIBS thermomap_host)
target_compile_definitions(test_georef PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>")
add_dependencies(test_georef thermomap)
# LAS 1.4 export: its byte layout, and tests/node's copc and @loaders.gl/las reading it back.
thermomap_add_test(test_las_export SOURCES host/test_las_export.cpp LIBS thermomap_host nlohmann_json::nlohmann_json)
target_compile_definitions(test_las_export PRIVATE THERMOMAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node")
# glTF points and 3D Tiles: the layout read back, then tests/node's Khronos glTF validator,
# @loaders.gl/3d-tiles and CesiumJS in headless Chromium (cesium_page/render.js).
thermomap_add_test(test_tiles_export SOURCES host/test_tiles_export.cpp LIBS thermomap_host nlohmann_json::nlohmann_json)
target_compile_definitions(test_tiles_export PRIVATE THERMOMAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node")
# The pairer is internal to the pipeline: the test includes its header from there.
target_include_directories(test_frame_pairer PRIVATE ${PROJECT_SOURCE_DIR}/host/src/pipeline)
thermomap_add_test(test_calibrate_extrinsics_cli SOURCES host/test_calibrate_extrinsics_cli.cpp
  LIBS thermomap_drivers thermomap_core ${OpenCV_LIBS})
target_include_directories(test_calibrate_extrinsics_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_calibrate_extrinsics_cli PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>")
add_dependencies(test_calibrate_extrinsics_cli thermomap)
# Time-of-day comparison: alignment, change maps, the grid and `thermomap compare`.
thermomap_add_test(test_map_compare SOURCES host/test_map_compare.cpp LIBS thermomap_host nlohmann_json::nlohmann_json)
target_compile_definitions(test_map_compare PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>")
add_dependencies(test_map_compare thermomap)

# docs/cli.md lists every subcommand and flag that --help prints, and nothing else.
add_test(NAME cli_docs COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_cli_docs.py
                               $<TARGET_FILE:thermomap> ${PROJECT_SOURCE_DIR}/docs/cli.md)

# Every command on every bag format: simulate, map, odometry, bag-info and bag-repair on ROS1,
# MCAP and SQLite3, cut recordings salvaged; and independent readers of the ROS 2 bags written
# (tests/node's @mcap/core and CDR decoder, installed by scripts/setup.sh; Debian's sqlite3).
thermomap_add_test(test_bag_formats SOURCES host/test_bag_formats.cpp host/test_bag_formats_readers.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_bag_formats PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                           THERMOMAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node")
add_dependencies(test_bag_formats thermomap)
# bag-repair keeps every topic with its stored definition: python3-rosbag writes and checks the
# ROS1 bag, an MCAP file carries a custom schema.
thermomap_add_test(test_bag_repair SOURCES host/test_bag_repair.cpp LIBS thermomap_drivers thermomap_core)
target_compile_definitions(test_bag_repair PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                           THERMOMAP_REPAIR_BAGS="${CMAKE_CURRENT_SOURCE_DIR}/host/repair_bags.py")
add_dependencies(test_bag_repair thermomap)

# The default job georeferenced by three control points in UTM and exported to LAS and 3D Tiles
# (`map --export`, `thermomap export`), read back by tests/node's independent readers (copc,
# @loaders.gl/las and /3d-tiles, the Khronos glTF validator) and PROJ's cs2cs (Debian proj-bin).
thermomap_add_test(test_gis_export SOURCES host/test_gis_export.cpp
  LIBS thermomap_drivers thermomap_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_gis_export PRIVATE THERMOMAP_EXE="$<TARGET_FILE:thermomap>"
                           THERMOMAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node")
add_dependencies(test_gis_export thermomap)
