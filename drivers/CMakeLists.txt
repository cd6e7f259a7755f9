# The sources: ROS1 bags, ROS 2 MCAP and SQLite3 bags, the rig YAML, the simulated rig, Aravis
# cameras, LiDAR packet decoders and pcap, and the merging of live streams.
# Debian's ROS packages are catkin CMake packages that run Debian's Python while configuring.
set(Python3_EXECUTABLE /usr/bin/python3)
find_package(rosbag_storage REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(BZip2 REQUIRED)
# rosbag's own LZ4 framing, to check lz4-compressed chunks before rosbag reads them.
find_library(THERMOMAP_ROSLZ4 roslz4 REQUIRED)
find_library(THERMOMAP_PCAP pcap REQUIRED)
# ROS 2 bags: MCAP chunks (zstd, lz4 frames), rosbag2's SQLite3 storage and its zstd compression.
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)  # CRC-32 of MCAP records
find_package(embree 3 REQUIRED)  # the simulator's ray casting
find_package(tinyobjloader REQUIRED)  # meshes in scene files

thermomap_add_library(thermomap_drivers
  SOURCES
    src/compression.cpp
    src/bag/merge_cursors.cpp
    src/bag/mcap_catalog.cpp
    src/bag/mcap_chunk.cpp
    src/bag/mcap_cursor.cpp
    src/bag/mcap_layout.cpp
    src/bag/mcap_reader.cpp
    src/bag/mcap_records.cpp
    src/bag/mcap_source.cpp
    src/bag/mcap_writer.cpp
    src/bag/open_container.cpp
    src/bag/ros1_container.cpp
    src/bag/ros1_records.cpp
    src/bag/ros1_salvage.cpp
    src/bag/ros1_raw_writer.cpp
    src/bag/ros1_writer.cpp
    src/bag/ros2_raw_writer.cpp
    src/bag/ros2_writer.cpp
    src/bag/rosbag2_directory.cpp
    src/bag/rosbag2_metadata.cpp
    src/bag/sqlite_bag.cpp
    src/bag/sqlite_container.cpp
    src/sqlite_database.cpp
    src/bag/sqlite_file_state.cpp
    src/bag/sqlite_temp.cpp
    src/bag/sqlite_whole_pages_vfs.cpp
    src/bag/sqlite_writer.cpp
    src/bag_format.cpp
    src/bag_output.cpp
    src/bag_reader.cpp
    src/bag_writer.cpp
    src/raw_bag_writer.cpp
    src/ouster/decoder.cpp
    src/ouster/metadata.cpp
    src/ouster/recorded.cpp
    src/ouster/udp_source.cpp
    src/pcap_reader.cpp
    src/pointcloud2.cpp
    src/recorded_radiometry.cpp
    src/recorded_strings.cpp
    src/recorded_thermal_status.cpp
    src/ros/bag_check.cpp
    src/ros/definitions.cpp
    src/ros/image_messages.cpp
    src/ros/messages.cpp
    src/ros/serialize.cpp
    src/rig_yaml.cpp
    src/sensor_message.cpp
    src/sim/camera_renderer.cpp
    src/sim/environment.cpp
    src/sim/handheld_route.cpp
    src/sim/lidar_pattern.cpp
    src/sim/lidar_returns.cpp
    src/sim/mesh_file.cpp
    src/sim/plant_route.cpp
    src/sim/playback.cpp
    src/sim/primitives.cpp
    src/sim/recorder.cpp
    src/sim/route.cpp
    src/sim/route_trajectory.cpp
    src/sim/scene.cpp
    src/sim/scene_embree.cpp
    src/sim/scene_plant.cpp
    src/sim/scene_random.cpp
    src/sim/scene_yaml.cpp
    src/sim/scene_zones.cpp
    src/sim/scene_yaml_fields.cpp
    src/sim/scene_yaml_primitives.cpp
    src/sim/scenes.cpp
    src/sim/simulator.cpp
    src/sim/site_materials.cpp
    src/sim/surface.cpp
    src/sim/texture.cpp
    src/sim/thermal_camera_effects.cpp
    src/sim/thermal_model.cpp
    src/sim/trajectory.cpp
    src/sim/walk_visibility.cpp
    src/thermal_radiometry.cpp
    src/thermal_status.cpp
  PUBLIC_DEPS thermomap_core
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json Threads::Threads ${rosbag_storage_LIBRARIES} ${sensor_msgs_LIBRARIES}
    ${OpenCV_LIBS} BZip2::BZip2 ${THERMOMAP_ROSLZ4}
    ${THERMOMAP_PCAP} SQLite::SQLite3 PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB embree
    tinyobjloader::tinyobjloader_double)
target_include_directories(thermomap_drivers PRIVATE src)
# rosbag's headers are not warning-clean; as SYSTEM headers they do not trip -Werror.
target_include_directories(thermomap_drivers SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
                                                             ${OpenCV_INCLUDE_DIRS})
# ROS1's generated message headers use std::allocator<void>::rebind, removed in C++20: the one
# file that includes them is compiled as C++17 (it includes only C++17-clean core headers).
set_source_files_properties(src/bag/ros1_writer.cpp src/bag/ros1_raw_writer.cpp src/bag/ros1_container.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# Live cameras over Aravis (GigE Vision, USB3 Vision) and the clock and stream merging of live
# sources. The Aravis and GLib headers stay in src/aravis/.
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
target_sources(thermomap_drivers PRIVATE src/aravis/aravis_camera.cpp src/aravis/thermal_features.cpp src/host_clock.cpp src/live_ouster.cpp src/sensor_sync.cpp)
target_link_libraries(thermomap_drivers PRIVATE PkgConfig::ARAVIS)
