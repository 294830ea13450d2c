# Simulator speed (bench/sim/run_bench.sh). The ctest smoke-runs the script on a 10 s street01;
# the measurement is `bench/sim/run_bench.sh --skygvins build/tools/skygvins/skygvins` (600 s).
if(TARGET skygvins AND SKYGVINS_BUILD_TESTS)
  add_test(NAME bench_sim.smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_bench.sh --skygvins $<TARGET_FILE:skygvins> --duration 10
                   --out ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  set_tests_properties(bench_sim.smoke PROPERTIES LABELS "bench" TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "realtime factor \\(simulated s per cpu s\\): [0-9]")
endif()
