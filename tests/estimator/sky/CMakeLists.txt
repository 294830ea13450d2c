find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
skygvins_add_test(sky_test
  SOURCES otsu_test.cc segmentation_test.cc backprojection_test.cc valid_region_test.cc sky_classifier_test.cc
  DEPS skygvins::sky skygvins::camera opencv_core opencv_imgproc opencv_imgcodecs
  LABELS unit TIMEOUT 120)
