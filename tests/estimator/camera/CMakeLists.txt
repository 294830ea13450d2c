find_package(OpenCV REQUIRED COMPONENTS core calib3d)
skygvins_add_test(camera_test
  SOURCES camera_model_test.cc camera_yaml_test.cc
  DEPS skygvins::camera ${OpenCV_LIBS}
  LABELS unit TIMEOUT 60)
target_include_directories(camera_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
