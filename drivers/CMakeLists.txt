# Sources: ROS1 bags, simulator, Aravis cameras, LiDAR packets (issues 3 and 8). No sources yet:
# the target exists so that host/ links the wings in the layer order from the start.
add_library(thermomap_drivers INTERFACE)
target_link_libraries(thermomap_drivers INTERFACE thermomap_core)
