# The command-line program `thermomap`: one file per command (src/commands/), on top of the host
# library. CLI11 lives here only; the libraries below take plain option structs.
thermomap_add_library(thermomap_cli
  SOURCES
    src/sim_cli.cpp
    src/resume_args.cpp
    src/commands/bag_info.cpp
    src/commands/bag_repair.cpp
    src/commands/bench.cpp
    src/commands/calib_lidar_camera.cpp
    src/commands/calib_thermal_visible.cpp
    src/commands/calibrate.cpp
    src/commands/colourise.cpp
    src/commands/compare.cpp
    src/commands/convert.cpp
    src/commands/devices.cpp
    src/commands/eval.cpp
    src/commands/eval_trajectory.cpp
    src/commands/export.cpp
    src/commands/fuse.cpp
    src/commands/live_map_input.cpp
    src/commands/live_rig.cpp
    src/commands/map.cpp
    src/commands/odometry.cpp
    src/commands/record.cpp
    src/commands/record_summary.cpp
    src/commands/render.cpp
    src/commands/report.cpp
    src/commands/simulate.cpp
    src/commands/view.cpp
  PUBLIC_DEPS thermomap_host CLI11::CLI11
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp)
target_include_directories(thermomap_cli PRIVATE src)
target_include_directories(thermomap_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(thermomap src/main.cpp)
target_link_libraries(thermomap PRIVATE thermomap_cli)
thermomap_target_defaults(thermomap)
# Where the README's commands run it from.
set_target_properties(thermomap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/host)
