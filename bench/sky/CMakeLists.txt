# sky_bench: the paper's sky pipeline (grey, blur, Otsu, mask, back-projection of 40 satellites)
# ours vs the same steps from OpenCV calls, in the same run; plus our best method.
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: sky_bench not built")
  return()
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(sky_bench sky_bench.cc)
target_include_directories(sky_bench PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_compile_definitions(sky_bench PRIVATE SKYGVINS_SHARED_DATA_DIR="${SKYGVINS_SHARED_DATA_DIR}")
target_link_libraries(sky_bench PRIVATE skygvins::sky skygvins::camera benchmark::benchmark
                      opencv_core opencv_imgproc opencv_imgcodecs)
skygvins_target_options(sky_bench)
if(SKYGVINS_BUILD_TESTS)
  # Smoke run only: proves the benchmark works; never asserts times (speed is read from a real run).
  add_test(NAME bench_smoke.sky_bench COMMAND sky_bench --benchmark_min_time=0.01)
  set_tests_properties(bench_smoke.sky_bench PROPERTIES TIMEOUT 120 LABELS bench WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
