thermomap_add_library(thermomap_core
  SOURCES src/camera_model.cpp src/image.cpp src/sensor_data.cpp src/rig.cpp
  PUBLIC_DEPS Eigen3::Eigen)
