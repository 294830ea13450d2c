# GNSS readers: RINEX observation, RINEX navigation, UBX RXM-RAWX.
foreach(t fuzz_rinex_obs fuzz_rinex_nav fuzz_ubx_rawx)
  skygvins_add_fuzz_target(${t}
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cc
    DEPS skygvins::gnss
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
endforeach()
