skygvins_add_test(gnss_test
  SOURCES gnss_time_test.cc rinex_obs_test.cc rinex_nav_test.cc rinex_writer_test.cc orbit_test.cc
          atmosphere_test.cc spp_test.cc rtklib_compare_test.cc ubx_rawx_test.cc
          corpus_seed_test.cc
  DEPS skygvins::gnss
  LABELS unit gnss
  TIMEOUT 120)

# End-to-end command checks (exit codes, messages, CSV), when the tool is part of the build.
if(TARGET skygvins)
  add_test(NAME gnss_cli.spp
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_spp_test.sh $<TARGET_FILE:skygvins> ${PROJECT_SOURCE_DIR}
                   ${SKYGVINS_SHARED_DATA_DIR}/gnss_rinex)
  set_tests_properties(gnss_cli.spp PROPERTIES LABELS "gnss" TIMEOUT 60)
endif()
