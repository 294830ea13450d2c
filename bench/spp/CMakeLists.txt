# SPP speed against RTKLIB rnx2rtkp (bench/spp/run_bench.sh). The ctest only smoke-runs the
# script on the short GEONET case; the full comparison is `bench/spp/run_bench.sh --skygvins ...`.
if(TARGET skygvins AND SKYGVINS_BUILD_TESTS)
  find_program(SKYGVINS_RNX2RTKP rnx2rtkp)
  if(SKYGVINS_RNX2RTKP)
    add_test(NAME bench_spp.smoke
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_bench.sh --skygvins $<TARGET_FILE:skygvins> --short
                     --data ${SKYGVINS_SHARED_DATA_DIR}/gnss_rinex)
    # Skipped, not failed, on a checkout without ../shared/data (as a user's): the RINEX cases are
    # real station files that only the workspace holds.
    set_tests_properties(bench_spp.smoke PROPERTIES LABELS "bench;gnss" TIMEOUT 120
                         PASS_REGULAR_EXPRESSION "median whole-process time ratio"
                         SKIP_REGULAR_EXPRESSION "run_bench.sh: data folder .* missing")
  endif()
endif()
