thermomap_add_library(thermomap_core
  SOURCES src/camera_model.cpp
  PUBLIC_DEPS Eigen3::Eigen)
