skygvins_add_test(gnss_test
  SOURCES gnss_time_test.cc rinex_obs_test.cc rinex_nav_test.cc rinex_writer_test.cc orbit_test.cc
          atmosphere_test.cc
  DEPS skygvins::gnss
  LABELS unit gnss
  TIMEOUT 120)
