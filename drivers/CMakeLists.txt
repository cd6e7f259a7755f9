# The sources: ROS1 bags, the rig YAML, the simulated rig, Aravis cameras, LiDAR packet decoders
# and pcap, and the merging of live streams.
# Debian's ROS packages are catkin CMake packages that run Debian's Python while configuring.
set(Python3_EXECUTABLE /usr/bin/python3)
find_package(rosbag_storage REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(BZip2 REQUIRED)
# rosbag's own LZ4 framing, to check lz4-compressed chunks before rosbag reads them.
find_library(THERMOMAP_ROSLZ4 roslz4 REQUIRED)
find_library(THERMOMAP_PCAP pcap REQUIRED)

thermomap_add_library(thermomap_drivers
  SOURCES
    src/bag_reader.cpp
    src/bag_writer.cpp
    src/ouster/decoder.cpp
    src/ouster/metadata.cpp
    src/ouster/recorded.cpp
    src/ouster/udp_source.cpp
    src/pcap_reader.cpp
    src/pointcloud2.cpp
    src/ros/bag_check.cpp
    src/ros/image_messages.cpp
    src/ros/messages.cpp
    src/rig_yaml.cpp
    src/sensor_message.cpp
    src/sim/camera_renderer.cpp
    src/sim/environment.cpp
    src/sim/lidar_pattern.cpp
    src/sim/playback.cpp
    src/sim/recorder.cpp
    src/sim/scene.cpp
    src/sim/scene_yaml.cpp
    src/sim/scenes.cpp
    src/sim/simulator.cpp
    src/sim/texture.cpp
    src/sim/thermal_model.cpp
    src/sim/trajectory.cpp
  PUBLIC_DEPS thermomap_core
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json Threads::Threads ${rosbag_storage_LIBRARIES} ${sensor_msgs_LIBRARIES}
    ${OpenCV_LIBS} BZip2::BZip2 ${THERMOMAP_ROSLZ4}
    ${THERMOMAP_PCAP})
target_include_directories(thermomap_drivers PRIVATE src)
# rosbag's headers are not warning-clean; as SYSTEM headers they do not trip -Werror.
target_include_directories(thermomap_drivers SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
                                                             ${OpenCV_INCLUDE_DIRS})
# ROS1's generated message headers use std::allocator<void>::rebind, removed in C++20: the one
# file that includes them is compiled as C++17 (it includes only C++17-clean core headers).
set_source_files_properties(src/bag_writer.cpp src/bag_reader.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# Live cameras over Aravis (GigE Vision, USB3 Vision) and the clock and stream merging of live
# sources. The Aravis and GLib headers stay in src/aravis/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
target_sources(thermomap_drivers PRIVATE src/aravis/aravis_camera.cpp src/host_clock.cpp src/live_ouster.cpp src/sensor_sync.cpp)
target_link_libraries(thermomap_drivers PRIVATE PkgConfig::ARAVIS)
