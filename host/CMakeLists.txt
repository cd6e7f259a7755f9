thermomap_add_library(thermomap_host
  SOURCES
    src/device_report.cpp
    src/commands/devices.cpp
    src/commands/colourise.cpp
    src/commands/render.cpp
    src/map_export.cpp
    src/map_compare.cpp
    src/compare_grid.cpp
    src/commands/compare.cpp
    src/cloud_io.cpp
    src/snapshot.cpp
    src/colourise.cpp
    src/commands/simulate.cpp
    src/sim_cli.cpp
    src/commands/map.cpp
    src/commands/eval.cpp
    src/commands/bench.cpp
    src/colormap.cpp
    src/cli_parse.cpp
    src/image_io.cpp
    src/commands/fuse.cpp
    src/commands/calibrate.cpp
    src/commands/record.cpp
    src/commands/record_summary.cpp
    src/commands/live_rig.cpp
    src/commands/live_map_input.cpp
    src/pipeline/stamp_merge.cpp
    src/commands/bag_info.cpp
    src/commands/convert.cpp
    src/trajectory.cpp
    src/trajectory_eval.cpp
    src/commands/odometry.cpp
    src/commands/eval_trajectory.cpp
    src/pipeline/pipeline_config.cpp
    src/pipeline/given_poses.cpp
    src/pipeline/mapping_pipeline.cpp
    src/pipeline/mapping_run.cpp
    src/pipeline/odometry_poses.cpp
    src/anomalies.cpp
    src/cold_lines.cpp
    src/surface.cpp
    src/eval/scene_mesh.cpp
    src/eval/map_eval.cpp
    src/calib_lidar_camera.cpp
    src/calib_thermal_visible.cpp
  PUBLIC_DEPS thermomap_gpu thermomap_estimator thermomap_drivers thermomap_core CLI11::CLI11
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp ${VTK_LIBRARIES})
target_include_directories(thermomap_host SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(thermomap src/main.cpp)
target_link_libraries(thermomap PRIVATE thermomap_host CLI11::CLI11)
thermomap_target_defaults(thermomap)
