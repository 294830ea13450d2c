find_package(yaml-cpp REQUIRED)
skygvins_add_library(camera
  SOURCES camera_params.cc camera_model.cc camera_yaml.cc
  DEPS yaml-cpp
  PUBLIC_DEPS skygvins::common)
