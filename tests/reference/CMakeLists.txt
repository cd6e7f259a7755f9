add_library(thermomap_reference STATIC projection.cpp image_stats.cpp deblur.cpp voxel_map.cpp splat.cpp voxel_map_threaded.cpp fusion.cpp)
target_include_directories(thermomap_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(thermomap_reference PUBLIC thermomap_gpu ${OpenCV_LIBS} Threads::Threads)
target_include_directories(thermomap_reference SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# Bit-exact agreement with `precise` shader arithmetic: no fused multiply-add.
target_compile_options(thermomap_reference PRIVATE -ffp-contract=off)
thermomap_target_defaults(thermomap_reference)
