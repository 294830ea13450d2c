# Table 3 of the paper on the simulated scenarios: `python3 bench/table3/table3.py --skygvins
# build/tools/skygvins/skygvins` (6-minute runs, checks the issue's claims). The ctest below only
# smoke-runs the script on the 60 s SIM_DATA fixture datasets (no claims checked on 60 s).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND TARGET skygvins AND SKYGVINS_BUILD_TESTS)
  add_test(NAME bench_table3_smoke
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/table3.py --skygvins $<TARGET_FILE:skygvins>
            --datasets ${CMAKE_BINARY_DIR}/testdata --scenarios street01 --modes vio,gvins,skygvins-otsu,skygvins-otsu+truthmask
            --work ${CMAKE_CURRENT_BINARY_DIR}/smoke --no-check)
  set_tests_properties(bench_table3_smoke PROPERTIES FIXTURES_REQUIRED SIM_DATA TIMEOUT 300 LABELS bench
                       PASS_REGULAR_EXPRESSION "Table 3: ATE RMSE")
endif()
