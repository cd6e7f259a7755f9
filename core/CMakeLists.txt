thermomap_add_library(thermomap_core
  SOURCES src/camera_model.cpp src/image.cpp src/sensor_data.cpp src/rig.cpp src/trajectory.cpp
          src/trajectory_eval.cpp src/atomic_file.cpp src/colormap.cpp src/ply.cpp src/radiometry.cpp
          src/emissivity_zones.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
