# Calibration: intrinsics (OpenCV), LiDAR-camera and thermal-visible extrinsics (Ceres).
thermomap_add_library(thermomap_estimator
  SOURCES src/calib/intrinsics.cpp
  PUBLIC_DEPS thermomap_core
  PRIVATE_DEPS ${OpenCV_LIBS})
target_include_directories(thermomap_estimator SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Targetless LiDAR-camera extrinsics and thermal-visible alignment: Ceres and nanoflann
# stay private (the public headers use Eigen and core types only).
find_package(Ceres REQUIRED)
target_sources(thermomap_estimator PRIVATE src/calib/lidar_edges.cpp src/calib/image_edges.cpp
                                           src/calib/lidar_camera.cpp src/calib/thermal_visible.cpp
                                           src/calib/lidar_camera_target.cpp)
target_link_libraries(thermomap_estimator PRIVATE Ceres::ceres)

# LiDAR-inertial odometry: plain Eigen, its own library so the pipeline can link it
# without the calibration's OpenCV and Ceres; thermomap_estimator re-exports it.
thermomap_add_library(thermomap_lio
  SOURCES src/lio/so3.cpp src/lio/imu_propagation.cpp src/lio/voxel_map.cpp src/lio/downsample.cpp
          src/lio/odometry.cpp
  PUBLIC_DEPS thermomap_core)
target_link_libraries(thermomap_estimator PUBLIC thermomap_lio)
