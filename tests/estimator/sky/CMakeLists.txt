find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
skygvins_add_test(sky_test
  SOURCES otsu_test.cc segmentation_test.cc backprojection_test.cc valid_region_test.cc sky_classifier_test.cc
  DEPS skygvins::sky skygvins::camera opencv_core opencv_imgproc opencv_imgcodecs
  LABELS unit TIMEOUT 120)

# skyclf's honest accuracy: the leave-one-image-out protocol of tools/sky_train on the labelled
# images, with the canonical arguments of the shipped model (tools/sky_train/skyclf.args). Fails if
# the mean held-out IoU is below 0.90. Skips (77) when ../shared/data is missing. Byte-exact
# regeneration of estimator/sky/trained/skyclf.txt (add `--compare FILE`) holds on one CPU family
# only (OpenCV dispatches its float filters by CPU), so CI, which may run elsewhere, does not assert it.
file(STRINGS ${PROJECT_SOURCE_DIR}/tools/sky_train/skyclf.args SKYCLF_TRAIN_ARGS)
add_test(NAME sky_train.leave_one_image_out
  COMMAND $<TARGET_FILE:sky_train> ${SKYCLF_TRAIN_ARGS} --min-loo 0.90
          --out ${CMAKE_CURRENT_BINARY_DIR}/skyclf_regenerated.txt)
set_tests_properties(sky_train.leave_one_image_out PROPERTIES
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS "unit;accuracy")
