find_package(Eigen3 3.3 REQUIRED NO_MODULE)
skygvins_add_library(gnss
  SOURCES gnss_time.cc observation.cc ephemeris.cc satellite_state.cc atmosphere.cc
          rinex_util.cc rinex_obs.cc rinex_nav.cc rinex_writer.cc spp.cc ubx_rawx.cc
  PUBLIC_DEPS skygvins::common Eigen3::Eigen)
