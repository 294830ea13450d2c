# Sky-GVINS fusion: the Estimator facade, GNSS front end (preselection, sky gate, WLS + FDE),
# the GNSS-VI aligner and the GNSS factors in the VIO window (gnss_window_provider).
find_package(Ceres REQUIRED)
skygvins_add_library(fusion
  SOURCES
    types.cc options.cc health.cc imu_attitude.cc gnss_wls.cc gnss_frontend.cc gnss_factors.cc global_aligner.cc sky_gate.cc
    gnss_window_provider.cc
    estimator.cc
  DEPS skygvins::sky skygvins::vio
  PUBLIC_DEPS skygvins::gnss skygvins::camera skygvins::common Ceres::ceres)
