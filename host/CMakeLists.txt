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
  PUBLIC_DEPS thermomap_gpu thermomap_estimator thermomap_drivers thermomap_core
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp ${VTK_LIBRARIES} PROJ::proj SQLite::SQLite3 ZLIB::ZLIB)
target_include_directories(thermomap_host SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The command-line program, on top of the library.
add_subdirectory(cli)
