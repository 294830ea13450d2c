# skygvins::dataset: readers and writers for every file of a dataset folder (proto/dataset.md).
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
skygvins_add_library(dataset
  SOURCES camera_params.cc csv_util.cc dataset_info.cc imu_csv.cc tum.cc tracks_csv.cc gnss_truth.cc sky_images.cc forward_images.cc dataset.cc
  DEPS yaml-cpp ${OpenCV_LIBS}
  PUBLIC_DEPS skygvins::common skygvins::camera)
