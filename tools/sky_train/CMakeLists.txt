# sky_train: fits the skyclf per-pixel classifier (estimator/sky/sky_classifier.h) on labelled
# fisheye images with leave-one-image-out cross-validation, and writes estimator/sky/trained/skyclf.txt.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(sky_train sky_train.cc)
target_include_directories(sky_train PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(sky_train PRIVATE skygvins::sky opencv_core opencv_imgproc opencv_imgcodecs)
skygvins_target_options(sky_train)
# Training loops are the whole cost of the leave-one-image-out test: let GCC vectorise them.
set_source_files_properties(sky_train.cc PROPERTIES COMPILE_OPTIONS "-O3;-Wno-psabi;-ffp-contract=off")
