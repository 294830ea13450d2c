find_package(OpenCV REQUIRED COMPONENTS core imgproc ml)
# The trained skyclf parameters are compiled in as the default model (re-run CMake when they change).
set(SKYCLF_MODEL ${CMAKE_CURRENT_SOURCE_DIR}/trained/skyclf.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SKYCLF_MODEL})
file(READ ${SKYCLF_MODEL} SKYCLF_TEXT)
configure_file(skyclf_default.cc.in ${CMAKE_CURRENT_BINARY_DIR}/skyclf_default.cc @ONLY)
skygvins_add_library(sky
  SOURCES valid_region.cc otsu.cc segmentation.cc backprojection.cc methods_opencv.cc sky_classifier.cc
          ${CMAKE_CURRENT_BINARY_DIR}/skyclf_default.cc
  DEPS ${OpenCV_LIBS}
  PUBLIC_DEPS skygvins::camera skygvins::common)
target_include_directories(skygvins_sky SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The fused paper pipeline is the hot loop of every GNSS epoch: let GCC vectorise it fully.
# -ffp-contract=off: no FMA contraction, so the AVX-512 / AVX2 / baseline clones of the perceptron give
# bit-identical logits (and a retrained model file is the same whichever CPU runs the trainer).
set_source_files_properties(otsu.cc sky_classifier.cc PROPERTIES COMPILE_OPTIONS "-O3;-Wno-psabi;-ffp-contract=off")
