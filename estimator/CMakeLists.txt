# LiDAR-inertial odometry and calibration (issues 6 and 7). No sources yet: the target exists so
# that host/ links the wings in the layer order from the start.
add_library(thermomap_estimator INTERFACE)
target_link_libraries(thermomap_estimator INTERFACE thermomap_core)
