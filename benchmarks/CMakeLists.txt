find_package(benchmark REQUIRED)

add_executable(bench_projection bench_projection.cpp)
target_link_libraries(bench_projection PRIVATE thermomap_gpu thermomap_reference benchmark::benchmark)
thermomap_target_defaults(bench_projection)

add_executable(bench_fusion bench_fusion.cpp)
target_link_libraries(bench_fusion PRIVATE thermomap_gpu thermomap_host benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(bench_fusion SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
thermomap_target_defaults(bench_fusion)

add_executable(bench_colourise bench_colourise.cpp)
target_link_libraries(bench_colourise PRIVATE thermomap_gpu thermomap_reference benchmark::benchmark)
thermomap_target_defaults(bench_colourise)

# LiDAR-inertial odometry; the trajectory evaluation is core's, so the benchmark needs none of the
# GPU side.
add_executable(bench_lio bench_lio.cpp)
target_link_libraries(bench_lio PRIVATE thermomap_lio thermomap_drivers benchmark::benchmark)
thermomap_target_defaults(bench_lio)

# The anomaly detector's precision and recall over random yards mapped end to end.
add_executable(bench_random_scenes bench_random_scenes.cpp)
target_link_libraries(bench_random_scenes PRIVATE thermomap_host thermomap_gpu thermomap_drivers benchmark::benchmark)
thermomap_target_defaults(bench_random_scenes)

# Targetless LiDAR-camera calibration against the simulator's true rig.
add_executable(bench_calibration bench_calibration.cpp)
target_link_libraries(bench_calibration PRIVATE thermomap_estimator thermomap_drivers benchmark::benchmark)
target_include_directories(bench_calibration PRIVATE ${PROJECT_SOURCE_DIR}/tests)
thermomap_target_defaults(bench_calibration)


# Writing and reading the same simulated sequence as a ROS1 bag (the reference), MCAP and SQLite3.
add_executable(bench_bags bench_bags.cpp)
target_link_libraries(bench_bags PRIVATE thermomap_drivers benchmark::benchmark)
thermomap_target_defaults(bench_bags)

# The simulator's rendering speed on a box scene and on the process plant.
add_executable(bench_simulator bench_simulator.cpp)
target_link_libraries(bench_simulator PRIVATE thermomap_drivers benchmark::benchmark)
thermomap_target_defaults(bench_simulator)
