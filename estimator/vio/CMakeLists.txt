# VIO: front end, pre-integration, sliding window, marginalization, initialization.
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d)
skygvins_add_library(vio
  SOURCES
    vio_options.cc
    preintegration.cc
    factors.cc
    marginalization.cc
    first_estimates.cc
    feature_manager.cc
    feature_tracker.cc
    initial_sfm.cc
    initial_alignment.cc
    scale_refinement.cc
    vio_estimator.cc
    window_solver.cc
    window_first_estimates.cc
    trajectory_metrics.cc
    camera_adapter.cc
  DEPS ${OpenCV_LIBS}
  PUBLIC_DEPS skygvins::common skygvins::camera Ceres::ceres Eigen3::Eigen)
target_include_directories(skygvins_vio SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
