# VIO accuracy/speed runner: vio_run --dataset DIR --out est.tum (see run_vio_bench.sh).
if(TARGET skygvins::dataset AND TARGET skygvins::vio)
  skygvins_add_library(vio_bench SOURCES vio_dataset_run.cc
    DEPS skygvins::camera
    PUBLIC_DEPS skygvins::vio skygvins::dataset)
  add_executable(vio_run vio_run.cc)
  target_link_libraries(vio_run PRIVATE skygvins::vio_bench)
  target_include_directories(vio_run PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  skygvins_target_options(vio_run)
endif()
# Smoke run of the bench script on 20 s of seed 1 (the measurement: 300 s, seeds 1 and 90210).
if(TARGET vio_run AND TARGET skygvins AND SKYGVINS_BUILD_TESTS)
  add_test(NAME bench_vio.smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_vio_bench.sh ${CMAKE_BINARY_DIR} 20 1)
  set_tests_properties(bench_vio.smoke PROPERTIES LABELS "bench" TIMEOUT 300
                       ENVIRONMENT "BENCH_VIO_OUT=${CMAKE_CURRENT_BINARY_DIR}/smoke"
                       PASS_REGULAR_EXPRESSION "bridge01 +1 +[0-9.]+ +[0-9.]+")
endif()
