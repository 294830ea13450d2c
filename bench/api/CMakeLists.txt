# Service benchmarks (scripts comparing against a peer in the same run). The ctests only smoke-run
# them briefly on the SIM_DATA fixture; real numbers: see README (`python3 bench/api/*.py --build build`).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(WRK wrk)
find_program(NGINX nginx PATHS /usr/sbin)
if(TARGET skygvins-server)
  if(WRK AND NGINX)
    add_test(NAME bench_api.pose_throughput_smoke
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pose_throughput.py --build ${PROJECT_BINARY_DIR}
              --dataset ${PROJECT_BINARY_DIR}/testdata/street01 --duration 2 --min-ratio 0)
    set_tests_properties(bench_api.pose_throughput_smoke PROPERTIES TIMEOUT 120 LABELS bench FIXTURES_REQUIRED SIM_DATA RUN_SERIAL TRUE)
  endif()
  add_test(NAME bench_api.ingest_smoke
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/ingest.py --build ${PROJECT_BINARY_DIR}
            --robots 2 --duration 4 --smoke)
  set_tests_properties(bench_api.ingest_smoke PROPERTIES TIMEOUT 240 LABELS bench RUN_SERIAL TRUE)
endif()
