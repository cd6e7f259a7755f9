# LiDAR-inertial odometry (issue 6, not built yet) and calibration (issue 7: intrinsics so far).
thermomap_add_library(thermomap_estimator
  SOURCES src/calib/intrinsics.cpp
  PUBLIC_DEPS thermomap_core
  PRIVATE_DEPS ${OpenCV_LIBS})
target_include_directories(thermomap_estimator SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
