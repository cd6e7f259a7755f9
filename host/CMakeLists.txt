thermomap_add_library(thermomap_host
  SOURCES
    src/device_report.cpp
    src/commands/devices.cpp
    src/commands/colourise.cpp
    src/commands/render.cpp
    src/map_export.cpp
    src/cloud_io.cpp
    src/snapshot.cpp
    src/colourise.cpp
    src/commands/simulate.cpp
    src/colormap.cpp
    src/cli_parse.cpp
    src/image_io.cpp
    src/commands/fuse.cpp
    src/commands/calibrate.cpp
  PUBLIC_DEPS thermomap_gpu thermomap_estimator thermomap_drivers thermomap_core CLI11::CLI11
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp ${VTK_LIBRARIES})
target_include_directories(thermomap_host SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(thermomap src/main.cpp)
target_link_libraries(thermomap PRIVATE thermomap_host CLI11::CLI11)
thermomap_target_defaults(thermomap)
