# PROJ resolves the site's CRS and takes map coordinates to the globe (src/georef_proj.cpp);
# GLOBAL because the static library passes it on to every target that links it.
find_package(PROJ 9 REQUIRED CONFIG GLOBAL)
# The tile store: SQLite, zstd (through drivers/compression.hpp) and zlib's CRC-32.
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)

# The top floor's library: the mapping pipeline that composes the wings below, map I/O (PLY, PCD,
# VTP, PNG, JSON), anomalies, evaluation and comparison. No command-line parser in its headers.
thermomap_add_library(thermomap_host
  SOURCES
    src/device_report.cpp
    src/map_export.cpp
    src/isolated_voxels.cpp
    src/map_compare.cpp
    src/compare_grid.cpp
    src/cloud_io.cpp
    src/pcd_io.cpp
    src/kitti_bin.cpp
    src/ply_vertices.cpp
    src/camera_yaml.cpp
    src/snapshot.cpp
    src/run_snapshots.cpp
    src/camera_evidence.cpp
    src/report/chromium.cpp
    src/report/report.cpp
    src/report/report_html.cpp
    src/report/severity.cpp
    src/colourise.cpp
    src/cli_parse.cpp
    src/image_io.cpp
    src/pipeline/frame_pairer.cpp
    src/pipeline/frozen_frames.cpp
    src/pipeline/pipeline_config.cpp
    src/pipeline/given_poses.cpp
    src/pipeline/mapping_pipeline.cpp
    src/pipeline/mapping_run.cpp
    src/pipeline/odometry_poses.cpp
    src/pipeline/levelling.cpp
    src/pipeline/run_store.cpp
    src/anomalies.cpp
    src/cold_lines.cpp
    src/surface.cpp
    src/surface_temperature.cpp
    src/eval/scene_mesh.cpp
    src/eval/map_eval.cpp
    src/eval/gravity_error.cpp
    src/georef.cpp
    src/georef_proj.cpp
    src/georef_json.cpp
    src/las_records.cpp
    src/las_export.cpp
    src/gltf_points.cpp
    src/tileset_export.cpp
    src/gis_export.cpp
    src/tile_codec.cpp
    src/tile_store.cpp
    src/store_export.cpp
    src/live/live_server.cpp
    src/live/foxglove_messages.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  PUBLIC_DEPS thermomap_gpu thermomap_estimator thermomap_drivers thermomap_core
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp ${VTK_LIBRARIES} PROJ::proj SQLite::SQLite3 ZLIB::ZLIB)
target_include_directories(thermomap_host SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The live viewer: websocketpp on standalone asio (Debian libwebsocketpp-dev, libasio-dev).
# websocketpp 0.8 does not compile as C++20: its one file is C++17.
find_package(Threads REQUIRED)
target_link_libraries(thermomap_host PRIVATE Threads::Threads)
set_source_files_properties(src/live/live_server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
target_include_directories(thermomap_host PRIVATE src/live)
# Its page, embedded at build time: the project's own files and three.js from Debian's libjs-three.
set(THERMOMAP_THREE_JS /usr/share/javascript/three CACHE PATH "libjs-three's folder (build/three.min.js)")
set(web_files ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js
              ${THERMOMAP_THREE_JS}/build/three.min.js ${THERMOMAP_THREE_JS}/examples/js/controls/OrbitControls.js)
foreach(f ${web_files})
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "${f} is missing: scripts/setup.sh installs libjs-three")
  endif()
endforeach()
set(web_inputs "/=text/html=${CMAKE_CURRENT_SOURCE_DIR}/web/index.html")
string(APPEND web_inputs "|/index.html=text/html=${CMAKE_CURRENT_SOURCE_DIR}/web/index.html")
string(APPEND web_inputs "|/viewer.js=text/javascript=${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js")
string(APPEND web_inputs "|/three.min.js=text/javascript=${THERMOMAP_THREE_JS}/build/three.min.js")
string(APPEND web_inputs "|/OrbitControls.js=text/javascript=${THERMOMAP_THREE_JS}/examples/js/controls/OrbitControls.js")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp "-DINPUTS=${web_inputs}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${web_files} ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding the viewer page" VERBATIM)
# Its files are string literals longer than the 64 KiB ISO C++ asks compilers to take.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")

# The command-line program, on top of the library.
add_subdirectory(cli)
