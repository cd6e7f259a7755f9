# libFuzzer targets, built by clang++-14 straight from our sources (core/ and the
# pure decoders of drivers/, no rosbag or pcap), with AddressSanitizer and UBSan. Each target
# runs for 5 seconds on its seed corpus in the test suite; new inputs go to a scratch folder in
# the build tree, not into fuzz/corpus/.
find_program(THERMOMAP_CLANGXX clang++-14)
include(CMakeDependentOption)
cmake_dependent_option(THERMOMAP_FUZZ "Build the libFuzzer targets with clang++-14" ON "THERMOMAP_CLANGXX" OFF)
if(NOT THERMOMAP_FUZZ)
  return()
endif()

set(THERMOMAP_FUZZ_FLAGS -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
    -I${PROJECT_SOURCE_DIR}/core/include -I${PROJECT_SOURCE_DIR}/drivers/include -I${PROJECT_SOURCE_DIR}/drivers/src
    -isystem /usr/include/eigen3)

function(thermomap_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  foreach(s ${ARG_SOURCES})
    list(APPEND sources ${PROJECT_SOURCE_DIR}/${s})
  endforeach()
  set(binary ${CMAKE_CURRENT_BINARY_DIR}/bin/fuzz_${name})
  add_custom_command(OUTPUT ${binary}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/bin
    COMMAND ${THERMOMAP_CLANGXX} ${THERMOMAP_FUZZ_FLAGS} -MD -MF ${binary}.d ${sources} ${ARG_LINK} -o ${binary}
    DEPENDS ${sources}
    DEPFILE ${binary}.d
    COMMENT "Building libFuzzer target fuzz_${name}"
    VERBATIM)
  add_custom_target(fuzz_${name} ALL DEPENDS ${binary})
  if(THERMOMAP_BUILD_TESTS)
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch_${name})
    add_test(NAME fuzz_${name}
      COMMAND ${CMAKE_COMMAND} -E env UBSAN_OPTIONS=halt_on_error=1
              sh -c "rm -rf '${scratch}' && mkdir -p '${scratch}' && '${binary}' -max_total_time=5 -timeout=10 -rss_limit_mb=2048 '${scratch}' '${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}'")
  endif()
endfunction()

thermomap_add_fuzzer(ouster_packet SOURCES drivers/src/ouster/decoder.cpp drivers/src/ouster/metadata.cpp)
thermomap_add_fuzzer(pointcloud2 SOURCES drivers/src/pointcloud2.cpp)
# The ROS message decoders; CompressedImage goes through OpenCV's imdecode (not instrumented).
thermomap_add_fuzzer(ros_messages
  SOURCES drivers/src/ros/messages.cpp drivers/src/ros/image_messages.cpp drivers/src/pointcloud2.cpp
          core/src/image.cpp core/src/camera_model.cpp
  LINK -isystem /usr/include/opencv4 -lopencv_core -lopencv_imgproc -lopencv_imgcodecs)
# The same decoders on CDR bytes (ROS 2), and the serializers for the round trip.
thermomap_add_fuzzer(cdr
  SOURCES drivers/src/ros/messages.cpp drivers/src/ros/image_messages.cpp drivers/src/ros/serialize.cpp
          drivers/src/pointcloud2.cpp core/src/image.cpp core/src/camera_model.cpp
  LINK -isystem /usr/include/opencv4 -lopencv_core -lopencv_imgproc -lopencv_imgcodecs)
# The MCAP reader: the record walk, chunk decompression (zstd, LZ4 frames), CRC-32 (zlib).
thermomap_add_fuzzer(mcap
  SOURCES drivers/src/bag/mcap_catalog.cpp drivers/src/bag/mcap_chunk.cpp drivers/src/bag/mcap_cursor.cpp
          drivers/src/bag/mcap_layout.cpp drivers/src/bag/mcap_reader.cpp drivers/src/bag/mcap_records.cpp
          drivers/src/bag/mcap_source.cpp drivers/src/compression.cpp
  LINK -lzstd -llz4 -lz)
# The rosbag2 SQLite3 reader on whole files: libsqlite3 itself is not instrumented.
thermomap_add_fuzzer(sqlite
  SOURCES drivers/src/bag/sqlite_bag.cpp drivers/src/bag/sqlite_container.cpp drivers/src/sqlite_database.cpp
          drivers/src/bag/sqlite_file_state.cpp drivers/src/bag/sqlite_temp.cpp drivers/src/bag/sqlite_whole_pages_vfs.cpp
          drivers/src/compression.cpp
  LINK -lsqlite3 -lzstd -llz4)
