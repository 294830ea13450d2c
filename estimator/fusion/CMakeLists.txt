# Sky-GVINS fusion: the Estimator facade, GNSS front end (preselection, sky gate, WLS + FDE),
# and (later) the GNSS factors in the VIO window.
skygvins_add_library(fusion
  SOURCES
    types.cc options.cc health.cc imu_attitude.cc gnss_wls.cc gnss_frontend.cc sky_gate.cc estimator.cc
  PUBLIC_DEPS skygvins::gnss skygvins::camera skygvins::common)
